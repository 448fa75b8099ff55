# identification: harness and lift model from recorded step / sine-sweep
# responses (Ceres), and controller gains from the identified model
# (docs/identification.md).
add_library(bws_identification response_record.cpp harness_fit.cpp lift_fit.cpp identify.cpp gains.cpp)
target_include_directories(bws_identification PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_identification PUBLIC bws_core Ceres::ceres)
