# Replay regression: the committed walker logs (logs/) replayed with
# `bws replay` against the goldens (golden/); regression.py says what is
# compared and with which tolerances. Regenerate deliberately: tools/regen-goldens.
add_test(NAME regression.replay_goldens
  COMMAND ${BWS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/regression.py check $<TARGET_FILE:bws>)
set_tests_properties(regression.replay_goldens PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools/python:${BWS_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 900)
