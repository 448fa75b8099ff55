# Capture: LogReader read speed on a session log (figures for docs/capture.md).
bws_add_program(bench_log_reader bws_capture_read)

# Capture: CPU cost of the publisher + SessionWriter at full rate, real-time paced.
bws_add_program(bench_capture_overhead bws_control bws_capture_read bws_capture)
