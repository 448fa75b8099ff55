# hardware: device back-ends behind interfaces the engine declares
# (engine/core/devices.hpp): the CAN bus and its back-ends, the CANopen master
# and CiA 402 drives, device codecs, and the simulated plant.
foreach(dir can canopen devices sim simcan live)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
