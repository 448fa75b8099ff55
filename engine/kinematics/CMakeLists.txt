# kinematics: IMU quaternions -> calibrated segment orientations -> joint
# angles -> gait events and cycles, plus readers for recordings people have.
add_library(bws_kinematics
  recording.cpp
  readers.cpp
  calibration.cpp
  functional_calibration.cpp
  angles.cpp
  segmentation.cpp
  marker_events.cpp
  kinematics_file.cpp
  mounting_file.cpp)
target_include_directories(bws_kinematics PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_kinematics PUBLIC bws_core PRIVATE Ceres::ceres)
