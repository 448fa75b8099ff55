bws_add_test(test_control SOURCES test_message_ring.cpp test_publisher.cpp test_lateness.cpp LIBS bws_control)
