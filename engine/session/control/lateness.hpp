#pragma once
// Lateness statistics for a periodic loop: a fixed histogram (1 µs bins to
// 20 ms, then one overflow bin) filled on the control thread without
// allocating, read for p50 / p99 / p99.9 / max. The benchmark uses the same
// class for the bare clock_nanosleep baseline, so both are measured alike.

#include <array>
#include <cstdint>

namespace bws::control {

class LatenessHistogram {
 public:
  static constexpr int kBins = 20000;  // 1 µs each

  void add(int64_t lateness_ns);
  void reset();
  int64_t count() const { return count_; }
  double max_us() const { return max_ns_ / 1e3; }
  // q in [0, 1]; the upper edge of the bin holding that quantile [µs].
  double quantile_us(double q) const;

 private:
  std::array<uint32_t, kBins + 1> bins_{};
  int64_t count_ = 0;
  int64_t max_ns_ = 0;
};

}  // namespace bws::control
