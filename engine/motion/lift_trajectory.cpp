#include "motion/lift_trajectory.hpp"

#include "core/error.hpp"
#include "motion/harmonic_smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace bws::motion {

namespace {

void require(bool ok, const char* field, double value, const char* rule) {
  if (!ok) {
    char shown[32];
    std::snprintf(shown, sizeof shown, "%g", value);
    throw Error(std::string("trajectory config: ") + field + " (" + shown + ") " + rule);
  }
}

// Quintic smoothstep: s(0)=0, s(1)=1, first and second derivative zero at both
// ends, which makes a blend C2 at its start and its end.
struct Smoothstep {
  double s, ds, dds;  // value, d/du, d2/du2
};
Smoothstep smoothstep(double u) {
  const double u2 = u * u;
  return {u2 * u * (10.0 - 15.0 * u + 6.0 * u2), 30.0 * u2 * (1.0 - u) * (1.0 - u),
          60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)};
}

}  // namespace

TrajectoryConfig trajectory_config(const DeviceConfig& device, double harness_stiffness_npm) {
  TrajectoryConfig c;
  c.rest_length_m = device.harness.rest_length_m;
  c.pretension_n = device.harness.pretension_n;
  c.harness_stiffness_npm = harness_stiffness_npm;
  return c;
}

void validate(const TrajectoryConfig& c) {
  require(std::isfinite(c.rest_length_m) && c.rest_length_m >= 0.0, "rest_length_m", c.rest_length_m,
          "must be finite and non-negative");
  require(std::isfinite(c.pretension_n) && c.pretension_n >= 0.0, "pretension_n", c.pretension_n,
          "must be finite and non-negative");
  require(std::isfinite(c.harness_stiffness_npm) && c.harness_stiffness_npm > 0.0, "harness_stiffness_npm",
          c.harness_stiffness_npm, "must be positive");
  require(std::isfinite(c.height_offset_m), "height_offset_m", c.height_offset_m, "must be finite");
  require(c.blend_fraction > 0.0 && c.blend_fraction <= 1.0, "blend_fraction", c.blend_fraction, "must be in (0, 1]");
  require(c.smoothing_harmonics >= 0 && c.smoothing_harmonics <= kMaxSmoothingHarmonics, "smoothing_harmonics",
          c.smoothing_harmonics, "must be in [0, 24]");
  static_assert(kMaxSmoothingHarmonics == 24, "the message above names the limit");
  require(std::isfinite(c.offset_blend_s) && c.offset_blend_s > 0.0, "offset_blend_s", c.offset_blend_s,
          "must be positive");
}

LiftTrajectory::LiftTrajectory(const TrajectoryConfig& config) : config_(config), offset_m_(config.height_offset_m) {
  validate(config_);
}

void LiftTrajectory::reset() {
  current_ = -1;
  blend_ = Blend{};
  pending_ = Pending{};
  last_t_ = -1e300;
}

int LiftTrajectory::free_slot() const {
  if (pending_.valid) return pending_.slot;  // its blend has not started: replace it
  for (int i = 0; i < static_cast<int>(slots_.size()); ++i) {
    if (i == current_) continue;
    if (blend_.active && (i == blend_.from || i == blend_.to)) continue;
    return i;
  }
  BWS_DEMAND(false);  // three slots always leave one free
  return -1;
}

int LiftTrajectory::newest_slot() const {
  if (pending_.valid) return pending_.slot;
  if (blend_.active) return blend_.to;
  return std::max(current_, 0);
}

void LiftTrajectory::queue(int slot, double earliest_start, double duration) {
  double t0 = std::max(earliest_start, last_t_);
  if (blend_.active) t0 = std::max(t0, blend_.t0 + blend_.duration);
  pending_ = Pending{true, slot, t0, duration};
}

void LiftTrajectory::push(const com_prediction_t& p, double start_s) {
  check_prediction(p, config_.band);
  if (!std::isfinite(start_s)) throw Error("com prediction (cycle " + std::to_string(p.cycle_index) + "): start_s is not finite");

  const int slot = free_slot();
  std::array<double, kPredictionPoints + 1> knots{};
  std::array<double, kPredictionPoints> z{};
  const double base = config_.rest_length_m + config_.pretension_n / config_.harness_stiffness_npm + offset_m_;
  knots[0] = start_s;
  for (std::size_t i = 0; i < kPredictionSteps; ++i) knots[i + 1] = knots[i] + p.dt_s[i];
  // The closing step: the next cycle's point 0 lies at start + duration
  // (positive: check_prediction bounds sum(dt_s) against 0.99 duration_s).
  knots[kPredictionPoints] = start_s + p.duration_s;
  for (std::size_t i = 0; i < kPredictionPoints; ++i) z[i] = p.height_norm[i] * p.body_height_m + base;
  if (config_.smoothing_harmonics > 0)
    smooth_cycle(knots.data(), z.data(), config_.smoothing_harmonics);
  slots_[slot].spline.fit(knots.data(), z.data());
  slots_[slot].end_s = knots[kPredictionPoints];
  slots_[slot].cycle_index = p.cycle_index;

  if (current_ < 0) {
    current_ = slot;  // the first cycle: nothing to blend from
    return;
  }
  queue(slot, start_s, config_.blend_fraction * p.duration_s);
}

void LiftTrajectory::set_height_offset(double offset_m) {
  if (!std::isfinite(offset_m)) throw Error("trajectory: height offset " + std::to_string(offset_m) + " is not finite");
  const double delta = offset_m - offset_m_;
  offset_m_ = offset_m;
  if (current_ < 0 || delta == 0.0) return;
  if (pending_.valid) {
    slots_[pending_.slot].spline.shift(delta);  // not started yet: it carries the offset in
    return;
  }
  const int src = newest_slot();
  const int slot = free_slot();
  slots_[slot] = slots_[src];
  slots_[slot].spline.shift(delta);
  queue(slot, last_t_, config_.offset_blend_s);
}

void LiftTrajectory::advance(double t_s) {
  for (;;) {
    if (blend_.active && t_s >= blend_.t0 + blend_.duration) {
      current_ = blend_.to;
      blend_.active = false;
    }
    if (!blend_.active && pending_.valid && t_s >= pending_.t0) {
      blend_ = Blend{true, current_, pending_.slot, pending_.t0, pending_.duration};
      pending_.valid = false;
      continue;  // a very late sample may already be past this blend too
    }
    return;
  }
}

TrajectorySample LiftTrajectory::sample(double t_s) {
  TrajectorySample out;
  if (current_ < 0) return out;
  advance(t_s);
  last_t_ = std::max(last_t_, t_s);
  const SplineSample base = slots_[blend_.active ? blend_.from : current_].spline.evaluate(t_s);
  out.z = base.z;
  out.v = base.v;
  out.a = base.a;
  if (blend_.active) {
    // z = z_from + s(u) (z_to - z_from), u = (t - t0) / T, differentiated exactly.
    const SplineSample to = slots_[blend_.to].spline.evaluate(t_s);
    const double T = blend_.duration;
    const double u = std::clamp((t_s - blend_.t0) / T, 0.0, 1.0);
    const Smoothstep s = smoothstep(u);
    const double dz = to.z - base.z, dv = to.v - base.v, da = to.a - base.a;
    out.z += s.s * dz;
    out.v += s.s * dv + s.ds / T * dz;
    out.a += s.s * da + 2.0 * s.ds / T * dv + s.dds / (T * T) * dz;
    out.blending = true;
  }
  const Slot& newest = slots_[newest_slot()];
  out.valid = true;
  out.cycle_index = newest.cycle_index;
  out.extrapolating = t_s > newest.end_s;
  out.extrapolated_s = out.extrapolating ? t_s - newest.end_s : 0.0;
  return out;
}

}  // namespace bws::motion
