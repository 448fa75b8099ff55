# motion tests; planning/ has its own folder.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/planning/CMakeLists.txt)
  add_subdirectory(planning)
endif()
