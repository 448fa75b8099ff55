# estimation: the CoM-height LSTM (model, fast inference, training, model
# files, worker thread) and its datasets. Depends on core only (never on
# subject or kinematics). docs/estimation.md.

option(BWS_ESTIMATION_AVX2 "Compile the LSTM kernels with AVX2+FMA (checked at run time)" ON)

add_library(bws_estimation
  model.cpp
  model_file.cpp
  predictor.cpp
  network.cpp
  training.cpp
  checkpoint.cpp
  features.cpp
  worker.cpp
  reference.cpp
  cpu_check.cpp)

target_include_directories(bws_estimation PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_estimation PUBLIC bws_core Threads::Threads
  PRIVATE Eigen3::Eigen)
# Eigen's alignment ABI is pinned to 16 bytes in every TU of this library so
# that objects Eigen lays out here match the rest of the program (built without
# AVX, linking Ceres); Eigen then uses unaligned AVX loads. No Eigen type
# appears in a public header of this library.
target_compile_definitions(bws_estimation PRIVATE EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
if(BWS_ESTIMATION_AVX2)
  # Only the kernels (network.cpp, the one file that uses Eigen) get AVX2+FMA:
  # inline library code (std, nlohmann) compiled elsewhere in this library then
  # cannot be picked by the linker for the rest of the program, and the CPU
  # check (cpu_check.cpp) still runs on any x86-64. network.cpp includes Eigen
  # under a name of its own, so its AVX2 Eigen kernels cannot be either.
  set_source_files_properties(network.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  target_compile_definitions(bws_estimation PRIVATE BWS_ESTIMATION_AVX2=1)
endif()

# Datasets (.bwsds files), the per-speed template and linear baselines, subject
# adaptation and the accuracy
# metrics: plain C++, no kernels (owned by the dataset engineer, docs/datasets.md).
target_sources(bws_estimation PRIVATE dataset.cpp metrics.cpp template_baseline.cpp linear_baseline.cpp adaptation.cpp)
