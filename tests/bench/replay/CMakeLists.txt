# Replay: CPU time per second of session of `bws replay` (figures for docs/replay.md).
bws_add_program(bench_replay bws_replay bws_sim bws_capture_read)
# The same through the `bws` program with a protocol (bws run, then bws replay --script).
bws_add_program(bench_replay_protocol)
