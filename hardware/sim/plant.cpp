#include "hardware/sim/plant.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bws::sim {
namespace {

const PlantParameters& validated(const PlantParameters& p, const DeviceConfig& device) {
  p.validate();
  validate(device);
  return p;
}

}  // namespace

Plant::Plant(const PlantParameters& params, const DeviceConfig& device, double initial_lift_position_m)
    : p_(validated(params, device)),
      lift_(params.lift, initial_lift_position_m),
      belt_(params.belt),
      load_cell_(params.load_cell, device.load_cell, Rng(params.seed).fork(0x10adce11)) {
  if (!std::isfinite(initial_lift_position_m)) {
    std::ostringstream os;
    os << "plant: initial lift position (" << initial_lift_position_m << ") is not finite";
    throw Error(os.str());
  }
  // Static equilibrium of the rope (spring k) in series with the legs (k_leg).
  const double h = p_.body.standing_com_height_m;
  const double stretch = initial_lift_position_m - h - p_.harness.rest_length_m;
  const double k = p_.harness.stiffness_n_per_m, kl = p_.body.leg_stiffness_n_per_m;
  const double f = stretch > 0.0 ? k * stretch / (1.0 + k / kl) : 0.0;
  dev_ = f / kl;
  lift_.hold_load(0, harness_force_n());
  load_cell_.sample(0, harness_force_n());
  next_reading_ns_ = load_cell_.period_ns();
}

void Plant::pelvis(double& z, double& zdot) const {
  double hw = 0.0, hw_dot = 0.0;
  walker_path(t_s(), hw, hw_dot);
  z = hw + dev_;
  zdot = hw_dot + dev_rate_;
}

double Plant::harness_force_n() const {
  double zp = 0.0, vp = 0.0;
  pelvis(zp, vp);
  const double stretch = lift_.true_position_m() - zp - p_.harness.rest_length_m;
  const double rate = lift_.velocity_mps() - vp;
  return std::max(0.0, p_.harness.stiffness_n_per_m * stretch + p_.harness.damping_n_per_mps * rate);
}

void Plant::push_walker_sample(double t_s, double com_height_m) {
  if (!std::isfinite(t_s) || !std::isfinite(com_height_m) || (path_count_ > 0 && t_s <= path_[path_head_].t_s)) {
    std::ostringstream os;
    os << "plant: walker sample (t " << t_s << " s, height " << com_height_m
       << " m) must be finite and later than the previous sample";
    throw Error(os.str());
  }
  path_head_ = (path_head_ + 1) % path_.size();
  path_[path_head_] = PathSample{t_s, com_height_m};
  path_count_ = std::min(path_count_ + 1, path_.size());
}

void Plant::walker_path(double t_s, double& h, double& hdot) const {
  hdot = 0.0;
  if (path_count_ == 0) {
    h = p_.body.standing_com_height_m;
    return;
  }
  size_t i = path_head_;
  for (size_t n = 0; n + 1 < path_count_ && path_[i].t_s > t_s; ++n) i = (i + path_.size() - 1) % path_.size();
  const PathSample& a = path_[i];
  if (i == path_head_ || a.t_s > t_s) {
    h = a.h_m;
    return;
  }
  const PathSample& b = path_[(i + 1) % path_.size()];
  hdot = (b.h_m - a.h_m) / (b.t_s - a.t_s);
  h = a.h_m + hdot * (t_s - a.t_s);
}

void Plant::step(double dt_s) {
  if (!(dt_s > 0.0 && dt_s <= 1e-3 + 1e-12)) {
    std::ostringstream os;
    os << "plant: step dt (" << dt_s << " s) must be in (0, 0.001]";
    throw Error(os.str());
  }
  pending_ns_ += std::llround(dt_s * 1e9);
  while (pending_ns_ >= p_.substep_ns) {
    substep();
    pending_ns_ -= p_.substep_ns;
  }
}

void Plant::substep() {
  const double h_s = static_cast<double>(p_.substep_ns) * 1e-9;
  const double force = harness_force_n();  // from the state at the start of the sub-step
  t_ns_ += p_.substep_ns;
  // The pelvis leaves the walker's own path only as far as the harness pushes it
  // against the legs' vertical stiffness and damping (docs/plant.md).
  const double dev_accel =
      (force - p_.body.leg_stiffness_n_per_m * dev_ - p_.body.leg_damping_n_per_mps * dev_rate_) / p_.body.mass_kg;
  lift_.substep(t_ns_, h_s, force);
  dev_rate_ += dev_accel * h_s;
  dev_ += dev_rate_ * h_s;
  belt_.substep(h_s);
  if (t_ns_ >= next_reading_ns_) {
    load_cell_.sample(t_ns_, harness_force_n());
    next_reading_ns_ += load_cell_.period_ns();
  }
}

PlantTruth Plant::truth() const {
  PlantTruth s;
  s.t_s = t_s();
  s.lift_position_m = lift_.true_position_m();
  s.lift_velocity_mps = lift_.velocity_mps();
  s.motor_force_n = lift_.motor_force_n();
  pelvis(s.pelvis_height_m, s.pelvis_velocity_mps);
  double hdot = 0.0;
  walker_path(s.t_s, s.walker_height_m, hdot);
  s.harness_force_n = harness_force_n();
  s.belt_speed_mps = belt_.velocity_mps();
  return s;
}

}  // namespace bws::sim
