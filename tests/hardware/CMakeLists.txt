# Tests of hardware/: one folder per hardware folder.
foreach(dir can canopen devices sim simcan)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
