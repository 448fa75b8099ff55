// LSTM forward and BPTT (see network.hpp), paper eq. (9)-(12):
//   [i f g o] = act(W_x x_t + W_h h_{t-1} + b),  i, f, o sigmoid, g tanh
//   c_t = f * c_{t-1} + i * g,   h_t = o * tanh(c_t),   y_t = W_y h_t + b_y
// One template serves float (training, inference) and double (gradient check).
#include "estimation/network.hpp"

#include "core/error.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

namespace bws::estimation {
namespace {

template <typename T>
using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <typename T>
using CMapRM = Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
template <typename T>
using MapRM = Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
template <typename T>
using CMapV = Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>;
template <typename T>
using MapV = Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>;

// Eigen packs GEMM operands on the stack below EIGEN_STACK_ALLOCATION_LIMIT
// (128 KB) and on the heap above it. Splitting the stacked-gate input
// projection into row chunks of this many rows keeps the packed left operand
// small, so the batch-1 inference path never reaches malloc.
constexpr int kRowChunk = 120;

// sigmoid through tanh: Eigen vectorises tanh for float (a rational
// approximation, accurate to a few ulp), not exp-based sigmoid.
template <typename Block>
void sigmoid_inplace(Block&& x) {
  using S = typename std::decay_t<Block>::Scalar;
  x = (x.array() * S(0.5)).tanh() * S(0.5) + S(0.5);
}

// Activation buffers live at 64-byte aligned addresses. Eigen peels the
// first elements of a vectorised loop until the address is packet-aligned and
// computes them with its scalar path; for tanh (a polynomial evaluated with
// FMA in the packet path) scalar and packet results can differ in the last
// bit. With a malloc'd base that is only 16-byte aligned, WHICH elements are
// peeled would depend on where the heap put the buffer, and a resumed run
// would not reproduce an uninterrupted one. Fixed alignment makes the split
// a function of the sizes only.
template <typename T>
struct Buf {
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T, Free> p;
  Eigen::Index rows = 0, cols = 0;
  void resize(Eigen::Index r, Eigen::Index c) {
    if (r * c != rows * cols || !p) {
      const size_t bytes = (static_cast<size_t>(std::max<Eigen::Index>(r * c, 1)) * sizeof(T) + 63) / 64 * 64;
      p.reset(static_cast<T*>(std::aligned_alloc(64, bytes)));
      if (!p) throw std::bad_alloc();
    }
    rows = r;
    cols = c;
  }
  Eigen::Map<Mat<T>> m() { return Eigen::Map<Mat<T>>(p.get(), rows, cols); }
  Eigen::Map<const Mat<T>> m() const { return Eigen::Map<const Mat<T>>(p.get(), rows, cols); }
  Eigen::Index size() const { return rows * cols; }
};

}  // namespace

template <typename T>
struct Network<T>::Impl {
  LstmArchitecture a;
  ParamLayout p;
  int max_batch = 0;
  int batch = -1;
  std::vector<Buf<T>> G, C, TC, Hs;  // per layer; G holds the activated gates
  Buf<T> Y, dY, dH, dHbelow, dG, dhrec, dc, dcn, bsum;

  // grad[0..rows) += row sums of m. Eigen's rowwise().sum() into an
  // arbitrary destination picks scalar or packet reductions per row by the
  // destination's address, changing the summation order; column-by-column
  // accumulation into an aligned buffer adds in one fixed order.
  void add_row_sums(const Eigen::Map<Mat<T>>& m, T* grad) {
    auto acc = bsum.m().topRows(m.rows());
    acc.setZero();
    for (Eigen::Index j = 0; j < m.cols(); ++j) acc += m.col(j);
    MapV<T>(grad, m.rows()) += acc;
  }

  void ensure(int b) {
    if (b < 1 || b > max_batch)
      throw Error("Network: batch " + std::to_string(b) + " outside 1.." + std::to_string(max_batch));
    if (b == batch) return;
    batch = b;
    const Eigen::Index sb = static_cast<Eigen::Index>(a.steps) * b, H = a.units;
    for (int l = 0; l < a.layers; ++l) {
      G[static_cast<size_t>(l)].resize(4 * H, sb);
      C[static_cast<size_t>(l)].resize(H, sb);
      TC[static_cast<size_t>(l)].resize(H, sb);
      Hs[static_cast<size_t>(l)].resize(H, sb);
    }
    Y.resize(a.outputs, sb);
  }
  // Backward buffers only when a gradient is asked for: inference keeps to
  // the forward state (state_bytes < 1 MB for 2 x 120).
  void ensure_backward() {
    const Eigen::Index sb = static_cast<Eigen::Index>(a.steps) * batch, H = a.units;
    if (dG.cols == sb && dhrec.cols == batch) return;
    dY.resize(a.outputs, sb);
    dH.resize(H, sb);
    dHbelow.resize(H, sb);
    dG.resize(4 * H, sb);
    dhrec.resize(H, batch);
    dc.resize(H, batch);
    dcn.resize(H, batch);
    bsum.resize(std::max<Eigen::Index>(4 * H, a.outputs), 1);
  }

  void forward(const T* params, const T* inputs) {
    const Eigen::Index H = a.units, B = batch, S = a.steps, sb = S * B;
    for (int l = 0; l < a.layers; ++l) {
      const auto& lo = p.layer[static_cast<size_t>(l)];
      const CMapRM<T> Wx(params + lo.wx, 4 * H, lo.in), Wh(params + lo.wh, 4 * H, H);
      const CMapV<T> bias(params + lo.b, 4 * H);
      auto g = G[static_cast<size_t>(l)].m();
      auto c = C[static_cast<size_t>(l)].m();
      auto tc = TC[static_cast<size_t>(l)].m();
      auto h = Hs[static_cast<size_t>(l)].m();
      // Input part of all steps at once: one matrix-matrix product per chunk.
      auto project = [&](const auto& in) {
        for (Eigen::Index r0 = 0; r0 < 4 * H; r0 += kRowChunk) {
          const Eigen::Index rc = std::min<Eigen::Index>(kRowChunk, 4 * H - r0);
          g.middleRows(r0, rc).noalias() = Wx.middleRows(r0, rc) * in;
        }
      };
      if (l == 0)
        project(Eigen::Map<const Mat<T>>(inputs, lo.in, sb));
      else
        project(Hs[static_cast<size_t>(l) - 1].m());
      g.colwise() += bias;
      for (Eigen::Index t = 0; t < S; ++t) {
        auto gt = g.middleCols(t * B, B);
        if (t > 0) gt.noalias() += Wh * h.middleCols((t - 1) * B, B);
        sigmoid_inplace(gt.topRows(2 * H));
        gt.middleRows(2 * H, H) = gt.middleRows(2 * H, H).array().tanh();
        sigmoid_inplace(gt.bottomRows(H));
        auto ct = c.middleCols(t * B, B);
        ct = gt.topRows(H).array() * gt.middleRows(2 * H, H).array();
        if (t > 0) ct.array() += gt.middleRows(H, H).array() * c.middleCols((t - 1) * B, B).array();
        auto tct = tc.middleCols(t * B, B);
        tct = ct.array().tanh();
        h.middleCols(t * B, B) = gt.bottomRows(H).array() * tct.array();
      }
    }
    const CMapRM<T> Wy(params + p.wy, a.outputs, H);
    const CMapV<T> by(params + p.by, a.outputs);
    auto y = Y.m();
    if (a.outputs == 1) {
      // A row-vector destination known at compile time: Eigen's GEMV would
      // otherwise copy the result through a heap temporary.
      Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>> yrow(Y.p.get(), 1, sb);
      yrow.noalias() = Wy.row(0) * Hs.back().m();
    } else {
      y.noalias() = Wy * Hs.back().m();
    }
    y.colwise() += by;
  }

  T backward(const T* params, const T* inputs, const T* targets, T denom, T* grad) {
    ensure_backward();
    const Eigen::Index H = a.units, B = batch, S = a.steps, sb = S * B;
    const Eigen::Map<const Mat<T>> tgt(targets, a.outputs, sb);
    auto dy = dY.m();
    dy = Y.m() - tgt;
    // Sum of squares in a plain loop: a fixed order whatever the alignment.
    T sq = 0;
    for (Eigen::Index k = 0; k < dy.size(); ++k) sq += dy.data()[k] * dy.data()[k];
    const T loss = sq / denom;
    if (!grad) return loss;
    dy *= T(2) / denom;
    const CMapRM<T> Wy(params + p.wy, a.outputs, H);
    MapRM<T>(grad + p.wy, a.outputs, H).noalias() += dy * Hs.back().m().transpose();
    add_row_sums(dy, grad + p.by);
    dH.m().noalias() = Wy.transpose() * dy;
    for (int l = a.layers - 1; l >= 0; --l) {
      const auto& lo = p.layer[static_cast<size_t>(l)];
      const CMapRM<T> Wx(params + lo.wx, 4 * H, lo.in), Wh(params + lo.wh, 4 * H, H);
      const auto g = G[static_cast<size_t>(l)].m();
      const auto c = C[static_cast<size_t>(l)].m();
      const auto tc = TC[static_cast<size_t>(l)].m();
      auto dHm = dH.m();
      auto dGm = dG.m();
      auto dhr = dhrec.m();
      auto dcm = dc.m();
      auto dcnm = dcn.m();
      dhr.setZero();
      dcnm.setZero();
      for (Eigen::Index t = S - 1; t >= 0; --t) {
        auto dh = dHm.middleCols(t * B, B);
        dh += dhr;  // gradient from h_t's use at step t+1
        const auto gt = g.middleCols(t * B, B);
        const auto i = gt.topRows(H).array(), f = gt.middleRows(H, H).array();
        const auto gg = gt.middleRows(2 * H, H).array(), o = gt.bottomRows(H).array();
        const auto tct = tc.middleCols(t * B, B).array();
        dcm = dh.array() * o * (T(1) - tct.square()) + dcnm.array();
        auto dgt = dGm.middleCols(t * B, B);
        dgt.topRows(H) = dcm.array() * gg * i * (T(1) - i);
        if (t > 0)
          dgt.middleRows(H, H) = dcm.array() * c.middleCols((t - 1) * B, B).array() * f * (T(1) - f);
        else
          dgt.middleRows(H, H).setZero();
        dgt.middleRows(2 * H, H) = dcm.array() * i * (T(1) - gg.square());
        dgt.bottomRows(H) = dh.array() * tct * o * (T(1) - o);
        dcnm = dcm.array() * f;
        if (t > 0) dhr.noalias() = Wh.transpose() * dgt;
      }
      if (l > 0)
        MapRM<T>(grad + lo.wx, 4 * H, lo.in).noalias() += dGm * Hs[static_cast<size_t>(l) - 1].m().transpose();
      else
        MapRM<T>(grad + lo.wx, 4 * H, lo.in).noalias() += dGm * Eigen::Map<const Mat<T>>(inputs, lo.in, sb).transpose();
      if (S > 1)
        MapRM<T>(grad + lo.wh, 4 * H, H).noalias() +=
            dGm.rightCols((S - 1) * B) * Hs[static_cast<size_t>(l)].m().leftCols((S - 1) * B).transpose();
      add_row_sums(dGm, grad + lo.b);
      if (l > 0) {
        dHbelow.m().noalias() = Wx.transpose() * dGm;
        std::swap(dH, dHbelow);
      }
    }
    return loss;
  }
};

template <typename T>
Network<T>::Network(const LstmArchitecture& arch, int max_batch) : impl_(std::make_unique<Impl>()) {
  validate_architecture(arch);
  if (max_batch < 1) throw Error("Network: max_batch " + std::to_string(max_batch) + " must be >= 1");
  impl_->a = arch;
  impl_->p = param_layout(arch);
  impl_->max_batch = max_batch;
  const auto n = static_cast<size_t>(arch.layers);
  impl_->G.resize(n);
  impl_->C.resize(n);
  impl_->TC.resize(n);
  impl_->Hs.resize(n);
  impl_->ensure(max_batch);
}

template <typename T>
Network<T>::~Network() = default;

template <typename T>
void Network<T>::forward(const T* params, const T* inputs, int batch, T* outputs) {
  impl_->ensure(batch);
  impl_->forward(params, inputs);
  Eigen::Map<Mat<T>>(outputs, impl_->Y.rows, impl_->Y.cols) = impl_->Y.m();
}

template <typename T>
T Network<T>::loss_and_gradient(const T* params, const T* inputs, const T* targets, int batch, T denom, T* grad) {
  impl_->ensure(batch);
  impl_->forward(params, inputs);
  return impl_->backward(params, inputs, targets, denom, grad);
}

template <typename T>
size_t Network<T>::state_bytes() const {
  size_t n = static_cast<size_t>(impl_->Y.size());
  for (size_t l = 0; l < impl_->G.size(); ++l)
    n += static_cast<size_t>(impl_->G[l].size() + impl_->C[l].size() + impl_->TC[l].size() + impl_->Hs[l].size());
  n += static_cast<size_t>(impl_->dY.size() + impl_->dH.size() + impl_->dHbelow.size() + impl_->dG.size() +
                           impl_->dhrec.size() + impl_->dc.size() + impl_->dcn.size());
  return n * sizeof(T);
}

template class Network<float>;
template class Network<double>;

}  // namespace bws::estimation
