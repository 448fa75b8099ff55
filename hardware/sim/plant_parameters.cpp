#include "hardware/sim/plant_parameters.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>

namespace bws::sim {
namespace {

void check_range(const char* key, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream os;
    os << "plant parameters: " << key << " (" << v << ") must be in [" << lo << ", " << hi << "]";
    throw Error(os.str());
  }
}

}  // namespace

PlantParameters PlantParameters::reference() { return PlantParameters{}; }

void PlantParameters::validate() const {
  check_range("lift.servo_bandwidth_hz", lift.servo_bandwidth_hz, 1.0, 100.0);
  check_range("lift.servo_damping", lift.servo_damping, 0.3, 2.0);
  check_range("lift.integral_ratio", lift.integral_ratio, 0.0, 0.5);
  check_range("lift.reflected_mass_kg", lift.reflected_mass_kg, 1.0, 500.0);
  check_range("lift.viscous_n_per_mps", lift.viscous_n_per_mps, 0.0, 1e4);
  check_range("lift.coulomb_n", lift.coulomb_n, 0.0, 1e3);
  check_range("lift.coulomb_smoothing_mps", lift.coulomb_smoothing_mps, 1e-5, 0.1);
  check_range("lift.rated_force_n", lift.rated_force_n, 100.0, 2e4);
  check_range("lift.peak_force_ratio", lift.peak_force_ratio, 1.0, 5.0);
  check_range("lift.over_current_s", lift.over_current_s, 1e-3, 10.0);
  check_range("lift.following_error_max_m", lift.following_error_max_m, 1e-4, 1.0);
  check_range("lift.transport_delay_s", lift.transport_delay_s, 0.0, 0.05);
  check_range("lift.encoder_resolution_m", lift.encoder_resolution_m, 0.0, 1e-3);
  check_range("lift.quick_stop_decel_mps2", lift.quick_stop_decel_mps2, 0.1, 20.0);
  check_range("harness.stiffness_n_per_m", harness.stiffness_n_per_m, 100.0, 1e6);
  check_range("harness.damping_n_per_mps", harness.damping_n_per_mps, 0.0, 1e5);
  check_range("harness.rest_length_m", harness.rest_length_m, 0.05, 2.0);
  check_range("body.mass_kg", body.mass_kg, 50.0, 120.0);
  check_range("body.leg_stiffness_n_per_m", body.leg_stiffness_n_per_m, 1e3, 1e6);
  check_range("body.leg_damping_n_per_mps", body.leg_damping_n_per_mps, 0.0, 1e5);
  check_range("body.standing_com_height_m", body.standing_com_height_m, 0.4, 1.5);
  check_range("load_cell.noise_sd_n", load_cell.noise_sd_n, 0.0, 100.0);
  check_range("load_cell.offset_n", load_cell.offset_n, -500.0, 500.0);
  check_range("load_cell.rate_hz", load_cell.rate_hz, 10.0, 10000.0);
  check_range("belt.time_constant_s", belt.time_constant_s, 1e-3, 5.0);
  check_range("belt.accel_max_mps2", belt.accel_max_mps2, 0.01, 10.0);
  check_range("belt.speed_max_mps", belt.speed_max_mps, 0.1, 10.0);
  check_range("substep_ns", static_cast<double>(substep_ns), 1e4, 1e6);
  if (1000000 % substep_ns != 0) {
    std::ostringstream os;
    os << "plant parameters: substep_ns (" << substep_ns << ") must divide 1 ms exactly";
    throw Error(os.str());
  }
}

}  // namespace bws::sim
