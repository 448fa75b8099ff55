# Replay: CPU time per second of session of `bws replay` (figures for docs/replay.md).
bws_add_program(bench_replay bws_replay bws_sim bws_capture_read)
