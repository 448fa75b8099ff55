# analysis: gait metrics per condition of a session, and the one-way ANOVA
# across sessions (docs/analysis.md). Reads sessions back through capture_read.
find_package(Boost REQUIRED)  # header-only Boost.Math (fisher_f_distribution)
add_library(bws_analysis session_data.cpp gait_metrics.cpp session_analysis.cpp json_io.cpp analysis_json.cpp compare.cpp)
target_include_directories(bws_analysis PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_analysis PUBLIC bws_capture_read bws_core PRIVATE Boost::headers)
