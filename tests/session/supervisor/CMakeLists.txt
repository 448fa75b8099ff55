# supervisor tests: watchdogs and their timing (in watched time), escalation and resume, BWS_SAFETY
# formatting, shutdown signals; the allocation check has its own binary because
# it replaces the global operator new.
bws_add_test(test_supervisor
  SOURCES test_watchdogs.cpp test_watched_time.cpp test_escalation.cpp test_safety_message.cpp test_shutdown.cpp
  LIBS bws_supervisor)
bws_add_test(test_supervisor_allocation SOURCES test_supervisor_allocation.cpp LIBS bws_supervisor)
