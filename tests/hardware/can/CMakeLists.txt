bws_add_test(test_can SOURCES test_frame_check.cpp test_virtual_bus.cpp test_udp_bus.cpp test_socketcan_bus.cpp
  test_bus_spec.cpp LIBS bws_can bws_core)
