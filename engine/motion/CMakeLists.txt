# motion: lift set-point trajectories from CoM predictions, the constant-BWS /
# VCHA / blend controller, the safety envelope; planning/ holds the OMPL moves.
add_library(bws_motion
  braking.cpp
  safety_envelope.cpp
  prediction_check.cpp
  periodic_spline.cpp
  harmonic_smoothing.cpp
  lift_trajectory.cpp
  bws_controller.cpp)
target_include_directories(bws_motion PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_motion PUBLIC bws_core bws_msgs)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/planning/CMakeLists.txt)
  add_subdirectory(planning)
endif()
