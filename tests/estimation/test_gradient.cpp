// Gradient check: analytic BPTT (double) against central finite differences
// for every parameter of every weight block of a small 2-layer network.
#include "core/rng.hpp"
#include "estimation/network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace bws::estimation {
namespace {

TEST(Gradient, BpttMatchesFiniteDifferencesInEveryBlock) {
  LstmArchitecture a;
  a.inputs = 4;
  a.layers = 2;
  a.units = 5;
  a.outputs = 1;
  a.steps = 7;
  const int B = 3;
  const ParamLayout lay = param_layout(a);
  Rng r(21);
  std::vector<double> w(lay.total), x(static_cast<size_t>(a.inputs * a.steps * B)), y(static_cast<size_t>(a.steps * B));
  for (auto& v : w) v = r.normal(0, 0.5);
  for (auto& v : x) v = r.normal(0, 1);
  for (auto& v : y) v = r.normal(0, 1);
  Network<double> net(a, B);
  const double denom = B * a.steps;
  std::vector<double> g(lay.total, 0.0);
  net.loss_and_gradient(w.data(), x.data(), y.data(), B, denom, g.data());

  struct Block {
    const char* name;
    size_t begin, end;
  };
  std::vector<Block> blocks;
  for (const auto& lo : lay.layer) {
    blocks.push_back({"W_x", lo.wx, lo.wh});
    blocks.push_back({"W_h", lo.wh, lo.b});
    blocks.push_back({"b", lo.b, lo.b + 4 * static_cast<size_t>(a.units)});
  }
  blocks.push_back({"W_y", lay.wy, lay.by});
  blocks.push_back({"b_y", lay.by, lay.total});
  // Tolerance: relative error |g - fd| / max(|g| + |fd|, 1e-4) < 1e-6 per
  // parameter. Central differences with h = 1e-5 in double have truncation
  // error ~h^2 (1e-10) and rounding error ~1e-16 * loss / h (~1e-11 absolute),
  // so the floor 1e-4 keeps parameters with a near-zero gradient (seen:
  // 5.2e-6 analytic, 2.6e-11 apart) from turning rounding into relative error.
  const double h = 1e-5;
  for (const auto& b : blocks) {
    double worst = 0, worst_g = 0, worst_fd = 0;
    for (size_t i = b.begin; i < b.end; ++i) {
      const double w0 = w[i];
      w[i] = w0 + h;
      const double lp = net.loss_and_gradient(w.data(), x.data(), y.data(), B, denom, nullptr);
      w[i] = w0 - h;
      const double lm = net.loss_and_gradient(w.data(), x.data(), y.data(), B, denom, nullptr);
      w[i] = w0;
      const double fd = (lp - lm) / (2 * h);
      const double rel = std::fabs(g[i] - fd) / std::max(std::fabs(g[i]) + std::fabs(fd), 1e-4);
      if (rel > worst) {
        worst = rel;
        worst_g = g[i];
        worst_fd = fd;
      }
    }
    EXPECT_LT(worst, 1e-6) << "block " << b.name << " [" << b.begin << ", " << b.end << "): analytic " << worst_g << ", numeric " << worst_fd;
  }
  // The check is not vacuous: the gradient is far from zero.
  double norm = 0;
  for (double v : g) norm += v * v;
  EXPECT_GT(std::sqrt(norm), 1e-2);
}

TEST(Gradient, FloatForwardMatchesDouble) {
  LstmArchitecture a;
  a.units = 16;
  a.steps = 20;
  const ParamLayout lay = param_layout(a);
  Rng r(22);
  std::vector<double> wd(lay.total), xd(static_cast<size_t>(4 * a.steps));
  for (auto& v : wd) v = r.normal(0, 0.3);
  for (auto& v : xd) v = r.normal(0, 1);
  std::vector<float> wf(wd.begin(), wd.end()), xf(xd.begin(), xd.end());
  std::vector<double> yd(static_cast<size_t>(a.steps));
  std::vector<float> yf(static_cast<size_t>(a.steps));
  Network<double>(a, 1).forward(wd.data(), xd.data(), 1, yd.data());
  Network<float>(a, 1).forward(wf.data(), xf.data(), 1, yf.data());
  for (int t = 0; t < a.steps; ++t) EXPECT_NEAR(yf[static_cast<size_t>(t)], yd[static_cast<size_t>(t)], 2e-5) << t;
}

}  // namespace
}  // namespace bws::estimation
