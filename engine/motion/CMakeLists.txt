# motion: lift set-point trajectories from CoM predictions, the constant-BWS /
# VCHA / blend controllers, the safety envelope; planning/ holds the OMPL moves.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/planning/CMakeLists.txt)
  add_subdirectory(planning)
endif()
