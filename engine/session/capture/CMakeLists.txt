# capture: the session-folder writer (events.lcmlog, csv/, manifest.json).
add_library(bws_capture session_writer.cpp session_id.cpp atomic_file.cpp)
target_include_directories(bws_capture PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_capture PUBLIC bws_msgs bws_core)
target_compile_definitions(bws_capture PRIVATE BWS_SOFTWARE_VERSION="${PROJECT_VERSION}")
