// Evaluation (not a test): gaittoolbox S02 IMU-derived hip/knee flexion vs the
// same angles from its Vicon segment orientations. The clip has no standing
// window, so the calibration uses rawimu/ (whole recording, Xsens world
// frame); the clip is raw rows 1119..2073, and since joint angles are relative
// rotations the raw orientations there can be used directly.
//
// Runs once per shank sensor pair (LowLeg, LowLeg2) and prints, per pair:
//  * the knee's off-hinge spread (SD of knee ab/adduction from the IMUs alone,
//    no Vicon): the pair whose motion relative to the thigh is more
//    hinge-like is the better attached one, and is the one reported as chosen;
//  * flexion RMSE vs Vicon, raw and with the mean offset removed;
//  * a diagnostic floor ("rigid oracle"): per sensor, the constant world
//    rotation X and sensor-to-segment rotation Y that best map the IMU onto
//    the Vicon segment over the clip (V = X S Y, least squares). It uses Vicon,
//    so it is not a method, but no constant calibration can do better than
//    its per-segment residual, which is the sensor's motion relative to the
//    Vicon segment (soft tissue, strap, marker model) plus heading disturbance.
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

namespace {

using Quats = std::array<Eigen::Quaterniond, kNumSegments>;
const char* kJoint[4] = {"hip_r", "knee_r", "hip_l", "knee_l"};

struct Stats {
  double sum[4] = {}, sq[4] = {};
  long n = 0;
  void add(const double d[4]) {
    for (int j = 0; j < 4; ++j) sum[j] += d[j], sq[j] += d[j] * d[j];
    ++n;
  }
  double mean(int j) const { return sum[j] / n; }
  double rmse(int j) const { return std::sqrt(sq[j] / n); }
  double rmse_centred(int j) const { return std::sqrt(std::max(0.0, sq[j] / n - mean(j) * mean(j))); }
};

double flex(const AngleSample& a, int j) {
  return j % 2 == 0 ? a.angles.hip[j / 2].flexion : a.angles.knee[j / 2].flexion;
}

// Flexion error of the IMU (frames, q_sb, optional world rotations) vs Vicon over the clip.
Stats compare(const std::vector<ImuFrame>& raw, const ImuRecording& vic, const Quats& q_sb) {
  const JointAngleEstimator imu(q_sb);
  Quats id;
  for (auto& q : id) q = Eigen::Quaterniond::Identity();
  const JointAngleEstimator ref(id);
  Stats st;
  for (long i = 0; i < kGaittoolboxClipRows; ++i) {
    AngleSample a, b;
    imu.compute(raw[kGaittoolboxClipFirstRawRow + i], a);
    ref.compute(vic.frames[i], b);
    double d[4];
    for (int j = 0; j < 4; ++j) d[j] = deg(flex(a, j) - flex(b, j));
    st.add(d);
  }
  return st;
}

void print(const Stats& st) {
  std::printf("  %-7s %10s %10s %12s\n", "joint", "rmse_deg", "offset_deg", "rmse-offset");
  for (int j = 0; j < 4; ++j)
    std::printf("  %-7s %10.2f %10.2f %12.2f\n", kJoint[j], st.rmse(j), st.mean(j), st.rmse_centred(j));
}

// SD of knee ab/adduction over the walk [deg], IMUs only.
double knee_off_hinge_sd(const std::vector<ImuFrame>& frames, const TimeWindow& walk, const Quats& q_sb, Side side) {
  const JointAngleEstimator est(q_sb);
  double s = 0, q = 0;
  long n = 0;
  for (const ImuFrame& f : frames) {
    if (!walk.contains(f.t_s)) continue;
    AngleSample a;
    est.compute(f, a);
    if (!a.knee_valid[index(side)]) continue;
    const double v = deg(a.angles.knee[index(side)].adduction);
    s += v, q += v * v, ++n;
  }
  return n ? std::sqrt(std::max(0.0, q / n - (s / n) * (s / n))) : 0.0;
}

// Rigid oracle: V = X * S * Y per segment, alternating eigenvector means,
// started from 12 headings of X (the problem has local minima).
void rigid_oracle(std::vector<ImuFrame> raw, const ImuRecording& vic) {
  const long i0 = kGaittoolboxClipFirstRawRow, n = kGaittoolboxClipRows;
  Quats Y;
  std::printf("  rigid oracle per segment: residual rms about segment x (flexion axis) / y / z [deg], X heading [deg]\n");
  for (int k = 0; k < kNumSegments; ++k) {
    double best = 1e300;
    Eigen::Quaterniond bx = Eigen::Quaterniond::Identity(), by = Eigen::Quaterniond::Identity();
    for (int h = 0; h < 12; ++h) {
      Eigen::Quaterniond X(Eigen::AngleAxisd(rad(30.0 * h), Eigen::Vector3d::UnitZ()));
      Eigen::Quaterniond Yk = Eigen::Quaterniond::Identity();
      for (int it = 0; it < 60; ++it) {
        std::vector<Eigen::Quaterniond> ys, xs;
        for (long i = 0; i < n; ++i) ys.push_back(raw[i0 + i].q_ws[k].conjugate() * X.conjugate() * vic.frames[i].q_ws[k]);
        Yk = average_quaternion(ys);
        for (long i = 0; i < n; ++i) xs.push_back(vic.frames[i].q_ws[k] * Yk.conjugate() * raw[i0 + i].q_ws[k].conjugate());
        X = average_quaternion(xs);
      }
      double e = 0;
      for (long i = 0; i < n; ++i) e += std::pow(angle_between(vic.frames[i].q_ws[k], X * raw[i0 + i].q_ws[k] * Yk), 2);
      if (e < best) best = e, bx = X, by = Yk;
    }
    Eigen::Vector3d r2 = Eigen::Vector3d::Zero();
    for (long i = 0; i < n; ++i) {
      const Eigen::AngleAxisd d(vic.frames[i].q_ws[k].conjugate() * bx * raw[i0 + i].q_ws[k] * by);
      const Eigen::Vector3d v = d.axis() * d.angle();
      r2 += v.cwiseProduct(v);
    }
    r2 /= static_cast<double>(n);
    const Eigen::Vector3d fwd = bx * Eigen::Vector3d::UnitY();
    std::printf("    %-8s %6.2f %6.2f %6.2f   %7.1f\n", segment_name(static_cast<Segment>(k)), deg(std::sqrt(r2.x())),
                deg(std::sqrt(r2.y())), deg(std::sqrt(r2.z())), deg(std::atan2(-fwd.x(), fwd.y())));
    for (ImuFrame& f : raw) f.q_ws[k] = bx * f.q_ws[k];
    Y[k] = by;
  }
  print(compare(raw, vic, Y));
}

}  // namespace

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
    const ImuRecording vic = read_gaittoolbox_vicon(dir);
    std::array<double, 2> best_sd{1e300, 1e300};
    std::array<const char*, 2> best{"", ""};
    for (GaittoolboxShank shank : {GaittoolboxShank::LowLeg, GaittoolboxShank::LowLeg2}) {
      const char* sname = shank == GaittoolboxShank::LowLeg ? "LowLeg" : "LowLeg2";
      const ImuRecording raw = read_gaittoolbox_raw(dir, shank);
      const auto win = find_still_window(raw.frames, 2.0, 0.2);
      if (!win) throw Error("no still window in rawimu");
      // Use the quietest part the README names (below 0.1 rad/s 4.8-10.8 s) if
      // the automatic window starts earlier, but never beyond what it found.
      const TimeWindow stand{std::max(win->t0, 4.8), std::min(10.8, raw.frames.back().t_s)};
      const TimeWindow walk{11.0, raw.frames.back().t_s + 1};
      const double t_clip0 = raw.frames[kGaittoolboxClipFirstRawRow].t_s;
      const double t_clip1 = raw.frames[kGaittoolboxClipFirstRawRow + kGaittoolboxClipRows - 1].t_s;
      const double heading = heading_from_walking(raw.frames, stand, walk);
      const Calibration cal =
          calibrate_static(raw.frames, stand, MountingConfig::paper_default(), {}, heading, raw.source);
      Quats q_sb = cal.q_sb;
      if (functional) q_sb = calibrate_functional(raw.frames, {t_clip0, t_clip1 + 0.01}, q_sb).q_sb;
      std::printf("shank sensors %s: calibration window [%.2f, %.2f) s (auto still window [%.2f, %.2f)); clip %.2f..%.2f s; %s\n",
                  sname, stand.t0, stand.t1, win->t0, win->t1, t_clip0, t_clip1,
                  functional ? "static+functional" : "static");
      for (Side side : kSides) {
        const double sd = knee_off_hinge_sd(raw.frames, walk, q_sb, side);
        std::printf("  knee %c off-hinge (ab/adduction SD, IMU only): %.2f deg\n", side_letter(side), sd);
        if (sd < best_sd[index(side)]) best_sd[index(side)] = sd, best[index(side)] = sname;
      }
      print(compare(raw.frames, vic, q_sb));
      rigid_oracle(raw.frames, vic);
    }
    std::printf("most hinge-like shank sensor: right %s, left %s\n", best[0], best[1]);
    std::printf("target: <= 3 deg with the mean offset removed\n");
  } catch (const Error& e) {
    std::fprintf(stderr, "eval_angles_real: %s\n", e.what());
    return 1;
  }
  return 0;
}
