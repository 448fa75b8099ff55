# bws_cia402: CiA 402 drive profile -- state machine (pure logic), the lift
# (CSP) and treadmill (CSV) master drivers, and a simulated CiA 402 drive node,
# on bws_canopen's SDO / PDO / NMT / heartbeat / EMCY pieces.
add_library(bws_cia402
  state_machine.cpp
  drive_objects.cpp
  sim_drive_node.cpp
  drive_master.cpp
  lift_drive.cpp
  treadmill_drive.cpp)
target_include_directories(bws_cia402 PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bws_cia402 PUBLIC bws_canopen bws_core bws_msgs)
