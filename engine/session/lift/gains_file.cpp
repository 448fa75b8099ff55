#include "session/lift/gains_file.hpp"
#include "core/strict_json.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"
#include "session/capture/atomic_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace bws::session {
namespace {

constexpr const char* kFormat = "bws-gains-1";

double field(const nlohmann::json& block, const std::string& path, const char* block_name, const char* key) {
  if (!block.contains(key)) throw Error(path + ": missing key " + block_name + "." + key);
  const auto& v = block.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0.0))
    throw Error(path + ": " + block_name + "." + key + " must be a positive number, got " + v.dump());
  return v.get<double>();
}

}  // namespace

motion::ControllerGains gains_for(const identification::IdentifiedPlant& plant) {
  return motion::admittance_for(plant.harness.stiffness_n_per_m);
}

void write_gains_file(const std::string& path, const identification::IdentifiedPlant& plant,
                      const motion::ControllerGains& gains, const std::string& source) {
  const nlohmann::json j = {
      {"format", kFormat},
      {"source", source},
      {"identified",
       {{"harness_stiffness_npm", plant.harness.stiffness_n_per_m},
        {"harness_damping_nspm", plant.harness.damping_n_per_mps},
        {"delay_s", plant.lift.delay_s},
        {"servo_bandwidth_hz", plant.lift.bandwidth_hz},
        {"servo_damping", plant.lift.damping},
        {"harness_rms_residual_n", plant.harness_rms_residual_n},
        {"lift_rms_residual_m", plant.lift_rms_residual_m}}},
      {"controller",
       {{"harness_stiffness_npm", gains.harness_stiffness_npm},
        {"admittance_mass_kg", gains.admittance_mass_kg},
        {"admittance_damping_nspm", gains.admittance_damping_nspm},
        {"force_filter_hz", gains.force_filter_hz},
        {"prediction_feedforward", gains.prediction_feedforward}}},
  };
  capture::write_file_atomic(path, j.dump(2) + "\n");
}

motion::ControllerGains read_gains_file(const std::string& path, const motion::ControllerGains& base) {
  require_regular_file(path, path + ": gains file");
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the gains file");
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j;
  strict_json::require_shallow(ss.str(), path);
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(path + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != kFormat)
    throw Error(path + ": not a gains file (\"format\" must be \"" + kFormat + "\")");
  if (!j.contains("controller") || !j["controller"].is_object()) throw Error(path + ": missing key controller");
  const auto& c = j["controller"];
  motion::ControllerGains g = base;
  g.harness_stiffness_npm = field(c, path, "controller", "harness_stiffness_npm");
  g.admittance_mass_kg = field(c, path, "controller", "admittance_mass_kg");
  g.admittance_damping_nspm = field(c, path, "controller", "admittance_damping_nspm");
  g.force_filter_hz = field(c, path, "controller", "force_filter_hz");
  // Optional (files written before it existed keep the default).
  if (c.contains("prediction_feedforward")) {
    const auto& v = c["prediction_feedforward"];
    if (!v.is_number() || !(v.get<double>() >= 0.0 && v.get<double>() <= 1.0))
      throw Error(path + ": controller.prediction_feedforward must be a number in [0, 1], got " + v.dump());
    g.prediction_feedforward = v.get<double>();
  }
  try {
    motion::validate(g);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  return g;
}

}  // namespace bws::session
