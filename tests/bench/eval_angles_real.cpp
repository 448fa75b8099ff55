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
#include "gaittoolbox_trials.hpp"
#include "kinematics/readers.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>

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
Stats compare(const std::vector<ImuFrame>& raw, const ImuRecording& vic, const Quats& q_sb, long i0) {
  const JointAngleEstimator imu(q_sb);
  Quats id;
  for (auto& q : id) q = Eigen::Quaterniond::Identity();
  const JointAngleEstimator ref(id);
  Stats st;
  for (long i = 0; i < static_cast<long>(vic.frames.size()); ++i) {
    AngleSample a, b;
    imu.compute(raw[i0 + i], a);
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
void rigid_oracle(std::vector<ImuFrame> raw, const ImuRecording& vic, long i0) {
  const long n = static_cast<long>(vic.frames.size());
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
  print(compare(raw, vic, Y, i0));
}

int evaluate(const GaittoolboxTrial& trial, bool functional, std::optional<TimeWindow> given) {
  std::printf("== %s, trial %s: clip = raw rows %ld..%ld\n", trial.dir.c_str(), trial.name.c_str(),
              trial.clip_first_raw_row, trial.clip_first_raw_row + trial.clip_rows - 1);
  if (trial.clip_first_raw_row < 0) throw Error(trial.dir + ": trial " + trial.name + " has no rawimu/ files matching its clip");
  const long i0 = trial.clip_first_raw_row;
  const ImuRecording vic = read_gaittoolbox_vicon(trial);
  std::array<double, 2> best_sd{1e300, 1e300};
  std::array<const char*, 2> best{"", ""};
  for (GaittoolboxShank shank : {GaittoolboxShank::LowLeg, GaittoolboxShank::LowLeg2}) {
    const char* sname = shank == GaittoolboxShank::LowLeg ? "LowLeg" : "LowLeg2";
    const ImuRecording raw = read_gaittoolbox_raw(trial, shank);
    if (i0 + static_cast<long>(vic.frames.size()) > static_cast<long>(raw.frames.size()))
      throw Error(raw.source + ": the clip runs past the raw recording's frames");
    // The window bws kinematics finds by default, or the one given (S02's
    // figures in docs/kinematics.md: 4.8:10.8, the quietest 6 s of its standing).
    const auto win = find_still_window(raw.frames, 2.0, 0.2);
    if (!win) throw Error("no still window in rawimu");
    const TimeWindow stand = given ? *given : *win;
    const TimeWindow walk{stand.t1 + 0.2, raw.frames.back().t_s + 1};
    const double t_clip0 = raw.frames[i0].t_s;
    const double t_clip1 = raw.frames[i0 + static_cast<long>(vic.frames.size()) - 1].t_s;
    // The calibration bws kinematics makes of the sensors worn: the heading
    // from walking, static, then (asked for) functional over the clip.
    auto calibrated = [&](const SensorSet& worn) {
      Quats q = calibrate_static(raw.frames, stand, MountingConfig::paper_default(), {},
                                 heading_from_walking(raw.frames, stand, walk, worn), raw.source, worn)
                    .q_sb;
      if (functional) q = calibrate_functional(raw.frames, {t_clip0, t_clip1 + 0.01}, q, {}, worn).q_sb;
      return q;
    };
    const Quats q_sb = calibrated(kAllSensors);
    std::printf("shank sensors %s: calibration window [%.2f, %.2f) s (auto still window [%.2f, %.2f)); clip %.2f..%.2f s; %s\n",
                sname, stand.t0, stand.t1, win->t0, win->t1, t_clip0, t_clip1, functional ? "static+functional" : "static");
    for (Side side : kSides) {
      const double sd = knee_off_hinge_sd(raw.frames, walk, q_sb, side);
      std::printf("  knee %c off-hinge (ab/adduction SD, IMU only): %.2f deg\n", side_letter(side), sd);
      if (sd < best_sd[index(side)]) best_sd[index(side)] = sd, best[index(side)] = sname;
    }
    print(compare(raw.frames, vic, q_sb, i0));
    // A recording of one leg (bws kinematics of the waist and that leg's
    // sensors): the heading from that knee's axis alone.
    for (Side side : kSides) {
      const Side other = side == Side::Right ? Side::Left : Side::Right;
      SensorSet worn = kAllSensors;
      worn[index(thigh(other))] = worn[index(bws::shank(other))] = false;
      const Quats q1 = calibrated(worn);
      const Stats st = compare(raw.frames, vic, q1, i0);
      const int h = 2 * index(side), k = h + 1;
      std::printf("  %s leg only: %-7s %6.2f %6.2f %6.2f   %-7s %6.2f %6.2f %6.2f\n",
                  side_word(side), kJoint[h], st.rmse(h), st.mean(h), st.rmse_centred(h),
                  kJoint[k], st.rmse(k), st.mean(k), st.rmse_centred(k));
    }
    rigid_oracle(raw.frames, vic, i0);
  }
  std::printf("most hinge-like shank sensor: right %s, left %s\n", best[0], best[1]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: eval_angles_real PATH/TO/shared/data/real [--functional] [--calibration-window START:END]\n");
    return 2;
  }
  bool functional = false;
  std::optional<TimeWindow> window;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--functional") == 0) {
      functional = true;
    } else if (std::strcmp(argv[i], "--calibration-window") == 0 && i + 1 < argc) {
      TimeWindow w;
      if (std::sscanf(argv[++i], "%lf:%lf", &w.t0, &w.t1) != 2 || !(w.t1 > w.t0)) {
        std::fprintf(stderr, "eval_angles_real: --calibration-window expects START:END, got '%s'\n", argv[i]);
        return 2;
      }
      window = w;
    } else {
      std::fprintf(stderr, "eval_angles_real: unknown argument '%s'\n", argv[i]);
      return 2;
    }
  }
  try {
    for (const GaittoolboxTrial& trial : bws::bench::gaittoolbox_trials(argv[1])) evaluate(trial, functional, window);
    std::printf("target: <= 3 deg with the mean offset removed\n");
  } catch (const Error& e) {
    std::fprintf(stderr, "eval_angles_real: %s\n", e.what());
    return 1;
  }
  return 0;
}
