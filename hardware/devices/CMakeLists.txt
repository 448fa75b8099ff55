# bws_device_codecs: device frame layouts over CAN and their two ends --
# IMU quaternion streams (encoder, simulated sensor node, engine-side receiver
# with clock alignment and 100 Hz resampling) and the harness load cell.
# Layouts: docs/imu-can.md. (imu_mounting_paper.json here is data, not code.)
add_library(bws_device_codecs
  imu_can_frames.cpp
  imu_clock_sync.cpp
  imu_resampler.cpp
  imu_can_receiver.cpp
  sim_imu_node.cpp
  load_cell_can.cpp)
target_include_directories(bws_device_codecs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bws_device_codecs PUBLIC bws_core bws_msgs)
