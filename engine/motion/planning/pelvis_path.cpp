#include "motion/planning/pelvis_path.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace bws::planning {

PelvisPath::PelvisPath(std::vector<PelvisSample> samples) : samples_(std::move(samples)) {
  for (size_t i = 0; i < samples_.size(); ++i) {
    const auto& s = samples_[i];
    if (!std::isfinite(s.t_s) || !std::isfinite(s.height_m))
      throw Error("pelvis path: sample " + std::to_string(i) + " is not finite (t_s " +
                  std::to_string(s.t_s) + ", height_m " + std::to_string(s.height_m) + ")");
    if (i > 0 && !(s.t_s > samples_[i - 1].t_s))
      throw Error("pelvis path: sample " + std::to_string(i) + " time " + std::to_string(s.t_s) +
                  " s does not increase (previous " + std::to_string(samples_[i - 1].t_s) + " s)");
  }
  min_spacing_ = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < samples_.size(); ++i)
    min_spacing_ = std::min(min_spacing_, samples_[i].t_s - samples_[i - 1].t_s);
  if (samples_.size() < 2) min_spacing_ = 0.0;
  for (size_t i = 1; i + 1 < samples_.size(); ++i) {
    const double before = (samples_[i].height_m - samples_[i - 1].height_m) /
                          (samples_[i].t_s - samples_[i - 1].t_s);
    const double after = (samples_[i + 1].height_m - samples_[i].height_m) /
                         (samples_[i + 1].t_s - samples_[i].t_s);
    max_slope_change_ = std::max(max_slope_change_, std::abs(after - before));
  }
}

PelvisPath PelvisPath::constant(double t0_s, double t1_s, double height_m) {
  return PelvisPath({{t0_s, height_m}, {t1_s, height_m}});
}

double PelvisPath::start_s() const {
  BWS_DEMAND(!samples_.empty());
  return samples_.front().t_s;
}

double PelvisPath::end_s() const {
  BWS_DEMAND(!samples_.empty());
  return samples_.back().t_s;
}

double PelvisPath::height_at(double t_s) const {
  BWS_DEMAND(!samples_.empty());
  if (t_s <= samples_.front().t_s) return samples_.front().height_m;
  if (t_s >= samples_.back().t_s) return samples_.back().height_m;
  const auto hi = std::upper_bound(samples_.begin(), samples_.end(), t_s,
                                   [](double t, const PelvisSample& s) { return t < s.t_s; });
  const auto lo = hi - 1;
  const double u = (t_s - lo->t_s) / (hi->t_s - lo->t_s);
  return lo->height_m + u * (hi->height_m - lo->height_m);
}

double PelvisPath::min_height(double t0_s, double t1_s) const {
  double m = std::min(height_at(t0_s), height_at(t1_s));
  for (const auto& s : samples_)
    if (s.t_s > t0_s && s.t_s < t1_s) m = std::min(m, s.height_m);
  return m;
}

double PelvisPath::max_height(double t0_s, double t1_s) const {
  double m = std::max(height_at(t0_s), height_at(t1_s));
  for (const auto& s : samples_)
    if (s.t_s > t0_s && s.t_s < t1_s) m = std::max(m, s.height_m);
  return m;
}

}  // namespace bws::planning
