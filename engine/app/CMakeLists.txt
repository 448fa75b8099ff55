# app: the `bws` program. One file per subcommand; shared option parsing in cli.*.
add_executable(bws main.cpp cli.cpp cmd_simulate.cpp cmd_kinematics.cpp)
target_include_directories(bws PRIVATE ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws PRIVATE bws_simulation bws_kinematics bws_core)
