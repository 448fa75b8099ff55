#include "session/control/lateness.hpp"

#include <algorithm>
#include <cmath>

namespace bws::control {

void LatenessHistogram::add(int64_t lateness_ns) {
  const int64_t ns = std::max<int64_t>(0, lateness_ns);
  const int64_t bin = std::min<int64_t>(ns / 1000, kBins);
  ++bins_[static_cast<size_t>(bin)];
  ++count_;
  max_ns_ = std::max(max_ns_, ns);
}

void LatenessHistogram::reset() {
  bins_.fill(0);
  count_ = 0;
  max_ns_ = 0;
}

double LatenessHistogram::quantile_us(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<int64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  int64_t seen = 0;
  for (int b = 0; b <= kBins; ++b) {
    seen += bins_[static_cast<size_t>(b)];
    if (seen >= std::max<int64_t>(rank, 1)) return b == kBins ? max_us() : std::min(static_cast<double>(b + 1), max_us());
  }
  return max_us();
}

}  // namespace bws::control
