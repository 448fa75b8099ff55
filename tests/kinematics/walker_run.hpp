#pragma once
// Runs the virtual walker through the simulated IMUs and the kinematics
// pipeline; shared by the walker-based test and the evaluation programs in
// tests/bench, so the measured pipeline is the tested one.

#include "kinematics/angles.hpp"
#include "kinematics/calibration.hpp"
#include "kinematics/functional_calibration.hpp"
#include "kinematics/segmentation.hpp"
#include "subject/imu_sim.hpp"
#include "subject/walker.hpp"

#include <cmath>
#include <vector>

namespace bws::kinematics::test {

struct WalkerRun {
  std::vector<double> t;
  std::vector<LegAngles> truth;
  std::vector<bool> walking;
  std::vector<subject::GaitEvent> events;  // true events
  std::vector<ImuFrame> frames;
  Calibration calibration;
  std::array<Eigen::Quaterniond, kNumSegments> q_sb{};  // used for angles (static or functional)
  std::vector<AngleSample> angles;
  SegmentationResult seg;
};

// The Measure noise: 0.5 deg RMS white, 5 deg fixed misalignment, 0.5 deg/min drift.
inline subject::ImuErrorModel measure_noise() {
  subject::ImuErrorModel e;
  e.white_noise_deg_rms = 0.5;
  e.misalignment_deg = 5.0;
  e.drift_deg_per_min = 0.5;
  return e;
}

inline WalkerRun run_walker(const subject::WalkerConfig& cfg, const subject::ImuErrorModel& err, uint64_t seed,
                            double walk_s, bool functional = false, const SegmenterOptions& seg = {}) {
  WalkerRun r;
  subject::VirtualWalker w(cfg, seed);
  subject::ImuSimulator imu(MountingConfig::paper_default(), err, seed ^ 0x5a5a5a5aULL);
  const long n = std::lround((cfg.stand_s + walk_s) * cfg.rate_hz);
  for (long i = 0; i < n; ++i) {
    const subject::WalkerSample& s = w.step();
    r.t.push_back(s.t_s);
    r.truth.push_back(s.angles);
    r.walking.push_back(s.walking);
    for (int k = 0; k < s.n_events; ++k) r.events.push_back(s.events[k]);
    r.frames.push_back(imu.measure(s).frame);
  }
  const TimeWindow stand{0.5, cfg.stand_s - 0.2};
  const TimeWindow walk{cfg.stand_s + 3.0, cfg.stand_s + walk_s};
  const double heading = heading_from_walking(r.frames, stand, walk);
  r.calibration = calibrate_static(r.frames, stand, MountingConfig::paper_default(), {}, heading);
  r.q_sb = r.calibration.q_sb;
  if (functional)
    r.q_sb = calibrate_functional(r.frames, {cfg.stand_s + 3.0, cfg.stand_s + std::min(walk_s, 23.0)}, r.q_sb).q_sb;
  const JointAngleEstimator est(r.q_sb);
  r.angles.resize(r.frames.size());
  for (size_t i = 0; i < r.frames.size(); ++i) est.compute(r.frames[i], r.angles[i]);
  r.seg = segment_offline(r.angles, cfg.rate_hz, seg);
  return r;
}

struct SegScore {
  int true_cycles = 0, found = 0, detected = 0, false_boundaries = 0;
  std::vector<double> hs_err_s;  // |detected HS - nearest true HS|
  // Signed detected - true, for each true event with a detected one of the
  // same kind within 0.3 s.
  std::vector<double> hs_signed_s, to_signed_s, hp_signed_s;
};

// A true hip peak counts as found when a detected one lies within +-tol_s; a
// detected peak with no true one within tol_s is a false boundary. Only true
// events after skip_s of walking are scored (the start-up stride ramps in).
inline SegScore score(const WalkerRun& r, double t_from, double tol_s = 0.05) {
  SegScore sc;
  const double t_end = r.t.back() - 1.0;  // the last second may not be confirmed yet
  for (Side side : kSides) {
    std::vector<double> tp, dp, th, dh, tt, dt;
    for (const auto& e : r.events) {
      if (e.side != side || e.t_s < t_from || e.t_s > t_end) continue;
      if (e.kind == subject::GaitEvent::Kind::HipPeak) tp.push_back(e.t_s);
      if (e.kind == subject::GaitEvent::Kind::HeelStrike) th.push_back(e.t_s);
      if (e.kind == subject::GaitEvent::Kind::ToeOff) tt.push_back(e.t_s);
    }
    for (const auto& e : r.seg.events) {
      if (e.side != side || e.t_s < t_from || e.t_s > t_end) continue;
      if (e.kind == EventKind::HipPeak) dp.push_back(e.t_s);
      if (e.kind == EventKind::HeelStrike) dh.push_back(e.t_s);
      if (e.kind == EventKind::ToeOff) dt.push_back(e.t_s);
    }
    auto nearest = [](const std::vector<double>& v, double t) {
      double b = 1e9;
      for (double x : v) b = std::min(b, std::abs(x - t));
      return b;
    };
    sc.true_cycles += static_cast<int>(tp.size());
    sc.detected += static_cast<int>(dp.size());
    for (double t : tp) sc.found += nearest(dp, t) <= tol_s;
    for (double t : dp) sc.false_boundaries += nearest(tp, t) > tol_s;
    for (double t : th) sc.hs_err_s.push_back(nearest(dh, t));
    auto signed_errors = [](const std::vector<double>& truth, const std::vector<double>& det, std::vector<double>& out) {
      for (double t : truth) {
        double b = 0.3;
        for (double x : det)
          if (std::abs(x - t) < std::abs(b)) b = x - t;
        if (std::abs(b) < 0.3) out.push_back(b);
      }
    };
    signed_errors(th, dh, sc.hs_signed_s);
    signed_errors(tt, dt, sc.to_signed_s);
    signed_errors(tp, dp, sc.hp_signed_s);
  }
  return sc;
}

}  // namespace bws::kinematics::test
