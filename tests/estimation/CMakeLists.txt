bws_add_test(test_estimation
  SOURCES test_model_file.cpp test_predictor.cpp test_gradient.cpp test_training.cpp test_worker.cpp
          test_allocation.cpp test_adaptation.cpp
  LIBS bws_estimation Eigen3::Eigen)  # Eigen: linear_baseline.hpp (synthetic.hpp's with_skip)
