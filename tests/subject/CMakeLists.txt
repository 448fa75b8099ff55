# subject tests: the virtual walker and the IMU simulator.
bws_add_test(test_subject SOURCES test_walker.cpp test_walker_gait.cpp test_walker_com.cpp test_imu_sim.cpp LIBS bws_subject)
