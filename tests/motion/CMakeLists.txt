# motion tests (trajectory, controller, envelope); planning/ has its own folder.
bws_add_test(test_motion
  SOURCES test_braking.cpp test_envelope.cpp test_envelope_fuzz.cpp test_pipeline_fuzz.cpp
          test_prediction_check.cpp test_trajectory.cpp test_controller.cpp test_harmonic_smoothing.cpp
  LIBS bws_motion bws_core bws_msgs)
# Its own binary: it replaces the global operator new to count allocations.
bws_add_test(test_motion_allocation
  SOURCES test_allocation.cpp
  LIBS bws_motion bws_core bws_msgs)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/planning/CMakeLists.txt)
  add_subdirectory(planning)
endif()
