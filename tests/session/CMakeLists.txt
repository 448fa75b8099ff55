# session tests: capture (the session-folder writer).
bws_add_test(test_capture SOURCES test_session_writer.cpp LIBS bws_capture)
