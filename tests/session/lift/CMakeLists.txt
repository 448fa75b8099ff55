# Fault tests of the whole lift session (simulated rig, SimClock): docs/faults.md.
bws_add_test(test_lift_faults SOURCES test_faults.cpp fault_run.cpp LIBS bws_simulation bws_sim bws_simcan)
target_compile_definitions(test_lift_faults PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
# Planned lift moves in the session workflow (phase change, rest, recovery): docs/planning.md.
bws_add_test(test_lift_moves SOURCES test_lift_moves.cpp LIBS bws_simulation bws_sim)
target_compile_definitions(test_lift_moves PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
# The lift loop alone on the simulated plant (tests/support/loop_rig.hpp).
bws_add_test(test_lift_loop SOURCES test_belt_demand.cpp LIBS bws_lift_loop bws_sim)
# Sensing latency: a delayed IMU stream, stated or not, against the walker's truth.
bws_add_test(test_sensing_latency SOURCES test_sensing_latency.cpp LIBS bws_simulation)
target_compile_definitions(test_sensing_latency PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
