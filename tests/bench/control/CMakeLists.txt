# The control loop on the reference plant: tracking figures, and the 1 kHz loop timing.
add_executable(eval_tracking eval_tracking.cpp)
target_include_directories(eval_tracking PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(eval_tracking PRIVATE bws_simulation bws_sim)
target_compile_definitions(eval_tracking PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")

# The 1 kHz loop timing against a bare clock_nanosleep loop (docs/faults.md).
add_executable(bench_loop bench_loop.cpp)
target_include_directories(bench_loop PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_loop PRIVATE bws_simulation bws_sim bws_simcan)
target_compile_definitions(bench_loop PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
