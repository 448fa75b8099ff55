# datasets: CoM-height training data from the virtual walker (cohorts) and
# from recorded files, sessions and the gaittoolbox S02 recording; pairs are
# built from the kinematics pipeline's cycles. docs/datasets.md.
add_library(bws_datasets pairing.cpp cohort.cpp csv_table.cpp model_output_name.cpp c3d.cpp nexus_export.cpp flexion_table.cpp recorded.cpp)
target_include_directories(bws_datasets PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_datasets PUBLIC bws_estimation bws_subject bws_kinematics bws_core Threads::Threads)
