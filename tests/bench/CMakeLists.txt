# Benchmarks and evaluation programs: they print figures, they are not ctest
# tests (DESIGN: speed is never a timed assertion). Programs that read the real
# recordings take the folder as their argument, e.g. ../shared/data/real.
find_package(benchmark REQUIRED)

# bws_add_program(NAME LIBS...): one program from NAME.cpp.
function(bws_add_program name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

# Kinematics: accuracy against the walker's truth and against Vicon, segmentation, throughput.
bws_add_program(eval_angles_sim bws_kinematics bws_subject)
bws_add_program(eval_segmentation bws_kinematics bws_subject)
bws_add_program(eval_angles_real bws_kinematics)
bws_add_program(eval_gait_events_real bws_kinematics)
bws_add_program(bench_kinematics bws_kinematics benchmark::benchmark)

# Walker: mean hip/knee curves against the real recordings.
bws_add_program(eval_walker_realism bws_subject bws_kinematics)

# Datasets: cohort generation (timed here, never in a test) and the real-data
# evaluation on gaittoolbox S02 (takes ../shared/data/real as its argument).
bws_add_program(make_cohort bws_datasets)
bws_add_program(eval_estimation_real bws_datasets bws_estimation)

# Estimation: LSTM inference latency (fast vs scalar reference), training throughput, memory.
bws_add_program(bench_estimation bws_estimation benchmark::benchmark)

# Benchmarks of the later areas live in their own folders.
foreach(dir motion planning identification hardware supervisor control lua capture replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
