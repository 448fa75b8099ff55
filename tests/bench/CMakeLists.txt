# bench tests

# --- kinematics (owner: kinematics engineer) -------------------------------
if(TARGET bws_subject)
  add_executable(eval_segmentation eval_segmentation.cpp)
  target_link_libraries(eval_segmentation PRIVATE bws_kinematics bws_subject)
  add_executable(eval_angles_sim eval_angles_sim.cpp)
  target_link_libraries(eval_angles_sim PRIVATE bws_kinematics bws_subject)
endif()
add_executable(eval_angles_real eval_angles_real.cpp)
target_link_libraries(eval_angles_real PRIVATE bws_kinematics)
find_package(benchmark REQUIRED)
add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE bws_kinematics benchmark::benchmark)

# eval_walker_realism (walker engineer): walker vs real gait curves; needs ../shared, not a ctest test.
#   ./build/tests/bench/eval_walker_realism ../shared/data/real
add_executable(eval_walker_realism eval_walker_realism.cpp)
target_link_libraries(eval_walker_realism PRIVATE bws_subject bws_kinematics)
