// bws kinematics: joint angles and gait cycles from a recorded IMU file.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "kinematics/kinematics_file.hpp"
#include "kinematics/mounting_file.hpp"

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

}  // namespace

int cmd_kinematics(const std::vector<std::string>& argv) {
  const Args args("kinematics",
                  "Reads an IMU recording (OpenSense .sto quaternion table, or the CSV\n"
                  "time_s,pelvis_qw..qz,thigh_r_qw..,shank_r_qw..,thigh_l_qw..,shank_l_qw..qz),\n"
                  "calibrates on a standing window, and writes one row per input sample:\n"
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
                  },
                  {"FILE"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out")) throw UsageError("kinematics: --out OUT.csv is required");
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

  const kinematics::KinematicsResult r = kinematics::run_kinematics_file(args.positional(0), args.str("out"), opt);
  for (const auto& w : r.warnings) std::fprintf(stderr, "bws kinematics: warning: %s\n", w.c_str());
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
