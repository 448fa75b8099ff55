#include "hardware/devices/imu_resampler.hpp"

#include <cstdlib>

namespace bws::devices {

void ImuResampler::add(int64_t t_us, const Eigen::Quaterniond& q) {
  int i = n_;
  while (i > 0 && s_[i - 1].t_us > t_us) --i;
  if (i > 0 && s_[i - 1].t_us == t_us) {
    s_[i - 1].q = q;
    return;
  }
  if (n_ == kCapacity) {
    if (i == 0) return;  // older than everything held: not worth a slot
    for (int k = 1; k < i; ++k) s_[k - 1] = s_[k];  // drop the oldest
    --i;
    --n_;
  }
  for (int k = n_; k > i; --k) s_[k] = s_[k - 1];
  s_[i] = Sample{t_us, q};
  ++n_;
}

bool ImuResampler::at(int64_t t, Eigen::Quaterniond& q) const {
  if (n_ == 0) return false;
  int b = 0;
  while (b < n_ && s_[b].t_us < t) ++b;  // first sample at or after t
  if (b < n_ && s_[b].t_us == t) {
    q = s_[b].q;
    return true;
  }
  const Sample* before = b > 0 ? &s_[b - 1] : nullptr;
  const Sample* after = b < n_ ? &s_[b] : nullptr;
  if (before && after && after->t_us - before->t_us <= max_bracket_us_) {
    const double u = static_cast<double>(t - before->t_us) / static_cast<double>(after->t_us - before->t_us);
    q = before->q.slerp(u, after->q);  // Eigen takes the short way (q and -q are one rotation)
    return true;
  }
  const Sample* nearest = nullptr;
  int64_t best = max_hold_us_ + 1;
  if (before && t - before->t_us < best) { nearest = before; best = t - before->t_us; }
  if (after && after->t_us - t < best) nearest = after;
  if (!nearest) return false;
  q = nearest->q;
  return true;
}

}  // namespace bws::devices
