# Planning benchmark: OMPL time per transition for the four move kinds (prints figures).
add_executable(bench_planning bench_planning.cpp)
target_include_directories(bench_planning PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_planning PRIVATE bws_planning bws_subject bws_core)
