// Tracking on the reference plant (docs/motion.md): the VCHA lift error
// against the commanded trajectory and the constant-BWS force error against
// r x body weight, at 0.8, 1.0 and 1.2 m/s (the paper's protocol speeds), for
// a healthy and a hemiplegic subject. A benchmark program, not a test: it
// prints figures.
//
//   eval_tracking [--duration S] [--seeds N] [--mass KG] [--model PATH] [--gains GAINS.json]
//                 [--device FILE.json] [--force-filter HZ] [--feedforward GAMMA]
//                 [--admittance-mass KG] [--admittance-damping NS/M] [--stiffness N/M]
#include "core/device_config.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "session/lift/gains_file.hpp"
#include "session/simulation/simulate.hpp"
#include "support/temp_dir.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

double arg(int argc, char** argv, const char* name, double fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return std::atof(argv[i + 1]);
  return fallback;
}
std::string sarg(int argc, char** argv, const char* name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace bws;
  const double duration = arg(argc, argv, "--duration", 40.0);
  const int seeds = static_cast<int>(arg(argc, argv, "--seeds", 2));
  const double mass = arg(argc, argv, "--mass", 75.0);
  const std::string model = sarg(argc, argv, "--model", BWS_DEFAULT_MODEL);
  const std::string gains_file = sarg(argc, argv, "--gains", "");
  motion::ControllerGains gains = gains_file.empty() ? motion::ControllerGains{} : session::read_gains_file(gains_file);
  gains.admittance_mass_kg = arg(argc, argv, "--admittance-mass", gains.admittance_mass_kg);
  gains.admittance_damping_nspm = arg(argc, argv, "--admittance-damping", gains.admittance_damping_nspm);
  gains.harness_stiffness_npm = arg(argc, argv, "--stiffness", gains.harness_stiffness_npm);
  gains.force_filter_hz = arg(argc, argv, "--force-filter", gains.force_filter_hz);
  gains.prediction_feedforward = arg(argc, argv, "--feedforward", gains.prediction_feedforward);

  const std::string device_file = sarg(argc, argv, "--device", "");
  const DeviceConfig device = device_file.empty() ? DeviceConfig{} : load_device_config(device_file);
  test::TempDir tmp("bws-eval-tracking");
  std::printf("reference plant, %g s per run, %d seeds, %g kg; gains M %g kg, D %g N s/m, k %g N/m, feed-forward %g\n",
              duration, seeds, mass, gains.admittance_mass_kg, gains.admittance_damping_nspm,
              gains.harness_stiffness_npm, gains.prediction_feedforward);
  std::printf("%-10s %-11s %5s  %-26s  %-28s  %s  %s\n", "subject", "strategy", "speed", "VCHA lift error RMS/max mm",
              "force error RMS % BW (meas/true)", "min force N", "clipped ticks");
  for (const char* profile : {"healthy", "hemiplegic"}) {
    for (const char* strategy : {"vcha", "constant"}) {
      for (const double speed : {0.8, 1.0, 1.2}) {
        double rms_pos = 0, max_pos = 0, rms_f = 0, rms_ft = 0, min_f = 1e300, clipped = 0;
        for (int seed = 1; seed <= seeds; ++seed) {
          session::SimulateOptions o;
          o.walker.speed_mps = speed;
          o.walker.profile = std::strcmp(profile, "healthy") == 0 ? subject::Profile::Healthy : subject::Profile::Hemiplegic;
          o.walker.body.mass_kg = mass;
          o.duration_s = duration;
          o.seed = static_cast<uint64_t>(seed);
          o.out_dir = tmp.path().string();
          o.model_path = model;
          session::LiftSessionOptions lift;
          lift.strategy = session::parse_strategy(strategy);
          lift.support_ratio = o.walker.profile == subject::Profile::Healthy ? 0.2 : 0.4;
          lift.gains = gains;
          lift.device = device;
          lift.make_plant = sim::make_sim_rig;
          o.lift = lift;
          SimClock clock;
          const session::SimulateSummary s = session::run_simulation(o, clock, 1706702400 + seed);
          const auto& j = s.lift;
          auto num = [&](const char* k) { return j[k].is_number() ? j[k].get<double>() : 0.0; };
          rms_pos += num("vcha_lift_error_rms_mm") / seeds;
          max_pos = std::max(max_pos, num("vcha_lift_error_max_mm"));
          rms_f += num("force_error_rms_pct_bw") / seeds;
          rms_ft += num("true_force_error_rms_pct_bw") / seeds;
          min_f = std::min(min_f, num("min_harness_force_walking_n"));
          clipped += num("envelope_clipped_ticks");
        }
        std::printf("%-10s %-11s %5.1f  %8.2f / %-15.2f  %8.2f / %-17.2f  %8.1f  %.0f\n", profile, strategy, speed,
                    rms_pos, max_pos, rms_f, rms_ft, min_f, clipped);
      }
    }
  }
  return 0;
}
