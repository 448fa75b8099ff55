# control: how messages leave the control thread (a preallocated ring and its
# publisher thread), and loop timing statistics. The loop itself is session/.
add_library(bws_control message_ring.cpp publisher.cpp lateness.cpp session_gate.cpp)
target_include_directories(bws_control PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_control PUBLIC bws_capture bws_msgs bws_core Threads::Threads)
