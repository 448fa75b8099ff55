# simcan: the simulated rig behind a CAN bus -- the real master drivers
# against the simulated plant's CiA 402 and load-cell nodes, in-process
# (CanRig) or with the plant in a separate `bws sim-drive` process over the
# UDP bridge (UdpRig / DriveHost). docs/sim-drive.md.
add_library(bws_simcan
  sim_frames.cpp
  drive_side.cpp
  master_side.cpp
  can_rig.cpp
  bridge.cpp
  udp_rig.cpp
  drive_host.cpp
  free_rig.cpp
  walker_feed.cpp)
target_include_directories(bws_simcan PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_simcan PUBLIC bws_sim bws_subject bws_cia402 bws_device_codecs bws_canopen bws_can bws_core bws_msgs Threads::Threads)
