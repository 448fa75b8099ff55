bws_add_test(test_canopen SOURCES test_sdo.cpp test_sdo_errors.cpp test_heartbeat.cpp test_pdo.cpp test_emcy.cpp
  test_nmt_sync.cpp test_frame_decoder.cpp LIBS bws_canopen bws_can bws_core)

# `bws can` itself: the command source is compiled in (the bws executable is
# the lead's target), driven over a real UDP bridge on loopback.
bws_add_test(test_cmd_can SOURCES test_cmd_can.cpp ${PROJECT_SOURCE_DIR}/engine/app/cmd_can.cpp
  ${PROJECT_SOURCE_DIR}/engine/app/cli.cpp LIBS bws_canopen bws_can bws_core Threads::Threads)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cia402/CMakeLists.txt)
  add_subdirectory(cia402)
endif()
