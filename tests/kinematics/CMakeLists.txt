# kinematics tests; none needs ../shared. The walker supplies realistic gait
# for the pipeline tests.
bws_add_test(test_kinematics
  SOURCES test_readers.cpp test_calibration.cpp test_angles.cpp test_segmentation.cpp
          test_allocation.cpp test_walker_pipeline.cpp test_mounting_file.cpp test_marker_events.cpp
  LIBS bws_kinematics bws_subject bws_core)
