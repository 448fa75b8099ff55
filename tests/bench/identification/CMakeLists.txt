# Identification accuracy on the reference plant (prints figures; not a ctest test).
add_executable(eval_identification eval_identification.cpp)
target_link_libraries(eval_identification PRIVATE bws_sim_experiments bws_identification bws_sim)
