#include "hardware/sim/identification_experiment.hpp"

#include "core/device_config.hpp"
#include "hardware/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace bws::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1e-3;

// Runs the plant: settle at the start height, then record duration_s while the
// target follows z0 + offset(t) (t from the record start), with its derivative as feed-forward.
identification::ResponseRecord run(const Experiment& e, const char* name, double duration_s,
                   const std::function<double(double)>& offset, bool feed_forward) {
  const double z0 = lift_height_for_support(e.plant, e.support_force_n);
  sim::Plant plant(e.plant, DeviceConfig{}, z0);
  plant.lift().set_enabled(true);
  const auto settle_ticks = static_cast<long>(std::lround(e.settle_s / kDt));
  for (long i = 0; i < settle_ticks; ++i) {
    plant.lift().set_target(z0, 0.0);
    plant.step(kDt);
  }
  identification::ResponseRecord r;
  r.name = name;
  const auto n = static_cast<size_t>(std::lround(duration_s / kDt));
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * kDt;
    const double u = z0 + offset(t);
    const double v = feed_forward ? (offset(t + 1e-6) - offset(t - 1e-6)) / 2e-6 : 0.0;
    r.t_s.push_back(t);
    r.commanded_position_m.push_back(u);
    r.commanded_velocity_mps.push_back(v);
    r.measured_position_m.push_back(plant.lift().position_m());
    r.measured_force_n.push_back(plant.load_cell().latest().force_n);
    if (e.with_pelvis) r.pelvis_height_m.push_back(plant.truth().pelvis_height_m);
    plant.lift().set_target(u, v);
    plant.step(kDt);
  }
  return r;
}

}  // namespace

double lift_height_for_support(const sim::PlantParameters& p, double support_force_n) {
  // Rope and legs in series carry the support force.
  const double k = p.harness.stiffness_n_per_m, kl = p.body.leg_stiffness_n_per_m;
  const double series = k * kl / (k + kl);
  return p.body.standing_com_height_m + p.harness.rest_length_m + support_force_n / series;
}

identification::ResponseRecord run_step(const Experiment& e) {
  const double lead = e.lead_s, step = e.step_m;
  return run(e, "step", e.step_record_s, [lead, step](double t) { return t >= lead ? step : 0.0; }, false);
}

identification::ResponseRecord run_sweep(const Experiment& e) {
  const double lead = e.lead_s, f0 = e.sweep_f0_hz, T = e.sweep_s;
  const double rate = std::log(e.sweep_f1_hz / f0) / T;
  const double a0 = e.sweep_amplitude_m, amax = e.sweep_accel_mps2;
  auto offset = [=](double t) {
    const double s = t - lead;
    if (s <= 0.0 || s >= T) return 0.0;
    const double f = f0 * std::exp(rate * s);
    const double w = 2.0 * kPi * f;
    const double phase = 2.0 * kPi * f0 * (std::exp(rate * s) - 1.0) / rate;
    const double fade = std::min({1.0, s / 0.5, (T - s) / 0.2});  // smooth-ish start and end
    return fade * std::min(a0, amax / (w * w)) * std::sin(phase);
  };
  return run(e, "sweep", lead + T + 0.3, offset, true);
}

}  // namespace bws::sim
