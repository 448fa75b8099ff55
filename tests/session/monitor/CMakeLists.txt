# bws monitor's state keeping (engine/session/monitor), without LCM.
bws_add_test(test_monitor_state SOURCES test_monitor_state.cpp LIBS bws_monitor)
