# Supervisor: cost of one tick() (all watchdogs) on a healthy and on a faulting session.
bws_add_program(bench_supervisor bws_supervisor benchmark::benchmark)
