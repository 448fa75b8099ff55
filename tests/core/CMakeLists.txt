bws_add_test(test_core SOURCES test_rotation.cpp test_mounting.cpp test_rng.cpp test_clock.cpp test_thread_role.cpp test_text.cpp LIBS bws_core)
bws_add_test(test_device_config SOURCES test_device_config.cpp LIBS bws_core)
bws_add_test(test_subject_file SOURCES test_subject_file.cpp LIBS bws_core)
