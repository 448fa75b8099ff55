#include "estimation/template_baseline.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace bws::estimation {

TemplateBaseline TemplateBaseline::fit(const std::vector<CyclePair>& training) {
  if (training.empty()) throw Error("template baseline: empty training set");
  // Sums in double and in pair order, so the template does not depend on
  // float rounding of a running mean.
  struct Acc {
    double speed_sum = 0;
    std::array<double, kCyclePoints> sum{};
    size_t n = 0;
  };
  std::map<long, Acc> groups;
  for (const CyclePair& p : training) {
    Acc& a = groups[std::lround(p.speed_mps * 100.0)];
    a.speed_sum += p.speed_mps;
    for (int j = 0; j < kCyclePoints; ++j) a.sum[static_cast<size_t>(j)] += p.com_next[static_cast<size_t>(j)];
    ++a.n;
  }
  TemplateBaseline t;
  for (const auto& [key, a] : groups) {
    const double n = static_cast<double>(a.n);
    t.speeds_.push_back(a.speed_sum / n);
    Curve c{};
    for (int j = 0; j < kCyclePoints; ++j) c[static_cast<size_t>(j)] = static_cast<float>(a.sum[static_cast<size_t>(j)] / n);
    t.curves_.push_back(c);
    t.counts_.push_back(a.n);
  }
  return t;
}

TemplateBaseline TemplateBaseline::from_curves(std::vector<double> speeds, std::vector<Curve> curves,
                                               std::vector<size_t> counts) {
  if (speeds.empty() || speeds.size() != curves.size() || speeds.size() != counts.size())
    throw Error("template baseline: " + std::to_string(speeds.size()) + " speeds, " + std::to_string(curves.size()) +
                " curves and " + std::to_string(counts.size()) + " counts do not match");
  for (size_t i = 1; i < speeds.size(); ++i)
    if (!(speeds[i] > speeds[i - 1]))
      throw Error("template baseline: speeds must ascend, got " + std::to_string(speeds[i - 1]) + " then " +
                  std::to_string(speeds[i]));
  TemplateBaseline t;
  t.speeds_ = std::move(speeds);
  t.curves_ = std::move(curves);
  t.counts_ = std::move(counts);
  return t;
}

Curve TemplateBaseline::predict(float speed_mps) const {
  BWS_DEMAND(!speeds_.empty());
  const double v = speed_mps;
  if (v <= speeds_.front()) return curves_.front();
  if (v >= speeds_.back()) return curves_.back();
  const size_t hi = static_cast<size_t>(std::upper_bound(speeds_.begin(), speeds_.end(), v) - speeds_.begin());
  const size_t lo = hi - 1;
  const double w = (v - speeds_[lo]) / (speeds_[hi] - speeds_[lo]);
  Curve c{};
  for (size_t j = 0; j < c.size(); ++j)
    c[j] = static_cast<float>((1.0 - w) * curves_[lo][j] + w * static_cast<double>(curves_[hi][j]));
  return c;
}

std::vector<Curve> TemplateBaseline::predict(const std::vector<CyclePair>& pairs) const {
  std::vector<Curve> out;
  out.reserve(pairs.size());
  for (const CyclePair& p : pairs) out.push_back(predict(p));
  return out;
}

}  // namespace bws::estimation
