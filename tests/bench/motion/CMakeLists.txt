# Motion: per-tick cost of the lift path (trajectory sample, controller, envelope).
add_executable(bench_motion bench_motion.cpp)
target_include_directories(bench_motion PRIVATE ${PROJECT_SOURCE_DIR}/tests/motion)
target_link_libraries(bench_motion PRIVATE bws_motion benchmark::benchmark)
