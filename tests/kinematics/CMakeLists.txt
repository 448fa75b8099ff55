# kinematics tests. The walker-based tests are compiled in when engine/subject
# provides the IMU simulator (bws_subject), and never need ../shared.
set(KIN_TEST_SOURCES test_readers.cpp test_calibration.cpp test_angles.cpp test_segmentation.cpp
    test_allocation.cpp)
set(KIN_TEST_LIBS bws_kinematics bws_core)
if(TARGET bws_subject)
  list(APPEND KIN_TEST_SOURCES test_walker_pipeline.cpp)
  list(APPEND KIN_TEST_LIBS bws_subject)
endif()
bws_add_test(test_kinematics SOURCES ${KIN_TEST_SOURCES} LIBS ${KIN_TEST_LIBS})
