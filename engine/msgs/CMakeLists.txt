# msgs: the LCM message types of every stream (one .lcm per message, package
# bws), generated at build time into the build tree:
#   C++    include/bws/<type>.hpp       (lcm-gen -x)
#   Python ${CMAKE_BINARY_DIR}/python/bws/<type>.py   (lcm-gen -p)
#   C++    include/bws/{channels,csv,pattern,texts}.hpp, csv.cpp   (tools/lcm_csv_gen.py)
# All three read the same .lcm files, so nothing is written twice by hand.

file(GLOB bws_msg_lcm CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
list(SORT bws_msg_lcm)

set(gen_inc ${CMAKE_CURRENT_BINARY_DIR}/include)
set(gen_dir ${gen_inc}/bws)
set(BWS_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "lcm-gen Python output (package bws)")
set(py_dir ${BWS_PYTHON_DIR}/bws)

set(lcm_hpp "")
set(lcm_py ${py_dir}/__init__.py)
foreach(f IN LISTS bws_msg_lcm)
  get_filename_component(t ${f} NAME_WE)
  list(APPEND lcm_hpp ${gen_dir}/${t}.hpp)
  list(APPEND lcm_py ${py_dir}/${t}.py)
endforeach()

# lcm-gen -p appends to an existing __init__.py; removing it first keeps the
# package listing exactly the current set of types.
add_custom_command(
  OUTPUT ${lcm_hpp} ${lcm_py}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_inc} ${BWS_PYTHON_DIR}
  COMMAND ${CMAKE_COMMAND} -E rm -f ${py_dir}/__init__.py
  COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${gen_inc} -p --ppath ${BWS_PYTHON_DIR} ${bws_msg_lcm}
  DEPENDS ${bws_msg_lcm}
  COMMENT "lcm-gen: C++ and Python for ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm"
  VERBATIM)

set(csv_gen ${PROJECT_SOURCE_DIR}/tools/lcm_csv_gen.py)
set(csv_out ${gen_dir}/channels.hpp ${gen_dir}/csv.hpp ${gen_dir}/csv.cpp ${gen_dir}/pattern.hpp ${gen_dir}/texts.hpp)
add_custom_command(
  OUTPUT ${csv_out}
  COMMAND ${BWS_PYTHON3} ${csv_gen} --out ${gen_dir} ${bws_msg_lcm}
  DEPENDS ${bws_msg_lcm} ${csv_gen}
  COMMENT "lcm_csv_gen: channel table and CSV writers"
  VERBATIM)

add_custom_target(bws_msgs_gen DEPENDS ${lcm_hpp} ${lcm_py} ${csv_out})

add_library(bws_msgs STATIC csv_format.cpp ${gen_dir}/csv.cpp)
add_dependencies(bws_msgs bws_msgs_gen)
target_include_directories(bws_msgs PUBLIC ${PROJECT_SOURCE_DIR}/engine)
# SYSTEM: lcm-gen's headers are not ours to keep warning-free under -Wpedantic.
target_include_directories(bws_msgs SYSTEM PUBLIC ${gen_inc})
target_link_libraries(bws_msgs PUBLIC PkgConfig::LCM)
# LCM 1.3.1's lcm_coretypes.h decodes a double by writing its bits through an
# int64_t* into the double (__double_decode_array -> __int64_t_decode_array):
# a strict-aliasing violation that GCC -O3 miscompiles once it inlines the
# decode (bws::harness_force_t::decode read force_n back as 0 in
# Publisher.RepublishesOnALiveLcm). Everything that includes the generated
# types is therefore built without strict-aliasing assumptions.
target_compile_options(bws_msgs PUBLIC -fno-strict-aliasing)
