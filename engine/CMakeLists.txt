# Order follows the dependency direction: core first, app last.
add_subdirectory(core)
add_subdirectory(msgs)
add_subdirectory(subject)
add_subdirectory(kinematics)
add_subdirectory(estimation)
add_subdirectory(datasets)
add_subdirectory(session)
add_subdirectory(app)
