# live: the engine's side of the real rig for `bws run --hw` -- the CANopen
# master drivers and the IMU receiver on the bus the device config names
# (docs/hardware.md).
add_library(bws_live live_rig.cpp)
target_include_directories(bws_live PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_live PUBLIC bws_simcan bws_device_codecs bws_can bws_core)
