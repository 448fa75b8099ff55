# bws_can: the CAN bus interface (bus.hpp), its three back-ends and the
# sockets' kernel receive stamps (rx_timestamp.hpp).
add_library(bws_can bus.cpp frame_check.cpp socketcan_frame.cpp virtual_bus.cpp udp_bus.cpp
  socketcan_bus.cpp bus_spec.cpp rx_timestamp.cpp)
target_include_directories(bws_can PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_can PUBLIC bws_core PRIVATE PkgConfig::SOCKETCAN Threads::Threads)
