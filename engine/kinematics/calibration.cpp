#include "kinematics/calibration.hpp"
#include "core/text.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bws::kinematics {
namespace {


Eigen::Quaterniond standing_frame(double heading) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
}

}  // namespace

Eigen::Quaterniond average_quaternion(const std::vector<Eigen::Quaterniond>& qs) {
  BWS_DEMAND(!qs.empty());
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (const auto& q : qs) M += q.coeffs() * q.coeffs().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(M);
  const Eigen::Vector4d v = es.eigenvectors().col(3);  // largest eigenvalue last
  Eigen::Quaterniond q;
  q.coeffs() = v;
  // Fix the sign to the first sample's hemisphere so results are reproducible.
  if (q.coeffs().dot(qs.front().coeffs()) < 0) q.coeffs() = -q.coeffs();
  return q.normalized();
}

double angular_rate(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double dt) {
  return angle_between(a, b) / dt;
}

namespace {

// Rows spanning kRateBaselineS at the recording's rate (at least one).
size_t baseline_rows(const std::vector<ImuFrame>& frames) {
  if (frames.size() < 2) return 1;
  const double dt = (frames.back().t_s - frames.front().t_s) / static_cast<double>(frames.size() - 1);
  return dt > 0 ? std::max<size_t>(1, static_cast<size_t>(std::lround(kRateBaselineS / dt))) : 1;
}

}  // namespace

std::optional<TimeWindow> find_still_window(const std::vector<ImuFrame>& frames, double min_duration_s,
                                            double max_rate_rad_s, const SensorSet& worn) {
  const size_t L = baseline_rows(frames);
  const std::vector<Segment> segments = worn_segments(worn);
  size_t start = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    bool still = true;
    for (Segment s : segments) {
      const int k = index(s);
      if (!frames[i].valid[k]) {
        still = false;
        break;
      }
      if (i < start + L) continue;  // need a full baseline inside the window
      const ImuFrame& a = frames[i - L];
      const double dt = frames[i].t_s - a.t_s;
      if (!a.valid[k] || dt <= 0 || angular_rate(a.q_ws[k], frames[i].q_ws[k], dt) >= max_rate_rad_s) {
        still = false;
        break;
      }
    }
    if (!still) {
      // A movement seen over [i-L, i] may have started anywhere in it; the
      // next window starts after it.
      start = i + 1;
      continue;
    }
    const double step = i > 0 ? frames[i].t_s - frames[i - 1].t_s : 0.0;
    if (i >= start + L && frames[i].t_s + step - frames[start].t_s >= min_duration_s - 1e-9)
      return TimeWindow{frames[start].t_s, frames[i].t_s + step};
  }
  return std::nullopt;
}

double heading_from_pelvis(const Eigen::Quaterniond& q_ws_pelvis, const MountingConfig& nominal) {
  const Eigen::Vector3d fwd = (q_ws_pelvis * nominal.sensor[index(Segment::Pelvis)].q_sb) * Eigen::Vector3d::UnitY();
  // Heading psi maps the world y axis onto the horizontal forward direction.
  return std::atan2(-fwd.x(), fwd.y());
}

double heading_from_walking(const std::vector<ImuFrame>& frames, const TimeWindow& standing,
                            const TimeWindow& walking, const SensorSet& worn) {
  return heading_from_walking(frames, standing, frames, walking, worn);
}

double heading_from_walking(const std::vector<ImuFrame>& standing_frames, const TimeWindow& standing,
                            const std::vector<ImuFrame>& frames, const TimeWindow& walking, const SensorSet& worn) {
  Eigen::Vector3d x_sum = Eigen::Vector3d::Zero();
  int legs = 0;
  for (Side side : kSides) {
    if (!leg_worn(worn, side)) continue;
    ++legs;
    const int th = index(thigh(side)), sh = index(shank(side));
    std::vector<Eigen::Quaterniond> stand, stand_rel;
    for (const auto& f : standing_frames)
      if (standing.contains(f.t_s) && f.valid[th] && f.valid[sh]) {
        stand.push_back(f.q_ws[th]);
        stand_rel.push_back(f.q_ws[th].conjugate() * f.q_ws[sh]);
      }
    if (stand.empty())
      throw Error("heading from walking: no valid standing sample of " + std::string(segment_name(thigh(side))) +
                  " and " + segment_name(shank(side)));
    const Eigen::Quaterniond q_stand = average_quaternion(stand);
    const Eigen::Quaterniond rel_stand = average_quaternion(stand_rel);
    // The knee is close to a hinge about the segments' x axis, so the
    // principal axis of the shank's angular velocity relative to the thigh,
    // seen in the thigh sensor's frame, is that axis. Unlike the thigh's own
    // rotation it is not tilted by circumduction or pelvis motion.
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    int n = 0;
    for (size_t i = 1; i < frames.size(); ++i) {
      const auto &a = frames[i - 1], &b = frames[i];
      if (!walking.contains(b.t_s) || !a.valid[th] || !a.valid[sh] || !b.valid[th] || !b.valid[sh] ||
          b.t_s <= a.t_s)
        continue;
      const Eigen::Quaterniond ra = a.q_ws[th].conjugate() * a.q_ws[sh];
      const Eigen::Quaterniond rb = b.q_ws[th].conjugate() * b.q_ws[sh];
      const Eigen::AngleAxisd d(rb * ra.conjugate());  // increment in the thigh sensor frame
      const Eigen::Vector3d w = d.axis() * d.angle() / (b.t_s - a.t_s);
      C += w * w.transpose();
      ++n;
    }
    if (n < 10)
      throw Error("heading from walking: too few walking samples of " + std::string(segment_name(thigh(side))));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    if (std::sqrt(es.eigenvalues()(2) / n) < 0.3)
      throw Error(formatted("heading from walking: knees barely move in [%.3f, %.3f) s", walking.t0, walking.t1));
    Eigen::Vector3d axis_s = es.eigenvectors().col(2);
    // Sign: knee flexion is rotation about -x (core/rotation.hpp), and the
    // knee is flexed on average while walking.
    double about_axis = 0;
    for (const auto& f : frames) {
      if (!walking.contains(f.t_s) || !f.valid[th] || !f.valid[sh]) continue;
      const Eigen::AngleAxisd d((f.q_ws[th].conjugate() * f.q_ws[sh]) * rel_stand.conjugate());
      about_axis += d.angle() * d.axis().dot(axis_s);
    }
    if (about_axis > 0) axis_s = -axis_s;
    x_sum += q_stand * axis_s;
  }
  x_sum.z() = 0;
  // One leg's axis is a unit vector, tilted at most by the thigh's standing
  // pitch; two that point apart cancel.
  if (x_sum.norm() < 0.5)
    throw Error(legs == 2 ? "heading from walking: left and right flexion axes disagree"
                          : "heading from walking: the knee's flexion axis is close to vertical");
  x_sum.normalize();
  // Heading psi maps the world x axis onto the subject's right.
  return std::atan2(x_sum.y(), x_sum.x());
}

Calibration calibrate_static(const std::vector<ImuFrame>& frames, const TimeWindow& window,
                             const MountingConfig& nominal, const CalibrationOptions& opt,
                             std::optional<double> heading_rad, const std::string& source, const SensorSet& worn) {
  if (window.t1 - window.t0 < opt.min_duration_s - 1e-9)
    throw Error(source + ": calibration window " + formatted("[%.3f, %.3f) s is %.3f s long", window.t0, window.t1, window.t1 - window.t0) +
                formatted(", shorter than the %.3f s required", opt.min_duration_s));
  // A window beyond the recording is the user's window or a short file, not
  // a sensor without samples: say which.
  if (frames.empty() || window.t1 <= frames.front().t_s || window.t0 > frames.back().t_s)
    throw Error(source + ": calibration window " + formatted("[%.3f, %.3f) s", window.t0, window.t1) + " lies outside the recording" +
                (frames.empty() ? std::string(" (no frames)")
                                : formatted(" (%.3f", frames.front().t_s) + formatted(" .. %.3f s)", frames.back().t_s)));
  Calibration cal;
  cal.window = window;
  const std::vector<Segment> segments = worn_segments(worn);
  std::array<Eigen::Quaterniond, kNumSegments> mean{};
  for (Segment s : segments) {
    const int k = index(s);
    std::vector<Eigen::Quaterniond> qs;
    std::vector<double> ts;
    std::vector<size_t> rows;
    for (size_t i = 0; i < frames.size(); ++i)
      if (window.contains(frames[i].t_s) && frames[i].valid[k]) rows.push_back(i);
    const size_t L = baseline_rows(frames);
    for (size_t j = 0; j < rows.size(); ++j) {
      const ImuFrame& f = frames[rows[j]];
      if (j >= L) {
        const ImuFrame& a = frames[rows[j - L]];
        if (f.t_s > a.t_s) {
          const double rate = angular_rate(a.q_ws[k], f.q_ws[k], f.t_s - a.t_s);
          if (rate > opt.max_rate_rad_s)
            throw Error(source + ": subject moved during the calibration window: sensor " + segment_name(s) +
                        formatted(" turns at %.3f rad/s at t = %.3f s (limit %.3f rad/s)", rate, f.t_s, opt.max_rate_rad_s));
        }
      }
      qs.push_back(f.q_ws[k]);
      ts.push_back(f.t_s);
    }
    if (qs.empty())
      throw Error(source + ": sensor " + segment_name(s) + formatted(" has no valid sample in the calibration window [%.3f, %.3f) s", window.t0, window.t1));
    mean[k] = average_quaternion(qs);
    for (size_t i = 0; i < qs.size(); ++i) {
      const double spread = deg(angle_between(mean[k], qs[i]));
      if (spread > opt.max_spread_deg)
        throw Error(source + ": subject moved during the calibration window: sensor " + segment_name(s) +
                    formatted(" is %.2f deg from its mean orientation at t = %.3f s (limit %.2f deg)", spread, ts[i], opt.max_spread_deg));
    }
  }
  cal.heading_rad = heading_rad ? *heading_rad : heading_from_pelvis(mean[index(Segment::Pelvis)], nominal);
  const Eigen::Quaterniond q_wh = standing_frame(cal.heading_rad);
  cal.q_sb.fill(Eigen::Quaterniond::Identity());
  for (Segment s : segments) {
    const int k = index(s);
    cal.q_sb[k] = (mean[k].conjugate() * q_wh).normalized();
    const double off = deg(angle_between(cal.q_sb[k], nominal.sensor[k].q_sb));
    if (off > opt.mounting_warn_deg)
      cal.warnings.push_back(std::string("sensor ") + segment_name(s) +
                             formatted(": measured mounting is %.1f deg from its nominal one (swapped or upside down?)", off));
  }
  return cal;
}

}  // namespace bws::kinematics
