# The Jupyter notebooks in notebooks/, executed with nbconvert under Debian's
# /usr/bin/python3 on fixture sessions (short_study.lua, three virtual
# subjects); their tables are checked against numbers the script computes
# itself from the raw CSV rows and log bytes.
add_test(NAME notebooks.execute
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_notebooks.py
          $<TARGET_FILE:bws> ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(notebooks.execute PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools/python:${BWS_PYTHON_DIR};BWS_PYTHON_DIR=${BWS_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 900)
