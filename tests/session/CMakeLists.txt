# session tests: capture (the session-folder writer).
bws_add_test(test_capture SOURCES test_session_writer.cpp LIBS bws_capture)
add_subdirectory(capture)
foreach(dir supervisor control lift replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(monitor)  # bws monitor (engine/session/monitor)
