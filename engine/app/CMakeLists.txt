# app: the `bws` program. One file per subcommand; shared option parsing in cli.*.
add_executable(bws main.cpp cli.cpp estimation_report.cpp subject_walker.cpp cmd_sim_rig.cpp
  cmd_simulate.cpp cmd_kinematics.cpp cmd_dataset.cpp cmd_train.cpp cmd_eval.cpp cmd_adapt.cpp cmd_estimate.cpp cmd_can.cpp cmd_identify.cpp cmd_sim_drive.cpp cmd_protocol.cpp cmd_run.cpp real_time_option.cpp protocol_modules.cpp cmd_sessions.cpp
  cmd_replay.cpp cmd_analyze.cpp cmd_report.cpp)
target_include_directories(bws PRIVATE ${PROJECT_SOURCE_DIR}/engine)
foreach(lib bws_report bws_analysis)
  if(TARGET ${lib})
    target_link_libraries(bws PRIVATE ${lib})
  endif()
endforeach()
target_link_libraries(bws PRIVATE bws_live bws_replay bws_capture_read bws_protocol_session bws_approval bws_sim_experiments bws_simcan bws_sim bws_canopen bws_can bws_simulation bws_datasets bws_estimation bws_kinematics bws_core)
# bws monitor: the live read-only session view (session/monitor).
target_sources(bws PRIVATE cmd_monitor.cpp)
target_link_libraries(bws PRIVATE bws_monitor)
# The shipped default model (docs/estimation.md says how it was trained).
target_compile_definitions(bws PRIVATE
  BWS_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/engine/estimation/models/default.bwsm")
# bws console: the client of a session's console socket (session/console); libedit
# (BSD) gives line editing, history and completion when it is installed.
target_sources(bws PRIVATE cmd_console.cpp)
target_link_libraries(bws PRIVATE bws_console)
pkg_check_modules(libedit IMPORTED_TARGET libedit)
if(libedit_FOUND)
  target_link_libraries(bws PRIVATE PkgConfig::libedit)
  target_compile_definitions(bws PRIVATE BWS_HAVE_LIBEDIT=1)
else()
  message(STATUS "libedit not found: bws console runs without line editing, history and completion")
endif()
