# datasets: .bwsds files, cohorts, cycle pairing, recorded-data conversion,
# template baseline and metrics.
pkg_check_modules(SODIUM_TEST REQUIRED IMPORTED_TARGET libsodium)
bws_add_test(test_datasets
  SOURCES test_dataset_file.cpp test_pairing.cpp test_cohort.cpp test_metrics.cpp test_flexion_table.cpp test_c3d.cpp
          test_nexus_export.cpp test_gaittoolbox.cpp
  LIBS bws_datasets bws_estimation bws_subject bws_kinematics PkgConfig::SODIUM_TEST)
