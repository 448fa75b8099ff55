# session: the loop, supervisor, protocol host, capture and replay.
add_subdirectory(capture)
foreach(dir supervisor control lift)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# simulation: the `bws simulate` session (walker + simulated IMUs through kinematics).
add_library(bws_simulation simulation/simulate.cpp simulation/sample_source.cpp simulation/com_estimator.cpp simulation/lift_session.cpp)
target_include_directories(bws_simulation PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_simulation PUBLIC bws_lift_loop bws_subject bws_kinematics bws_estimation bws_capture bws_control bws_msgs bws_core)

# protocol: a Lua protocol script driving a simulated session (`bws run --sim`, `bws check`).
add_library(bws_protocol_session protocol/script_session.cpp protocol/script_thread.cpp)
target_include_directories(bws_protocol_session PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_protocol_session PUBLIC bws_simulation bws_lua_engine bws_supervisor)

# replay: a recorded log driving the same engine (`bws replay`).
add_library(bws_replay replay/recorded_log.cpp replay/log_source.cpp replay/recorded_plant.cpp
  replay/recorded_requests.cpp replay/replay.cpp)
target_include_directories(bws_replay PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_replay PUBLIC bws_simulation bws_capture_read bws_msgs bws_core)

# monitor: what `bws monitor` shows of a live session, fed decoded messages (no LCM here).
add_library(bws_monitor monitor/monitor_state.cpp monitor/monitor_render.cpp)
target_include_directories(bws_monitor PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_monitor PUBLIC bws_msgs bws_core)

# console: `bws console`'s server side: the owner-only local socket, the REPL in
# the session's sandbox, the link-loss watch (engine/session/console, docs/console.md).
# The protocol library gains the bridge both Lua callers share (session_host).
target_sources(bws_protocol_session PRIVATE protocol/session_host.cpp)
add_library(bws_console console/wire.cpp console/unix_address.cpp console/console_server.cpp console/console_eval.cpp console/console_driver.cpp)
target_include_directories(bws_console PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_console PUBLIC bws_protocol_session bws_simulation bws_lua_engine bws_msgs bws_core)
