# subject: the virtual walker (anthropometrics, healthy and hemiplegic gait,
# CoM truth from leg geometry) and the simulated IMUs on it.
add_library(bws_subject anthropometrics.cpp gait_curves.cpp walker.cpp imu_sim.cpp)
target_include_directories(bws_subject PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_subject PUBLIC bws_core)
