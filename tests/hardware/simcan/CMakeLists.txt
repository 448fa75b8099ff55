# The simulated rig behind a CAN bus (hardware/simcan, docs/sim-drive.md).
bws_add_test(test_simcan
  SOURCES test_sim_frames.cpp test_drive_host.cpp test_can_rig.cpp test_udp_rig.cpp test_free_rig.cpp
  LIBS bws_simcan bws_simulation bws_sim bws_core Threads::Threads)

# The real `bws simulate --drive udp:PORT` against `bws sim-drive` in a child process.
bws_add_test(test_sim_drive_cli SOURCES test_sim_drive_cli.cpp LIBS bws_core)
target_compile_definitions(test_sim_drive_cli PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
add_dependencies(test_sim_drive_cli bws)
