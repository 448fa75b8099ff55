# The protocol script's own thread and its gate into the session
# (engine/session/protocol/script_thread, gated_host; session/control/session_gate).
bws_add_test(test_script_thread SOURCES test_script_thread.cpp LIBS bws_protocol_session)
