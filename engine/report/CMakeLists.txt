# report: self-contained HTML reports with inline SVG plots (`bws report`, docs/report.md).
# The renderers use only the analysis *types* (header-only structs), so the
# library builds before bws_analysis exists; `bws report` needs the analysis
# functions, and learns through BWS_REPORT_WITH_ANALYSIS whether it has them.
add_library(bws_report svg.cpp html.cpp lift_trace.cpp session_report.cpp comparison_report.cpp)
target_include_directories(bws_report PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_report PUBLIC bws_capture_read bws_core)
if(TARGET bws_analysis)
  target_link_libraries(bws_report PUBLIC bws_analysis)
  target_compile_definitions(bws_report INTERFACE BWS_REPORT_WITH_ANALYSIS=1)
endif()
