# capture tests: reading logs back (LogReader on hand-built damaged logs) and
# the exports. The CLI side (list, verify, export on real sessions) is
# tests/integration/test_sessions_cli.cpp; LCM tool interop lcm_interop.py.
bws_add_test(test_log_reader SOURCES test_log_reader.cpp test_log_export.cpp LIBS bws_capture_read bws_capture)
