# Replay: a recorded log driving the engine (engine/session/replay).
bws_add_test(test_replay SOURCES test_replay.cpp LIBS bws_replay bws_sim bws_capture_read)
target_compile_definitions(test_replay PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
