# Motion: per-tick cost of the lift path (trajectory sample, controller, envelope).
add_executable(bench_motion bench_motion.cpp)
target_include_directories(bench_motion PRIVATE ${PROJECT_SOURCE_DIR}/tests/motion)
target_link_libraries(bench_motion PRIVATE bws_motion benchmark::benchmark)
# Planning time of the lift moves as the session makes them (docs/planning.md).
add_executable(bench_lift_moves bench_lift_moves.cpp)
target_link_libraries(bench_lift_moves PRIVATE bws_simulation bws_sim)
target_include_directories(bench_lift_moves PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/schedule_driver.hpp
target_compile_definitions(bench_lift_moves PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
