# Fault tests of the whole lift session (simulated rig, SimClock): docs/faults.md.
bws_add_test(test_lift_faults SOURCES test_faults.cpp fault_run.cpp LIBS bws_simulation bws_sim bws_simcan)
target_compile_definitions(test_lift_faults PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
