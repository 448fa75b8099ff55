// Evaluation (not a test): gaittoolbox S02 IMU-derived hip/knee flexion vs the
// same angles from its Vicon segment orientations. The clip has no standing
// window, so the calibration uses rawimu/ (whole recording, Xsens world
// frame); the clip is raw rows 1119..2073, and since joint angles are relative
// rotations the raw orientations there can be used directly.
// Usage: eval_angles_real PATH/TO/shared/data/real [--functional]
#include "kinematics/angles.hpp"
#include "kinematics/calibration.hpp"
#include "kinematics/functional_calibration.hpp"
#include "kinematics/readers.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

using namespace bws;
using namespace bws::kinematics;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: eval_angles_real PATH/TO/shared/data/real [--functional]\n");
    return 2;
  }
  const std::string dir = std::string(argv[1]) + "/gaittoolbox-S02";
  if (!std::filesystem::exists(dir)) {
    std::printf("skipped: %s not found\n", dir.c_str());
    return 0;
  }
  const bool functional = argc > 2 && std::strcmp(argv[2], "--functional") == 0;
  try {
    const ImuRecording raw = read_gaittoolbox_raw(dir);
    const ImuRecording vic = read_gaittoolbox_vicon(dir);
    const auto win = find_still_window(raw.frames, 2.0, 0.2);
    if (!win) throw Error("no still window in rawimu");
    // Use the quietest part the README names (below 0.1 rad/s 4.8-10.8 s) if
    // the automatic window starts earlier, but never beyond what it found.
    const TimeWindow stand{std::max(win->t0, 4.8), std::min(10.8, raw.frames.back().t_s)};
    const double t_clip0 = raw.frames[kGaittoolboxClipFirstRawRow].t_s;
    const double t_clip1 = raw.frames[kGaittoolboxClipFirstRawRow + kGaittoolboxClipRows - 1].t_s;
    const double heading = heading_from_walking(raw.frames, stand, {11.0, raw.frames.back().t_s + 1});
    const Calibration cal = calibrate_static(raw.frames, stand, MountingConfig::paper_default(), {}, heading, raw.source);
    auto q_sb = cal.q_sb;
    if (functional) q_sb = calibrate_functional(raw.frames, {t_clip0, t_clip1 + 0.01}, q_sb).q_sb;
    std::printf("auto still window [%.2f, %.2f) s; calibration window [%.2f, %.2f) s; clip %.2f..%.2f s; %s\n",
                win->t0, win->t1, stand.t0, stand.t1, t_clip0, t_clip1, functional ? "static+functional" : "static");
    const JointAngleEstimator imu(q_sb);
    std::array<Eigen::Quaterniond, kNumSegments> id;
    for (auto& q : id) q = Eigen::Quaterniond::Identity();
    const JointAngleEstimator ref(id);
    const char* names[4] = {"hip_r", "knee_r", "hip_l", "knee_l"};
    double sum[4] = {}, sq[4] = {};
    long n = 0;
    for (long i = 0; i < kGaittoolboxClipRows; ++i) {
      AngleSample a, b;
      imu.compute(raw.frames[kGaittoolboxClipFirstRawRow + i], a);
      ref.compute(vic.frames[i], b);
      const double d[4] = {deg(a.angles.hip[0].flexion - b.angles.hip[0].flexion),
                           deg(a.angles.knee[0].flexion - b.angles.knee[0].flexion),
                           deg(a.angles.hip[1].flexion - b.angles.hip[1].flexion),
                           deg(a.angles.knee[1].flexion - b.angles.knee[1].flexion)};
      for (int j = 0; j < 4; ++j) {
        sum[j] += d[j];
        sq[j] += d[j] * d[j];
      }
      ++n;
    }
    std::printf("%-7s %10s %10s %12s\n", "joint", "rmse_deg", "offset_deg", "rmse-offset");
    for (int j = 0; j < 4; ++j) {
      const double mean = sum[j] / n, rmse = std::sqrt(sq[j] / n);
      std::printf("%-7s %10.2f %10.2f %12.2f\n", names[j], rmse, mean, std::sqrt(std::max(0.0, sq[j] / n - mean * mean)));
    }
    std::printf("target: <= 3 deg with the mean offset removed\n");
  } catch (const Error& e) {
    std::fprintf(stderr, "eval_angles_real: %s\n", e.what());
    return 1;
  }
  return 0;
}
