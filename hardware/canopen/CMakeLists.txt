# bws_canopen: CiA 301 master subset (NMT, heartbeat consumer, SDO client and
# server, object dictionary, PDO mapping and configuration, SYNC, EMCY) and the
# frame decoder behind `bws can dump`.
add_library(bws_canopen nmt.cpp heartbeat_consumer.cpp sdo_abort.cpp sdo_client.cpp sdo_server.cpp
  object_dictionary.cpp pdo.cpp pdo_config.cpp sync_producer.cpp emcy.cpp frame_decoder.cpp)
target_include_directories(bws_canopen PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_canopen PUBLIC bws_can bws_core)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cia402/CMakeLists.txt)
  add_subdirectory(cia402)
endif()
