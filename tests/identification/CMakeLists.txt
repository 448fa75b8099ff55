# identification tests (the plant experiments live in hardware/sim, bws_sim_experiments).
bws_add_test(test_identification
  SOURCES test_record.cpp test_identify.cpp test_gains.cpp
  LIBS bws_sim_experiments bws_identification bws_sim)
