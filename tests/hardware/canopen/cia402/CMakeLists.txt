bws_add_test(test_cia402_state_machine SOURCES test_state_machine.cpp LIBS bws_cia402)
bws_add_test(test_cia402_drive SOURCES test_sim_drive.cpp test_lift_drive.cpp test_treadmill_drive.cpp
  LIBS bws_cia402 bws_canopen bws_can)
