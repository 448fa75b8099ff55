// bws kinematics: joint angles and gait cycles from a recorded IMU file.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/text.hpp"
#include "kinematics/kinematics_file.hpp"
#include "kinematics/mounting_file.hpp"
#include "kinematics/readers.hpp"

#include <array>
#include <cstdio>

namespace bws::app {
namespace {

kinematics::TimeWindow parse_window(const std::string& text) {
  const auto colon = text.find(':');
  auto bad = [&] {
    return UsageError("kinematics: --calibration-window expects START:END in seconds, got '" + text + "'");
  };
  if (colon == std::string::npos) throw bad();
  try {
    size_t n0 = 0, n1 = 0;
    const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
    kinematics::TimeWindow w{std::stod(a, &n0), std::stod(b, &n1)};
    if (n0 != a.size() || n1 != b.size()) throw bad();
    if (!(w.t1 > w.t0)) throw UsageError("kinematics: --calibration-window END must be after START, got '" + text + "'");
    return w;
  } catch (const std::logic_error&) {
    throw bad();
  }
}

// --pelvis, --thigh-r, ... in Segment order.
constexpr std::array<const char*, kNumSegments> kSensorOptions{"pelvis", "thigh-r", "shank-r", "thigh-l", "shank-l"};

}  // namespace

int cmd_kinematics(const std::vector<std::string>& argv) {
  std::vector<std::string> value_options{"out", "calibration-window", "mounting", "rate"};
  for (const char* o : kSensorOptions) value_options.emplace_back(o);
  const bool per_sensor_files = count_positionals(argv, value_options) == 0;
  const Args args("kinematics",
                  "Reads an IMU recording (OpenSense .sto quaternion table, or the CSV\n"
                  "time_s,pelvis_qw..qz,thigh_r_qw..,shank_r_qw..,thigh_l_qw..,shank_l_qw..qz),\n"
                  "or one file per sensor (--pelvis ... --shank-l: Xsens MT Manager or DOT exports with\n"
                  "quaternion, rotation-matrix or Euler columns, gaittoolbox files), calibrates on a\n"
                  "standing window, and writes one row per sample:\n"
                  "time_s,hip_flexion_r_deg,knee_flexion_r_deg,hip_flexion_l_deg,knee_flexion_l_deg,cycle_r,cycle_l,...\n"
                  "Unusable samples have empty angle fields; cycle_* is -1 before the first hip peak.",
                  {
                      {"out", "OUT.csv", "output CSV (required)", ""},
                      {"calibration-window", "START:END",
                       "standing window [START, END) in seconds of the file's time; default: the first window of "
                       ">= 2 s in which every sensor turns slower than 0.2 rad/s",
                       ""},
                      {"functional-calibration", "", "refine the sensor-to-segment alignment from the walking (Ceres)", ""},
                      {"mounting", "FILE.json",
                       "how each sensor sits on its segment (see hardware/devices/imu_mounting_paper.json); "
                       "given, sensors far from it are reported; without it the heading comes from the walking",
                       ""},
                      {"pelvis", "FILE", "instead of FILE, one file per sensor: the pelvis (waist) sensor's", ""},
                      {"thigh-r", "FILE", "the right thigh sensor's file", ""},
                      {"shank-r", "FILE", "the right shank sensor's file", ""},
                      {"thigh-l", "FILE", "the left thigh sensor's file", ""},
                      {"shank-l", "FILE", "the left shank sensor's file", ""},
                      {"rate", "HZ", "per-sensor files without time_s: their sampling rate (default: from an "
                                     "Xsens 'Update Rate:' or 'OutputRate:' line, or 'fs=')", ""},
                  },
                  per_sensor_files ? std::vector<std::string>{} : std::vector<std::string>{"FILE"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out")) throw UsageError("kinematics: --out OUT.csv is required");
  std::array<std::string, kNumSegments> sensor_files;
  int given = 0;
  for (Segment s : kSegments)
    if (args.has(kSensorOptions[index(s)])) {
      sensor_files[index(s)] = args.str(kSensorOptions[index(s)]);
      ++given;
    }
  if (!per_sensor_files && given > 0)
    throw UsageError("kinematics: give FILE or the five per-sensor files (--pelvis ...), not both");
  if (per_sensor_files)
    for (Segment s : kSegments)
      if (!args.has(kSensorOptions[index(s)]))
        throw UsageError(std::string("kinematics: missing FILE, or --") + kSensorOptions[index(s)] +
                         (given > 0 ? " (per-sensor files: all five of --pelvis --thigh-r --shank-r --thigh-l --shank-l)"
                                    : " FILE and the other per-sensor files (see --help)"));
  const double rate_hz = args.has("rate") ? args.number_in("rate", 1.0, 10000.0) : 0.0;
  if (args.has("rate") && !per_sensor_files) throw UsageError("kinematics: --rate goes with the per-sensor files");
  kinematics::KinematicsOptions opt;
  if (args.has("calibration-window")) opt.calibration_window = parse_window(args.str("calibration-window"));
  opt.functional_calibration = args.flag("functional-calibration");
  if (args.has("mounting")) {
    opt.nominal = kinematics::read_mounting_file(args.str("mounting"));
  } else {
    // Without a mounting sheet there is nothing to compare the measured
    // mountings with: other tools' files (OpenSense) strap sensors their own way.
    opt.calibration.mounting_warn_deg = 181.0;
  }

  const kinematics::KinematicsResult r =
      per_sensor_files ? [&] {
        kinematics::KinematicsResult k = kinematics::process_recording(kinematics::read_sensor_files(sensor_files, rate_hz), opt);
        kinematics::write_angles_csv(args.str("out"), k);
        return k;
      }()
                       : kinematics::run_kinematics_file(args.positional(0), args.str("out"), opt);
  // A damaged recording can carry thousands (one per skipped or flagged
  // row): the first ones name where, the count says how many.
  constexpr size_t kShownWarnings = 20;
  for (size_t i = 0; i < r.warnings.size() && i < kShownWarnings; ++i)
    std::fprintf(stderr, "bws kinematics: warning: %s\n", terminal_safe(r.warnings[i]).c_str());
  if (r.warnings.size() > kShownWarnings)
    std::fprintf(stderr, "bws kinematics: warning: ... and %zu more warnings (%zu in all)\n",
                 r.warnings.size() - kShownWarnings, r.warnings.size());
  std::printf("calibration window: %.3f:%.3f s (%s), heading from %s\n", r.calibration.window.t0,
              r.calibration.window.t1, r.window_found_automatically ? "found automatically" : "as given",
              r.heading_source.c_str());
  int cycles[2] = {0, 0};
  for (const auto& c : r.segmentation.cycles) ++cycles[index(c.side)];
  std::printf("%zu samples, cycles: right %d, left %d\n", r.samples.size(), cycles[0], cycles[1]);
  std::printf("%s\n", args.str("out").c_str());
  return 0;
}

}  // namespace bws::app
