bws_add_test(test_device_codecs SOURCES test_imu_frames.cpp test_imu_clock_sync.cpp test_imu_resampler.cpp
  test_imu_receiver.cpp test_load_cell_can.cpp LIBS bws_device_codecs bws_can)
