bws_add_test(test_control SOURCES test_message_ring.cpp test_publisher.cpp test_lateness.cpp LIBS bws_control)
# Its own binary: it replaces the global operator new.
bws_add_test(test_loop_allocation SOURCES test_loop_allocation.cpp LIBS bws_lift_loop bws_sim)
