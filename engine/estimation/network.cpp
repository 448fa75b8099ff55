// LSTM forward and BPTT (see network.hpp), paper eq. (9)-(12):
//   [i f g o] = act(W_x x_t + W_h h_{t-1} + b),  i, f, o sigmoid, g tanh
//   c_t = f * c_{t-1} + i * g,   h_t = o * tanh(c_t),   y_t = W_y h_t + b_y
// One template serves float (training, inference) and double (gradient check).
#include "estimation/network.hpp"

#include "core/error.hpp"

// This file is compiled with AVX2 (CMake BWS_ESTIMATION_AVX2). Eigen's
// kernels are templates the linker merges by name across the whole program,
// so under their own name the AVX2 builds made here could be handed to any
// other file's Eigen products (UBSan caught one: docs/estimation.md). Renamed,
// they are this file's alone; nothing of Eigen leaves it (network.hpp has raw
// pointers only).
#define Eigen bws_estimation_avx2_eigen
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

// ---------------------------------------------------------------------------
// InferenceKernel: batch-1 forward pass.
//
// Why Eigen's packet layer (internal::ploadu/pmadd/ptanh) and not Eigen
// expressions: per step the product W_h h_{t-1}, the four gate activations
// and the c/h update are fused per group of P units, with eight independent
// accumulators held in registers over the whole k loop. Expression-level
// Eigen evaluates GEMV, activations and update as separate passes over
// memory, and its row-major GEMV reduces each row horizontally (2 x 120,
// one core: 0.66 ms with Network<float>, 0.43 ms with this kernel). The
// packet layer is still Eigen's portable SIMD (Packet8f with AVX2, Packet4f
// with SSE), and ptanh is the rational tanh that Eigen's .tanh() uses in
// training. The input projection of all steps stays an Eigen GEMM.
// Tried and dropped: activations in a separate pass after all groups'
// products (slower, 0.45 ms), GEMM row chunks aligned to Eigen's 24-row
// micro-kernel (no change).
namespace {
using Packet = Eigen::internal::packet_traits<float>::type;
constexpr int kP = Eigen::internal::packet_traits<float>::size;

inline Packet ld(const float* p) { return Eigen::internal::ploadu<Packet>(p); }
inline void st(float* p, const Packet& v) { Eigen::internal::pstoreu(p, v); }
inline Packet madd(const Packet& a, const Packet& b, const Packet& c) { return Eigen::internal::pmadd(a, b, c); }
inline Packet tanh_p(const Packet& x) { return Eigen::internal::ptanh(x); }
// sigmoid(x) = 0.5 tanh(x / 2) + 0.5, the identity the training path uses.
inline Packet sigmoid_p(const Packet& x) {
  const Packet half = Eigen::internal::pset1<Packet>(0.5f);
  return madd(tanh_p(Eigen::internal::pmul(x, half)), half, half);
}
}  // namespace

struct InferenceKernel::Impl {
  LstmArchitecture a;
  Eigen::Index H = 0, Hp = 0;  // units, units padded to a multiple of kP
  struct Layer {
    Eigen::Index in = 0, in_p = 0;  // input size, padded (layers > 0 read Hp rows)
    Eigen::Index chunk = 0;         // GEMM row chunk (see pack())
    Buf<float> wx, wh, b;
  };
  std::vector<Layer> L;
  Buf<float> wy, by;
  Buf<float> gx, h, c;

  // Packed row of gate q (0..3 = i, f, g, o) of unit u: groups of kP units,
  // each group's rows ordered i[kP] f[kP] g[kP] o[kP].
  Eigen::Index packed_row(int q, Eigen::Index u) const { return (u / kP) * 4 * kP + q * kP + u % kP; }

  void pack(const float* params) {
    const ParamLayout p = param_layout(a);
    L.resize(static_cast<size_t>(a.layers));
    for (int l = 0; l < a.layers; ++l) {
      const auto& lo = p.layer[static_cast<size_t>(l)];
      Layer& y = L[static_cast<size_t>(l)];
      y.in = lo.in;
      y.in_p = l == 0 ? lo.in : Hp;
      // Eigen packs GEMM operands on the stack up to
      // EIGEN_STACK_ALLOCATION_LIMIT (128 KB) and on the heap above it; row
      // chunks of <= 64 KB of W_x keep run() away from malloc.
      y.chunk = std::max<Eigen::Index>(kP, (16384 / y.in_p) / kP * kP);
      y.wx.resize(4 * Hp, y.in_p);
      y.wh.resize(4 * Hp, H);
      y.b.resize(4 * Hp, 1);
      y.wx.m().setZero();
      y.wh.m().setZero();
      y.b.m().setZero();
      float* wh = y.wh.p.get();
      for (int q = 0; q < 4; ++q)
        for (Eigen::Index u = 0; u < H; ++u) {
          const Eigen::Index r = q * H + u, rp = packed_row(q, u);
          for (Eigen::Index k = 0; k < lo.in; ++k) y.wx.m()(rp, k) = params[lo.wx + static_cast<size_t>(r * lo.in + k)];
          // W_h group g = u / kP: H columns of 4 kP floats each.
          for (Eigen::Index k = 0; k < H; ++k)
            wh[(u / kP) * H * 4 * kP + k * 4 * kP + q * kP + u % kP] = params[lo.wh + static_cast<size_t>(r * H + k)];
          y.b.p.get()[rp] = params[lo.b + static_cast<size_t>(r)];
        }
    }
    wy.resize(a.outputs, Hp);
    wy.m().setZero();
    by.resize(a.outputs, 1);
    for (int o = 0; o < a.outputs; ++o) {
      for (Eigen::Index u = 0; u < H; ++u) wy.p.get()[o * Hp + u] = params[p.wy + static_cast<size_t>(o * H + u)];
      by.p.get()[o] = params[p.by + static_cast<size_t>(o)];
    }
  }

  // One step of one layer: pre-activations g_t (input part, from the GEMM)
  // + b + W_h h_prev (h_prev null at t = 0), activations, c and h update.
  void step(const Layer& y, const float* g_t, const float* h_prev, float* h_t) {
    using Eigen::internal::padd;
    using Eigen::internal::pmul;
    const Packet zero = Eigen::internal::pset1<Packet>(0.0f);
    float* cc = c.p.get();
    const float* bias = y.b.p.get();
    for (Eigen::Index grp = 0; grp < Hp / kP; ++grp) {
      const float* gb = g_t + grp * 4 * kP;
      const float* bb = bias + grp * 4 * kP;
      Packet a0 = padd(ld(gb), ld(bb)), a1 = padd(ld(gb + kP), ld(bb + kP));
      Packet a2 = padd(ld(gb + 2 * kP), ld(bb + 2 * kP)), a3 = padd(ld(gb + 3 * kP), ld(bb + 3 * kP));
      if (h_prev) {
        // Two interleaved k streams: eight independent FMA chains, enough
        // to cover the FMA latency; summed (a + e) in a fixed order.
        Packet e0 = zero, e1 = zero, e2 = zero, e3 = zero;
        const float* w = y.wh.p.get() + grp * H * 4 * kP;
        Eigen::Index k = 0;
        for (; k + 1 < H; k += 2, w += 8 * kP) {
          const Packet x0 = Eigen::internal::pset1<Packet>(h_prev[k]);
          const Packet x1 = Eigen::internal::pset1<Packet>(h_prev[k + 1]);
          a0 = madd(ld(w), x0, a0);
          a1 = madd(ld(w + kP), x0, a1);
          a2 = madd(ld(w + 2 * kP), x0, a2);
          a3 = madd(ld(w + 3 * kP), x0, a3);
          e0 = madd(ld(w + 4 * kP), x1, e0);
          e1 = madd(ld(w + 5 * kP), x1, e1);
          e2 = madd(ld(w + 6 * kP), x1, e2);
          e3 = madd(ld(w + 7 * kP), x1, e3);
        }
        if (k < H) {
          const Packet x0 = Eigen::internal::pset1<Packet>(h_prev[k]);
          a0 = madd(ld(w), x0, a0);
          a1 = madd(ld(w + kP), x0, a1);
          a2 = madd(ld(w + 2 * kP), x0, a2);
          a3 = madd(ld(w + 3 * kP), x0, a3);
        }
        a0 = padd(a0, e0);
        a1 = padd(a1, e1);
        a2 = padd(a2, e2);
        a3 = padd(a3, e3);
      }
      const Packet i = sigmoid_p(a0), f = sigmoid_p(a1), g = tanh_p(a2), o = sigmoid_p(a3);
      // c is zeroed at the start of each layer, so t = 0 gives c = i g.
      const Packet cn = madd(f, ld(cc + grp * kP), pmul(i, g));
      st(cc + grp * kP, cn);
      st(h_t + grp * kP, pmul(o, tanh_p(cn)));
    }
  }

  void run(const float* inputs, float* outputs) {
    const Eigen::Index S = a.steps;
    auto G = gx.m();
    for (int l = 0; l < a.layers; ++l) {
      const Layer& y = L[static_cast<size_t>(l)];
      // Input part of all steps at once (layer 0 reads the inputs, later
      // layers the h of the layer below, which step() then overwrites).
      const auto Wx = y.wx.m();
      for (Eigen::Index r0 = 0; r0 < 4 * Hp; r0 += y.chunk) {
        const Eigen::Index rc = std::min<Eigen::Index>(y.chunk, 4 * Hp - r0);
        if (l == 0)
          G.middleRows(r0, rc).noalias() = Wx.middleRows(r0, rc) * Eigen::Map<const Mat<float>>(inputs, y.in, S);
        else
          G.middleRows(r0, rc).noalias() = Wx.middleRows(r0, rc) * h.m();
      }
      c.m().setZero();
      float* hb = h.p.get();
      for (Eigen::Index t = 0; t < S; ++t)
        step(y, gx.p.get() + t * 4 * Hp, t > 0 ? hb + (t - 1) * Hp : nullptr, hb + t * Hp);
    }
    // Head: y_t = W_y h_t + b_y, a packet dot product in a fixed order
    // (padded units have h = 0 and zero weights).
    const float* hb = h.p.get();
    for (Eigen::Index t = 0; t < S; ++t)
      for (int o = 0; o < a.outputs; ++o) {
        Packet acc = Eigen::internal::pset1<Packet>(0.0f);
        const float* w = wy.p.get() + o * Hp;
        for (Eigen::Index u = 0; u < Hp; u += kP) acc = madd(ld(w + u), ld(hb + t * Hp + u), acc);
        outputs[t * a.outputs + o] = Eigen::internal::predux(acc) + by.p.get()[o];
      }
  }
};

InferenceKernel::InferenceKernel(const LstmArchitecture& arch, const float* params) : impl_(std::make_unique<Impl>()) {
  validate_architecture(arch);
  Impl& k = *impl_;
  k.a = arch;
  k.H = arch.units;
  k.Hp = (k.H + kP - 1) / kP * kP;
  k.pack(params);
  k.gx.resize(4 * k.Hp, arch.steps);
  k.h.resize(k.Hp, arch.steps);
  k.h.m().setZero();  // padded rows stay 0 (step() writes them as 0 too)
  k.c.resize(k.Hp, 1);
}

InferenceKernel::~InferenceKernel() = default;

void InferenceKernel::run(const float* inputs, float* outputs) { impl_->run(inputs, outputs); }

size_t InferenceKernel::state_bytes() const {
  return static_cast<size_t>(impl_->gx.size() + impl_->h.size() + impl_->c.size()) * sizeof(float);
}

size_t InferenceKernel::weight_bytes() const {
  size_t n = static_cast<size_t>(impl_->wy.size() + impl_->by.size());
  for (const auto& y : impl_->L) n += static_cast<size_t>(y.wx.size() + y.wh.size() + y.b.size());
  return n * sizeof(float);
}

template class Network<float>;
template class Network<double>;

}  // namespace bws::estimation
