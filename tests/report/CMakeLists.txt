# report: the SVG layer and the HTML builder (GoogleTest), and the page as
# headless Chromium renders it (report_page.py).
bws_add_test(test_report_svg SOURCES test_svg.cpp LIBS bws_report)
bws_add_test(test_report_html SOURCES test_report.cpp LIBS bws_report)

# Writes the synthetic session/comparison reports and what their pages must show.
add_executable(bws_report_fixture report_fixture.cpp)
target_link_libraries(bws_report_fixture PRIVATE bws_report)
target_include_directories(bws_report_fixture PRIVATE ${PROJECT_SOURCE_DIR}/tests)

# Debian's chromium (tools/install-deps). Not found -> the test FAILS naming the
# package: CI installs it, and a report nobody rendered is not tested.
find_program(BWS_CHROMIUM NAMES chromium chromium-browser)
if(NOT BWS_CHROMIUM)
  set(BWS_CHROMIUM "chromium-not-found")
endif()
add_test(NAME report.chromium_page
  COMMAND ${BWS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/report_page.py
          $<TARGET_FILE:bws_report_fixture> ${BWS_CHROMIUM} ${CMAKE_CURRENT_BINARY_DIR}/page)
set_tests_properties(report.chromium_page PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" TIMEOUT 300)

# The command itself (needs the analysis library for to_json and analyze_session).
if(TARGET bws_analysis)
  bws_add_test(test_report_cli SOURCES test_report_cli.cpp LIBS bws_report bws_analysis)
  target_compile_definitions(test_report_cli PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
  add_dependencies(test_report_cli bws)
endif()
