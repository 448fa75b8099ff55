bws_add_test(test_core SOURCES test_rotation.cpp test_mounting.cpp test_rng.cpp test_clock.cpp LIBS bws_core)
