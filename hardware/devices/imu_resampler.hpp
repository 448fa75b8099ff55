#pragma once
// One sensor's recent samples on the engine clock, and its orientation at an
// arbitrary engine time: quaternion slerp between the two samples that
// bracket the time if they are at most max_bracket_us apart; otherwise the
// nearest sample if it is within max_hold_us; otherwise nothing (stale) --
// never an extrapolation beyond max_hold_us. Fixed capacity, no allocation.

#include <Eigen/Geometry>

#include <array>
#include <cstdint>

namespace bws::devices {

class ImuResampler {
 public:
  static constexpr int kCapacity = 32;  // 320 ms at 100 Hz: far more than any output delay

  ImuResampler(int64_t max_bracket_us, int64_t max_hold_us) : max_bracket_us_(max_bracket_us), max_hold_us_(max_hold_us) {}

  // Inserts in time order (the clock model may map a late sample before an
  // earlier one); a full buffer drops its oldest sample. A sample at the same
  // time as one held replaces it.
  void add(int64_t t_us, const Eigen::Quaterniond& q_unit);
  // Orientation at t_us; false if no sample is close enough (stale).
  bool at(int64_t t_us, Eigen::Quaterniond& q) const;
  int size() const { return n_; }

 private:
  struct Sample {
    int64_t t_us;
    Eigen::Quaterniond q;
  };
  std::array<Sample, kCapacity> s_{};
  int n_ = 0;
  int64_t max_bracket_us_;
  int64_t max_hold_us_;
};

}  // namespace bws::devices
