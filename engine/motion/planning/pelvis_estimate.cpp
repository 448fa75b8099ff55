#include "motion/planning/pelvis_estimate.hpp"

#include "core/error.hpp"
#include "motion/planning/lift_zones.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace bws::planning {
namespace {

// Path samples closer than this are dropped: the planner's check margin grows
// with the number of kinks per 10 ms check step (docs/planning.md).
constexpr double kMinGapS = 0.005;
// The tracking source: its path is sampled every 40 ms from a 50 ms moving
// average. The raw 10 ms estimate carries load-cell noise, whose kinks would
// widen the planner's check margin by millimetres.
constexpr double kTrackingStepS = 0.04;
constexpr int kSmoothHalfWidth = 2;
// A gait period outside this range is not a period (a missed or doubled cycle end).
constexpr double kMinPeriodS = 0.4, kMaxPeriodS = 3.0;

double time_weighted_mean(const std::vector<PelvisSample>& s) {
  if (s.size() < 2) return s.empty() ? 0.0 : s.front().height_m;
  double area = 0.0;
  for (size_t i = 1; i < s.size(); ++i) area += 0.5 * (s[i].height_m + s[i - 1].height_m) * (s[i].t_s - s[i - 1].t_s);
  return area / (s.back().t_s - s.front().t_s);
}

void append(std::vector<PelvisSample>& s, double t, double h) {
  if (!s.empty() && t - s.back().t_s < kMinGapS) return;
  s.push_back({t, h});
}

}  // namespace

const char* pelvis_source_name(PelvisSource s) {
  switch (s) {
    case PelvisSource::Prediction: return "prediction";
    case PelvisSource::Tracking: return "tracking";
    case PelvisSource::Standing: return "standing";
  }
  return "standing";
}

PelvisEstimate::PelvisEstimate(double rest_length_m, double harness_stiffness_npm)
    : rest_length_m_(rest_length_m), stiffness_npm_(harness_stiffness_npm) {
  if (!(rest_length_m > 0.0 && std::isfinite(rest_length_m)))
    throw Error("pelvis estimate: harness rest length " + format_number(rest_length_m) + " m must be > 0");
  if (!(harness_stiffness_npm > 0.0 && std::isfinite(harness_stiffness_npm)))
    throw Error("pelvis estimate: harness stiffness " + format_number(harness_stiffness_npm) + " N/m must be > 0");
}

void PelvisEstimate::add_tracking(double t_s, double lift_z_m, double force_n) {
  if (!std::isfinite(t_s) || !std::isfinite(lift_z_m) || !std::isfinite(force_n)) return;
  if (count_ > 0 && !(t_s > at(count_ - 1).t_s)) return;
  // A slack harness (F <= 0) says only that the pelvis is at most z - rest:
  // the estimate then errs high, the cautious side for the slack zone.
  ring_[head_] = {t_s, lift_z_m - rest_length_m_ - std::max(force_n, 0.0) / stiffness_npm_};
  head_ = (head_ + 1) % kCapacity;
  count_ = std::min(count_ + 1, kCapacity);
}

void PelvisEstimate::add_cycle_end(double t_s) {
  cycle_ends_[0] = cycle_ends_[1];
  cycle_ends_[1] = t_s;
  n_cycle_ends_ = std::min(n_cycle_ends_ + 1, 2);
}

void PelvisEstimate::set_prediction(const com_prediction_t& p, double cycle_start_s) {
  // The caller passes predictions the plausibility check accepted; these
  // checks only keep the periodic continuation well defined.
  if (!(p.duration_s > 0.0) || !std::isfinite(cycle_start_s) || !(p.body_height_m > 0.0))
    throw Error("pelvis estimate: prediction for cycle " + std::to_string(p.cycle_index) + " has duration " +
                format_number(p.duration_s) + " s, body height " + format_number(p.body_height_m) + " m");
  knot_t_[0] = 0.0;
  for (size_t i = 0; i < 99; ++i) knot_t_[i + 1] = knot_t_[i] + p.dt_s[i];
  knot_t_[100] = p.duration_s;
  if (!(knot_t_[99] < knot_t_[100]))
    throw Error("pelvis estimate: prediction for cycle " + std::to_string(p.cycle_index) +
                ": its time steps do not fit in its duration " + format_number(p.duration_s) + " s");
  prediction_ = p;
  prediction_start_s_ = cycle_start_s;
  have_prediction_ = true;
}

double PelvisEstimate::tracking_at(double t_s) const {
  BWS_DEMAND(count_ > 0);
  if (t_s <= at(0).t_s) return at(0).pelvis_m;
  if (t_s >= at(count_ - 1).t_s) return at(count_ - 1).pelvis_m;
  size_t lo = 0, hi = count_ - 1;  // at(lo).t <= t < at(hi).t
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    (at(mid).t_s <= t_s ? lo : hi) = mid;
  }
  const Sample &a = at(lo), &b = at(hi);
  return a.pelvis_m + (b.pelvis_m - a.pelvis_m) * (t_s - a.t_s) / (b.t_s - a.t_s);
}

double PelvisEstimate::predicted_at(double t_s) const {
  const double d = prediction_.duration_s;
  double phase = std::fmod(t_s - prediction_start_s_, d);
  if (phase < 0.0) phase += d;
  const auto it = std::upper_bound(knot_t_.begin(), knot_t_.end(), phase);
  const size_t i = std::clamp<size_t>(static_cast<size_t>(it - knot_t_.begin()), 1, 100) - 1;  // knot_t_[i] <= phase
  const double h0 = prediction_.height_norm[i] * prediction_.body_height_m;
  const double h1 = prediction_.height_norm[i + 1 < 100 ? i + 1 : 0] * prediction_.body_height_m;  // periodic close
  const double span = knot_t_[i + 1] - knot_t_[i];
  return span > 0.0 ? h0 + (h1 - h0) * std::clamp((phase - knot_t_[i]) / span, 0.0, 1.0) : h0;
}

bool PelvisEstimate::prediction_current(double t0_s) const {
  // The newest predicted cycle must reach back to within one cycle of now;
  // an older one (predictions stopped) no longer describes this gait.
  return have_prediction_ && prediction_start_s_ + 2.0 * prediction_.duration_s >= t0_s;
}

double PelvisEstimate::gait_period_s() const {
  if (n_cycle_ends_ < 2) return 0.0;
  const double p = cycle_ends_[1] - cycle_ends_[0];
  return p >= kMinPeriodS && p <= kMaxPeriodS ? p : 0.0;
}

PelvisForecast PelvisEstimate::predict(double t0_s, double t1_s, double standing_m) const {
  if (!(std::isfinite(t0_s) && std::isfinite(t1_s) && t1_s > t0_s))
    throw Error("pelvis estimate: horizon [" + format_number(t0_s) + ", " + format_number(t1_s) + "] s is empty");
  PelvisForecast f;
  std::vector<PelvisSample> s;
  const double last_t = count_ ? at(count_ - 1).t_s : -1e300;
  const double period = gait_period_s();

  if (prediction_current(t0_s)) {
    f.source = PelvisSource::Prediction;
    const double d = prediction_.duration_s;
    append(s, t0_s, predicted_at(t0_s));
    for (double k = std::floor((t0_s - prediction_start_s_) / d);; k += 1.0) {
      const double base = prediction_start_s_ + k * d;
      if (base >= t1_s) break;
      for (size_t i = 0; i < 100; ++i) {
        const double t = base + knot_t_[i];
        if (t > t0_s && t < t1_s) append(s, t, prediction_.height_norm[i] * prediction_.body_height_m);
      }
    }
    if (!s.empty() && t1_s - s.back().t_s < kMinGapS) s.pop_back();  // keep the end at t1
    append(s, t1_s, predicted_at(t1_s));
    for (size_t i = 0; i < count_; ++i)
      if (at(i).t_s >= last_t - 1.0)
        f.uncertainty_m = std::max(f.uncertainty_m, std::abs(at(i).pelvis_m - predicted_at(at(i).t_s)));
  } else if (period > 0.0 && count_ > 0 && last_t - at(0).t_s >= period + kSampleS) {
    f.source = PelvisSource::Tracking;
    const int n = static_cast<int>(std::ceil((t1_s - t0_s) / kTrackingStepS));
    for (int j = 0; j <= n; ++j) {
      const double t = j == n ? t1_s : t0_s + j * kTrackingStepS;
      double tau = t;
      if (tau > last_t) tau -= period * std::ceil((tau - last_t) / period);  // the last period, repeated
      double sum = 0.0;
      for (int k = -kSmoothHalfWidth; k <= kSmoothHalfWidth; ++k) sum += tracking_at(tau + k * kSampleS);
      if (j == n && !s.empty() && t - s.back().t_s < kMinGapS) s.pop_back();  // keep the end at t1
      append(s, t, sum / (2 * kSmoothHalfWidth + 1));
    }
    // Repeatability: the last period against the one before it.
    bool compared = false;
    for (size_t i = 0; i < count_; ++i) {
      const double t = at(i).t_s;
      if (t < last_t - period || t - period < at(0).t_s) continue;
      f.uncertainty_m = std::max(f.uncertainty_m, std::abs(at(i).pelvis_m - tracking_at(t - period)));
      compared = true;
    }
    if (!compared) f.uncertainty_m = kMaxUncertaintyM;
  } else {
    f.source = PelvisSource::Standing;
    double high = -1e300;
    for (size_t i = 0; i < count_; ++i)
      if (at(i).t_s >= last_t - 1.0) high = std::max(high, at(i).pelvis_m);
    const double h = count_ ? high : standing_m;
    append(s, t0_s, h);
    append(s, t1_s, h);
  }
  f.uncertainty_m = std::min(f.uncertainty_m, kMaxUncertaintyM);
  f.mean_m = time_weighted_mean(s);
  f.path = PelvisPath(std::move(s));
  return f;
}

}  // namespace bws::planning
