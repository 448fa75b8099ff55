# capture: the session-folder writer (events.lcmlog, csv/, manifest.json).
add_library(bws_capture session_writer.cpp session_id.cpp atomic_file.cpp)
target_include_directories(bws_capture PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_capture PUBLIC bws_msgs bws_core)
target_compile_definitions(bws_capture PRIVATE BWS_SOFTWARE_VERSION="${PROJECT_VERSION}")

# capture_read: reading sessions back (robust log reader, list/verify, exports).
# bws_estimation only for the SHA-256 of recorded input files.
add_library(bws_capture_read log_reader.cpp session_check.cpp log_export.cpp)
target_include_directories(bws_capture_read PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_capture_read PUBLIC bws_msgs bws_core)
