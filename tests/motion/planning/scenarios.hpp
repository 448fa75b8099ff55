#pragma once
// The four kinds of planned lift move on the reference device, with pelvis
// paths from the virtual walker (standing, then walking at 1 m/s). Shared by
// the planning tests and the planning benchmark.

#include "core/device_config.hpp"
#include "motion/planning/lift_planner.hpp"
#include "subject/walker.hpp"

#include <string>
#include <vector>

namespace bws::planning::test {

// The walker's mid-hip height over [t0, t1] as a pelvis path (100 Hz samples).
inline PelvisPath walker_pelvis(double t0_s, double t1_s, uint64_t seed = 7, double height_m = 1.70) {
  subject::WalkerConfig cfg;
  cfg.body.height_m = height_m;
  cfg.stand_s = 3.0;
  subject::VirtualWalker walker(cfg, seed);
  std::vector<PelvisSample> samples;
  for (;;) {
    const subject::WalkerSample& s = walker.step();
    if (s.t_s > t1_s + 0.02) break;
    if (s.t_s >= t0_s - 0.02) samples.push_back({s.t_s, s.com_height_m});
  }
  return PelvisPath(std::move(samples));
}

struct Scenario {
  std::string name;
  MoveRequest request;
};

// Attachment height that stretches the harness by `stretch` over the pelvis at t.
inline double attach(const DeviceConfig& c, const PelvisPath& p, double t, double stretch) {
  return p.height_at(t) + c.harness.rest_length_m + stretch;
}

// For the built-in reference device (DeviceConfig{}); computed once per process.
// Harness stretches, at the plant model's harness stiffness of 8 kN/m
// (docs/plant.md): pretension 40 N = 5 mm, 20 % / 40 % of a 70 kg body weight
// = 17 / 34 mm, the force band's 600 N top = 75 mm (the over-lift zone).
constexpr double kPretension = 0.005, kSupport20 = 0.017, kSupport40 = 0.034, kOverLift = 0.075;

inline std::vector<Scenario> make_four_moves(const DeviceConfig& c) {
  std::vector<Scenario> out;
  {  // Parked -> tracking: the patient stands, attached at pretension where the lift
     // was parked; the lift goes to the first tracking set-point (40 % BW), which is
     // already moving.
    MoveRequest r;
    r.kind = MoveKind::ParkedToTracking;
    r.pelvis = walker_pelvis(0.5, 2.9);
    r.start = {0.5, attach(c, r.pelvis, 0.5, kPretension), 0.0, 0.0};
    r.goal = {0.0, attach(c, r.pelvis, 0.5, kSupport40), 0.02, 0.0};
    r.max_stretch_m = kOverLift;
    out.push_back({"parked_to_tracking", r});
  }
  {  // Phase change while walking (the pelvis moves +-2 cm each step): 20 % -> 40 % BW.
    MoveRequest r;
    r.kind = MoveKind::PhaseChange;
    r.pelvis = walker_pelvis(6.0, 8.5);
    r.start = {6.0, attach(c, r.pelvis, 6.0, kSupport20), 0.0, 0.0};
    r.goal = {0.0, attach(c, r.pelvis, 6.0, kSupport40), 0.0, 0.0};
    r.max_stretch_m = kOverLift;
    out.push_back({"phase_change", r});
  }
  {  // Back to rest: the treadmill has stopped, the patient stands; from the
     // walking band (40 % BW, still moving down) to pretension, 3 mm above the slack limit.
    MoveRequest r;
    r.kind = MoveKind::ToRest;
    r.pelvis = walker_pelvis(0.5, 2.9);
    r.start = {0.5, attach(c, r.pelvis, 0.5, kSupport40), -0.05, 0.0};
    r.goal = {0.0, attach(c, r.pelvis, 0.5, kPretension), 0.0, 0.0};
    r.max_stretch_m = kOverLift;
    out.push_back({"to_rest", r});
  }
  {  // Recovery after a hold: the lift stopped while the patient kept walking; back
     // to tracking (40 % BW), which is moving down.
    MoveRequest r;
    r.kind = MoveKind::RecoveryAfterHold;
    r.pelvis = walker_pelvis(10.0, 12.5);
    r.start = {10.0, attach(c, r.pelvis, 10.0, 0.025), 0.0, 0.0};
    r.goal = {0.0, attach(c, r.pelvis, 10.0, kSupport40), -0.05, 0.0};
    r.max_stretch_m = kOverLift;
    out.push_back({"recovery_after_hold", r});
  }
  return out;
}

inline const std::vector<Scenario>& four_moves() {
  static const std::vector<Scenario> moves = make_four_moves(DeviceConfig{});
  return moves;
}

}  // namespace bws::planning::test
