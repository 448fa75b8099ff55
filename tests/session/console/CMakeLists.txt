# bws console, server side (engine/session/console): the socket, the REPL, the
# link-loss watch, in a real session in simulated time (no wall-time assertions).
bws_add_test(test_console_server SOURCES test_console_server.cpp LIBS bws_console)
bws_add_test(test_console_session SOURCES test_console_session.cpp LIBS bws_console bws_sim bws_capture_read)
