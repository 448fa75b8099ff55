// bws simulate: a virtual subject walking through the kinematics pipeline.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/clock.hpp"
#include "kinematics/mounting_file.hpp"
#include "session/simulation/simulate.hpp"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>

namespace bws::app {

int cmd_simulate(const std::vector<std::string>& argv) {
  const auto e = subject::ImuErrorModel::measurement_default();
  const Args args("simulate",
                  "Runs the virtual walker and its five simulated IMUs (waist, thighs, shanks) through\n"
                  "standing calibration, joint angles and gait segmentation, and writes a session folder\n"
                  "DIR/<session-id>/ with events.lcmlog, manifest.json and csv/<CHANNEL>.csv.\n"
                  "The same seed gives byte-identical logs and CSV. The last line printed is the folder.",
                  {
                      {"speed", "M/S", "treadmill speed, 0.4 .. 1.8", "1.0"},
                      {"profile", "NAME", "healthy | hemiplegic", "healthy"},
                      {"severity", "LEVEL", "hemiplegic paretic-leg Lovett grade: III | IV (III more impaired)", "IV"},
                      {"paretic-side", "SIDE", "r | l", "r"},
                      {"height", "M", "body height", "1.70"},
                      {"leg-ratio", "R", "leg length (standing hip height) / body height", "0.53"},
                      {"mass", "KG", "body mass", "70"},
                      {"variability", "X", "scale of cycle-to-cycle variability (0 = identical cycles)", "1"},
                      {"stand", "S", "quiet standing at the start, used for calibration", "3"},
                      {"duration", "S", "session length, standing included", "60"},
                      {"seed", "N", "seed of every random draw", "1"},
                      {"imu-noise", "DEG", "IMU white noise, RMS total angle", std::to_string(e.white_noise_deg_rms).substr(0, 3)},
                      {"imu-misalignment", "DEG", "fixed mounting error per sensor", std::to_string(e.misalignment_deg).substr(0, 3)},
                      {"imu-drift", "DEG/MIN", "orientation drift per sensor", std::to_string(e.drift_deg_per_min).substr(0, 3)},
                      {"imu-dropout", "P", "probability a sensor sample is dropped", "0"},
                      {"imu-jitter", "MS", "device timestamp jitter (sd)", "0"},
                      {"mounting", "FILE.json", "nominal sensor mounting (default: the paper layout, "
                                                "hardware/devices/imu_mounting_paper.json)", ""},
                      {"model", "PATH", "CoM-height LSTM for the estimation hop (BWS_COM_PREDICTION)", BWS_DEFAULT_MODEL},
                      {"no-estimation", "", "run without the LSTM", ""},
                      {"imu-csv", "PATH", "also write the IMU stream as the CSV `bws kinematics` reads", ""},
                      {"out", "DIR", "where session folders go", "./sessions"},
                      {"realtime", "", "pace the session at 100 Hz on the wall clock instead of as fast as possible", ""},
                  },
                  {}, argv);
  if (args.print_help_if_requested()) return 0;
  session::SimulateOptions o;
  auto& w = o.walker;
  w.speed_mps = args.number_in("speed", 0.4, 1.8);
  const std::string profile = args.str("profile");
  if (profile == "healthy") w.profile = subject::Profile::Healthy;
  else if (profile == "hemiplegic") w.profile = subject::Profile::Hemiplegic;
  else throw UsageError("simulate: --profile must be healthy or hemiplegic, got '" + profile + "'");
  const std::string severity = args.str("severity");
  if (severity == "III") w.severity = subject::Lovett::III;
  else if (severity == "IV") w.severity = subject::Lovett::IV;
  else throw UsageError("simulate: --severity must be III or IV, got '" + severity + "'");
  const std::string side = args.str("paretic-side");
  if (side == "r") w.paretic_side = Side::Right;
  else if (side == "l") w.paretic_side = Side::Left;
  else throw UsageError("simulate: --paretic-side must be r or l, got '" + side + "'");
  w.body.height_m = args.number("height");
  w.body.leg_ratio = args.number("leg-ratio");
  w.body.mass_kg = args.number("mass");
  w.variability = args.number("variability");
  w.stand_s = args.number("stand");
  o.duration_s = args.number_in("duration", 0.0, 7 * 24 * 3600.0);
  const long seed = args.integer("seed");
  if (seed < 0) throw UsageError("simulate: --seed must be >= 0, got " + args.str("seed"));
  o.seed = static_cast<uint64_t>(seed);
  o.imu.white_noise_deg_rms = args.number("imu-noise");
  o.imu.misalignment_deg = args.number("imu-misalignment");
  o.imu.drift_deg_per_min = args.number("imu-drift");
  o.imu.dropout_prob = args.number("imu-dropout");
  o.imu.timestamp_jitter_ms = args.number("imu-jitter");
  o.imu_csv = args.str("imu-csv");
  if (args.has("mounting")) o.mounting = kinematics::read_mounting_file(args.str("mounting"));
  o.out_dir = args.str("out");
  o.realtime = args.flag("realtime");
  if (!args.flag("no-estimation")) {
    o.model_path = args.str("model");
    // The shipped default model may be absent in a tree that has not trained
    // one; a model asked for explicitly must exist.
    if (!args.has("model") && !std::ifstream(o.model_path)) {
      std::fprintf(stderr, "bws simulate: no model at %s; running without estimation\n", o.model_path.c_str());
      o.model_path.clear();
    }
  }

  SimClock sim_clock;
  SteadyClock wall_clock;
  Clock& clock = o.realtime ? static_cast<Clock&>(wall_clock) : static_cast<Clock&>(sim_clock);
  const session::SimulateSummary s = session::run_simulation(o, clock, std::time(nullptr));

  for (const auto& warning : s.warnings) std::fprintf(stderr, "bws simulate: warning: %s\n", warning.c_str());
  std::printf("cycles detected: right %d, left %d (walker: %d, %d hip peaks)\n", s.cycles[0], s.cycles[1],
              s.true_cycles[0], s.true_cycles[1]);
  std::printf("flexion RMSE vs truth: hip %.2f deg, knee %.2f deg\n", s.hip_flexion_rmse_deg, s.knee_flexion_rmse_deg);
  if (s.predictions > 0)
    std::printf("CoM predictions: %d cycles, RMSE vs truth %.2f mm (max %.2f mm), hand-over median %.2f ms, max %.2f ms\n",
                s.predictions, s.prediction_rmse_mm, s.prediction_max_error_mm, s.handoff_median_ms, s.handoff_max_ms);
  if (o.realtime) std::printf("real-time overruns: %llu\n", static_cast<unsigned long long>(s.overruns));
  if (!o.imu_csv.empty()) std::printf("IMU CSV: %s\n", o.imu_csv.c_str());
  // An absolute path, so the last line can be pasted from any directory.
  std::printf("%s\n", std::filesystem::absolute(s.session_dir).lexically_normal().c_str());
  return 0;
}

}  // namespace bws::app
