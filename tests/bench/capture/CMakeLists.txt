# Capture: LogReader read speed on a session log (figures for docs/capture.md).
bws_add_program(bench_log_reader bws_capture_read)
