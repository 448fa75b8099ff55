# lift: the control-rate part of a session: devices -> supervisor -> the BWS
# controller -> the safety envelope -> devices, reported through the ring.
add_library(bws_lift_loop lift_loop.cpp gains_file.cpp)
target_include_directories(bws_lift_loop PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_lift_loop PUBLIC bws_motion bws_planning bws_supervisor bws_control bws_identification bws_capture bws_core bws_msgs)
