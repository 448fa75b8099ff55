# identification tests, and the plant experiments the eval program shares.
add_library(bws_identification_experiment STATIC plant_experiment.cpp)
target_link_libraries(bws_identification_experiment PUBLIC bws_sim bws_identification)

bws_add_test(test_identification
  SOURCES test_record.cpp test_identify.cpp test_gains.cpp
  LIBS bws_identification_experiment bws_identification bws_sim)
