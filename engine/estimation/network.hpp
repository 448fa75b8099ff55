#pragma once
// The LSTM forward pass and its backpropagation through time, written once as
// a template on the scalar type: float for training and inference, double for
// the gradient check. Eigen stays inside network.cpp (explicit instantiations
// for float and double); this header exposes raw pointers only, so no Eigen
// code compiled with this library's AVX2 flags leaks into other TUs.
//
// Data layout of a batch of B sequences of S steps: column j = t*B + b, so the
// columns of step t are contiguous.
//   inputs : arch.inputs  x (S*B), column-major, already normalised
//   targets: arch.outputs x (S*B), column-major, normalised
//   outputs: arch.outputs x (S*B)
// Parameters: the flat vector of model.hpp.
//
// Loss = sum over the batch slice of (y - target)^2 / denom. The caller picks
// denom = (sequences in the WHOLE batch) * S * outputs, so slices computed by
// different workers add up to the batch MSE; gradients are ADDED to `grad`.

#include "estimation/model.hpp"

#include <memory>

namespace bws::estimation {

template <typename T>
class Network {
 public:
  // steps: sequence length; max_batch: sequences per call at most. All
  // buffers for max_batch are allocated here.
  Network(const LstmArchitecture& arch, int max_batch);
  ~Network();
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;

  // Forward pass for `batch` (<= max_batch) sequences; writes outputs.
  // Allocation-free when batch == max_batch == 1 (the predictor's case).
  void forward(const T* params, const T* inputs, int batch, T* outputs);
  // Forward + BPTT. Returns the slice's loss (see above); grad may be null.
  T loss_and_gradient(const T* params, const T* inputs, const T* targets, int batch, T denom, T* grad);
  // Bytes held by the activation buffers (excludes the parameters).
  size_t state_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Batch-1 inference (LstmPredictor): the same equations as Network<float>
// forward, in a layout built for one sequence at a time. The weights are
// repacked at construction (a copy: `params` need not outlive the kernel):
// units in groups of one SIMD packet (P = 8 floats with AVX2), and for each
// group the four gates' rows of W_h interleaved column by column, so the
// recurrent product streams one contiguous array per step and the gate
// activations and the c/h update of a group follow its product directly.
// Pre-activations are summed in a fixed order (no address-dependent
// peeling), so results are deterministic; they differ from Network<float>
// at float rounding level (another summation order), not bit for bit.
// All buffers are allocated here; run() does not allocate (test_allocation).
class InferenceKernel {
 public:
  InferenceKernel(const LstmArchitecture& arch, const float* params);
  ~InferenceKernel();
  InferenceKernel(const InferenceKernel&) = delete;
  InferenceKernel& operator=(const InferenceKernel&) = delete;

  // inputs: steps x arch.inputs, row-major, normalised; outputs: steps x
  // arch.outputs, row-major, normalised (the layout of Network::forward with
  // batch 1).
  void run(const float* inputs, float* outputs);
  // Activation buffers, and the repacked weights (units padded to a
  // multiple of the packet size; equal to the flat vector's size when the
  // units are a multiple of it, as for 2 x 120).
  size_t state_bytes() const;
  size_t weight_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

extern template class Network<float>;
extern template class Network<double>;

}  // namespace bws::estimation
