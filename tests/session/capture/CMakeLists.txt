# capture tests: reading logs back (LogReader on hand-built damaged logs) and
# the exports. The CLI side (list, verify, export on real sessions) is
# tests/integration/test_sessions_cli.cpp; LCM tool interop lcm_interop.py.
bws_add_test(test_log_reader SOURCES test_log_reader.cpp test_log_export.cpp LIBS bws_capture_read bws_capture)

# Capture hardening (issue 6): kill -9 trials on real-time lift sessions, a full
# disk and a read-only folder in a private mount namespace, manifests that do
# not match their log. They run the real `bws`, like tests/integration.
# The kill -9 trials run SCHED_FIFO real-time sessions: alone (SERIAL).
foreach(t test_crash_safety test_capture_mounts test_manifest_mismatch)
  set(serial)
  if(t STREQUAL test_crash_safety)
    set(serial SERIAL)
  endif()
  bws_add_test(${t} ${serial} SOURCES ${t}.cpp LIBS bws_capture_read bws_core)
  target_compile_definitions(${t} PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
  add_dependencies(${t} bws)
endforeach()
# SessionWriter's manifest reserve (full disk) and its fsync thread.
bws_add_test(test_writer_reserve SOURCES test_writer_reserve.cpp LIBS bws_capture_read bws_capture)
