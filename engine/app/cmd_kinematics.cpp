// bws kinematics: joint angles and gait cycles from a recorded IMU file.
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/text.hpp"
#include "datasets/c3d.hpp"
#include "datasets/nexus_export.hpp"
#include "kinematics/kinematics_file.hpp"
#include "kinematics/mounting_file.hpp"
#include "kinematics/readers.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <optional>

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

// --pelvis, --thigh-r, ... in Segment order, and their standing recordings.
constexpr std::array<const char*, kNumSegments> kSensorOptions{"pelvis", "thigh-r", "shank-r", "thigh-l", "shank-l"};
constexpr std::array<const char*, kNumSegments> kStandingOptions{"standing-pelvis", "standing-thigh-r",
                                                                  "standing-shank-r", "standing-thigh-l",
                                                                  "standing-shank-l"};

// The files of the five options ("" for one not given; some but not all is the caller's to refuse).
std::array<std::string, kNumSegments> files_of(const Args& args, const std::array<const char*, kNumSegments>& options) {
  std::array<std::string, kNumSegments> files;
  for (Segment s : kSegments)
    if (args.has(options[index(s)])) files[index(s)] = args.str(options[index(s)]);
  return files;
}

int count_given(const std::array<std::string, kNumSegments>& files) {
  return static_cast<int>(std::count_if(files.begin(), files.end(), [](const std::string& f) { return !f.empty(); }));
}

std::string option_list(const std::array<const char*, kNumSegments>& options) {
  std::string out;
  for (const char* o : options) out += std::string(out.empty() ? "--" : " --") + o;
  return out;
}

// The per-sensor options given must make a recording joint angles come
// from: the waist and one or both legs, each leg with both its sensors
// (kinematics/recording.hpp worn_sensors), said in option names.
void require_sensor_set(const Args& args, const std::array<const char*, kNumSegments>& options) {
  kinematics::SensorSet has{};
  std::array<std::string, kNumSegments> names;
  for (Segment s : kSegments) {
    has[index(s)] = args.has(options[index(s)]);
    names[index(s)] = std::string("--") + options[index(s)];
  }
  try {
    kinematics::worn_sensors(has, names, "kinematics", 0);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
}

// A gaittoolbox trial folder: its whole raw recording (standing included),
// the sensors' raw files told apart by their clips (kinematics/readers.hpp).
// Any other folder is refused by the reader, saying what it takes.
kinematics::ImuRecording gaittoolbox_recording(const std::string& dir, const std::string& trial) {
  if (kinematics::gaittoolbox_trial_names(dir).empty()) return kinematics::read_imu_file(dir);
  const kinematics::GaittoolboxTrial t = kinematics::find_gaittoolbox_trial(dir, trial);
  if (t.clip_first_raw_row < 0)
    throw Error(dir + ": gaittoolbox trial " + t.name + " has no rawimu/ files matching its clip (the whole recording, "
                "with its standing window, is read from there)");
  kinematics::ImuRecording rec = kinematics::read_gaittoolbox_raw(t);
  std::printf("gaittoolbox trial %s: the raw recording; its clip is rows %ld..%ld\n", terminal_safe(t.name).c_str(),
              t.clip_first_raw_row, t.clip_first_raw_row + t.clip_rows - 1);
  return rec;
}

// Files of joint angles a lab's motion capture computed (a C3D file, a Vicon
// Nexus export): what `bws kinematics` would compute, not what it reads.
// Without this they were refused for a missing time_s column.
void refuse_joint_angle_files(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return;  // the reader says what is wrong
  const bool c3d = datasets::has_c3d_extension(path);
  if (!c3d && !datasets::is_nexus_export(path)) return;
  throw Error(path + ": " + (c3d ? "a C3D file" : "a Vicon Nexus export") +
              " of motion capture, not IMU orientations; its Plug-in Gait joint angles go to `bws estimate` or "
              "`bws dataset from-kinematics` as they are");
}

}  // namespace

int cmd_kinematics(const std::vector<std::string>& argv) {
  std::vector<std::string> value_options{"out", "calibration-window", "mounting", "rate", "standing", "trial"};
  for (const char* o : kSensorOptions) value_options.emplace_back(o);
  for (const char* o : kStandingOptions) value_options.emplace_back(o);
  const bool per_sensor_files = count_positionals(argv, value_options) == 0;
  const Args args("kinematics",
                  "Reads an IMU recording (OpenSense .sto quaternion table, or the CSV\n"
                  "time_s,pelvis_qw..qz,thigh_r_qw..,shank_r_qw..,thigh_l_qw..,shank_l_qw..qz),\n"
                  "or one file per sensor (--pelvis ... --shank-l: Xsens MT Manager or DOT exports with\n"
                  "quaternion, rotation-matrix or Euler columns, gaittoolbox files), or a gaittoolbox trial\n"
                  "folder (its rawimu/ recording, sensors told apart by the imu/ clip), calibrates on a\n"
                  "standing window, and writes one row per sample:\n"
                  "time_s,hip_flexion_r_deg,knee_flexion_r_deg,hip_flexion_l_deg,knee_flexion_l_deg,cycle_r,cycle_l,...\n"
                  "Unusable samples have empty angle fields; cycle_* is -1 before the first hip peak.\n"
                  "A recording of the waist and one leg (the one VCHA follows) is read too: the other\n"
                  "leg's fields stay empty.",
                  {
                      {"out", "OUT.csv", "output CSV (required)", ""},
                      {"calibration-window", "START:END",
                       "standing window [START, END) in seconds of the file's time (of --standing's, when given); "
                       "default: the first window of >= 2 s in which every sensor turns slower than 0.2 rad/s",
                       ""},
                      {"standing", "FILE",
                       "calibrate on this standing recording instead (a static trial, or OpenSense's "
                       "placement_orientations.sto), in FILE's form; for a walk without a still stretch. A file "
                       "shorter than 2 s is all standing pose (one frame allowed)",
                       ""},
                      {"functional-calibration", "", "refine the sensor-to-segment alignment from the walking (Ceres)", ""},
                      {"mounting", "FILE.json",
                       "how each sensor sits on its segment (see hardware/devices/imu_mounting_paper.json); "
                       "given, sensors far from it are reported; without it the heading comes from the walking",
                       ""},
                      {"pelvis", "FILE", "instead of FILE, one file per sensor: the pelvis (waist) sensor's", ""},
                      {"thigh-r", "FILE", "the right thigh sensor's file", ""},
                      {"shank-r", "FILE", "the right shank sensor's file", ""},
                      {"thigh-l", "FILE", "the left thigh sensor's file (a recording of one leg leaves out the "
                                          "other leg's two files: its angles stay empty)", ""},
                      {"shank-l", "FILE", "the left shank sensor's file", ""},
                      {"standing-pelvis", "FILE", "with the per-sensor files, as --standing: the standing "
                                                  "recording's pelvis sensor file", ""},
                      {"standing-thigh-r", "FILE", "... its right thigh sensor's", ""},
                      {"standing-shank-r", "FILE", "... its right shank sensor's", ""},
                      {"standing-thigh-l", "FILE", "... its left thigh sensor's", ""},
                      {"standing-shank-l", "FILE", "... its left shank sensor's", ""},
                      {"rate", "HZ", "per-sensor files without time_s: their sampling rate (default: from an "
                                     "Xsens 'Update Rate:' or 'OutputRate:' line, or 'fs=')", ""},
                      {"trial", "T", "a gaittoolbox folder holding several trials: the one to read", ""},
                  },
                  per_sensor_files ? std::vector<std::string>{} : std::vector<std::string>{"FILE"}, argv);
  if (args.print_help_if_requested()) return 0;
  if (!args.has("out")) throw UsageError("kinematics: --out OUT.csv is required");
  const std::array<std::string, kNumSegments> sensor_files = files_of(args, kSensorOptions);
  const std::array<std::string, kNumSegments> standing_files = files_of(args, kStandingOptions);
  const int given = count_given(sensor_files), standing_given = count_given(standing_files);
  if (!per_sensor_files && given > 0)
    throw UsageError("kinematics: give FILE or the per-sensor files (--pelvis ...), not both");
  if (per_sensor_files && given == 0)
    throw UsageError("kinematics: missing FILE, or --pelvis FILE and the other per-sensor files (see --help)");
  if (per_sensor_files) require_sensor_set(args, kSensorOptions);
  if (!per_sensor_files && standing_given > 0)
    throw UsageError("kinematics: --standing-pelvis ... go with the per-sensor files; with FILE, give --standing");
  if (per_sensor_files && args.has("standing"))
    throw UsageError("kinematics: with the per-sensor files the standing recording is one file per sensor too: " +
                     option_list(kStandingOptions));
  if (standing_given > 0) require_sensor_set(args, kStandingOptions);
  const double rate_hz = args.has("rate") ? args.number_in("rate", 1.0, 10000.0) : 0.0;
  if (args.has("rate") && !per_sensor_files) throw UsageError("kinematics: --rate goes with the per-sensor files");
  std::error_code ec;
  const bool folder = !per_sensor_files && std::filesystem::is_directory(args.positional(0), ec);
  if (args.has("trial") && !folder) throw UsageError("kinematics: --trial goes with a gaittoolbox trial folder");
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

  // The standing recording, when given, is read as its walking counterpart
  // is, but may be a single frame.
  std::optional<kinematics::ImuRecording> standing;
  if (args.has("standing")) standing = kinematics::read_imu_file(args.str("standing"), kinematics::FramesNeeded::AtLeastOne);
  if (standing_given > 0)
    standing = kinematics::read_sensor_files(standing_files, rate_hz, kinematics::FramesNeeded::AtLeastOne);
  if (!per_sensor_files && !folder) refuse_joint_angle_files(args.positional(0));
  const kinematics::ImuRecording rec = per_sensor_files ? kinematics::read_sensor_files(sensor_files, rate_hz)
                                       : folder         ? gaittoolbox_recording(args.positional(0), args.str("trial"))
                                                        : kinematics::read_imu_file(args.positional(0));
  const kinematics::KinematicsResult r = [&] {
    try {
      return standing ? kinematics::process_recording(rec, opt, *standing) : kinematics::process_recording(rec, opt);
    } catch (const kinematics::NoCalibrationWindow& e) {
      if (standing) throw;
      throw Error(std::string(e.what()) + " (a walk without one calibrates on a standing recording: " +
                  (per_sensor_files ? option_list(kStandingOptions) : std::string("--standing")) + ")");
    }
  }();
  kinematics::write_angles_csv(args.str("out"), r);
  // A damaged recording can carry thousands (one per skipped or flagged
  // row): the first ones name where, the count says how many.
  constexpr size_t kShownWarnings = 20;
  for (size_t i = 0; i < r.warnings.size() && i < kShownWarnings; ++i)
    std::fprintf(stderr, "bws kinematics: warning: %s\n", terminal_safe(r.warnings[i]).c_str());
  if (r.warnings.size() > kShownWarnings)
    std::fprintf(stderr, "bws kinematics: warning: ... and %zu more warnings (%zu in all)\n",
                 r.warnings.size() - kShownWarnings, r.warnings.size());
  if (r.window_is_whole_standing_file) {
    const auto& f = standing->frames;
    std::printf("calibration window: all of %s (%zu frame%s, %.3f..%.3f s), heading from %s\n",
                terminal_safe(r.calibration_source).c_str(), f.size(), f.size() == 1 ? "" : "s", f.front().t_s,
                f.back().t_s, r.heading_source.c_str());
  } else {
    std::printf("calibration window: %.3f:%.3f s%s%s (%s), heading from %s\n", r.calibration.window.t0,
                r.calibration.window.t1, standing ? " of " : "",
                standing ? terminal_safe(r.calibration_source).c_str() : "",
                r.window_found_automatically ? "found automatically" : "as given", r.heading_source.c_str());
  }
  int cycles[2] = {0, 0};
  for (const auto& c : r.segmentation.cycles) ++cycles[index(c.side)];
  auto cycles_of = [&](Side side) {
    return kinematics::leg_worn(rec.worn, side) ? std::to_string(cycles[index(side)]) : std::string("- (not worn)");
  };
  std::printf("%zu samples, cycles: right %s, left %s\n", r.samples.size(), cycles_of(Side::Right).c_str(),
              cycles_of(Side::Left).c_str());
  std::printf("%s\n", args.str("out").c_str());
  return 0;
}

}  // namespace bws::app
