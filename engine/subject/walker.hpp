#pragma once
// The virtual walker: a seeded, parametric person walking on a treadmill.
//
// Inputs : WalkerConfig (speed, profile, severity, paretic side, body, variability,
//          standing window, sample rate, standing-pose offsets) and a seed.
// Outputs: one WalkerSample per step() at rate_hz: true segment orientations
//          (pelvis, thighs, shanks), true joint angles, CoM (mid-hip) height
//          above the belt derived from the stance-leg geometry, foot contact,
//          insole heel/forefoot loads, leg phases, hip-peak cycle indices and
//          gait events with exact sub-sample times.
// Model and sources: docs/walker.md. Segment orientations are composed from the
// pelvis orientation and bws::joint_rotation, so bws::joint_angles recovers the
// true angles exactly.

#include "core/rng.hpp"
#include "core/types.hpp"
#include "subject/anthropometrics.hpp"
#include "subject/gait_curves.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cstdint>

namespace bws::subject {

enum class Profile { Healthy, Hemiplegic };
enum class Lovett { III, IV };  // muscle grade of the paretic leg; III is the more impaired

// How the subject actually stands during the calibration window, relative to
// the neutral pose the standing calibration assumes (e.g. knee flexed 5 deg,
// thigh externally rotated 8 deg). Radians, anatomical signs. The offsets fade
// out over the start-up stride; walking angles do not contain them.
struct StandingPose {
  LegAngles offset{};
};

struct WalkerConfig {
  double speed_mps = 1.0;  // 0.4 .. 1.8
  Profile profile = Profile::Healthy;
  Lovett severity = Lovett::IV;
  Side paretic_side = Side::Right;
  Anthropometrics body;
  double variability = 1.0;  // scale of cycle-to-cycle variability, 0 .. 3 (0 = identical cycles)
  double stand_s = 3.0;      // quiet standing before walking starts, 0 .. 600 s
  double rate_hz = 100.0;    // 20 .. 1000 Hz
  StandingPose standing;     // default: neutral
  void validate() const;     // throws bws::Error naming the bad field and value
  // All but the body: what a session needs of the walker's settings when the
  // samples come from elsewhere (a live rig, a recording), where the body is
  // the subject's and need not fit the walker's body model.
  void validate_without_body() const;
};

struct GaitEvent {
  enum class Kind : uint8_t { HeelStrike, ToeOff, HipPeak };
  Kind kind = Kind::HeelStrike;
  Side side = Side::Right;
  double t_s = 0.0;  // exact (sub-sample) time
  int cycle = -1;    // that side's hip-peak cycle index after the event
};
const char* event_kind_name(GaitEvent::Kind k);  // "heel_strike", "toe_off", "hip_peak"

struct WalkerSample {
  double t_s = 0.0;
  std::array<Eigen::Quaterniond, kNumSegments> q_wb{};  // segment-to-world, index(Segment)
  LegAngles angles{};                                   // true joint angles
  double com_height_m = 0.0;                            // mid-hip height above the belt
  std::array<bool, 2> contact{};                        // foot on belt, index(Side)
  std::array<double, 2> heel_load_n{}, forefoot_load_n{};
  std::array<double, 2> phase{};        // 0..1 since that side's heel strike (0 while standing)
  std::array<int, 2> cycle{{-1, -1}};   // hip-peak cycle index, -1 before the first peak
  std::array<double, 2> foot_pitch_rad{};  // foot pitch to the belt, toe up positive (solved in stance)
  std::array<double, 2> load_share{};      // fraction of body load on each foot
  std::array<double, 2> leg_height_m{};    // mid-hip height each leg's chain gives; CoM = sum share * this
  std::array<double, 2> clearance_m{};     // swing foot: lowest point of the foot above the belt (0 in contact)
  std::array<GaitEvent, 8> events{};       // events in (t - dt, t]
  int n_events = 0;
  bool walking = false;  // false during the standing window
};

class VirtualWalker {
 public:
  VirtualWalker(const WalkerConfig& cfg, uint64_t seed);

  // A new belt speed (0.4 .. 1.8 m/s; throws bws::Error otherwise): strides
  // drawn from now on (two ahead of the current one) have that speed's
  // cadence, stance and joint ranges, blended in C1 like stride variability.
  void set_speed(double speed_mps);

  // Advances one sample; the first call returns t = 0. No heap allocation.
  const WalkerSample& step();

  const WalkerConfig& config() const { return cfg_; }
  const BodyGeometry& body() const { return body_; }
  double leg_length_m() const { return body_.leg_length_m; }
  double thigh_length_m() const { return body_.thigh_m; }
  double shank_length_m() const { return body_.shank_m; }
  double ankle_height_m() const { return body_.ankle_height_m; }
  double hip_width_m() const { return body_.hip_width_m; }
  // Nominal (variability-free) gait parameters at the configured speed and profile.
  double nominal_stride_time_s() const { return stride_time_s_; }
  double nominal_cadence_steps_per_min() const { return 120.0 / stride_time_s_; }
  double nominal_stride_length_m() const { return cfg_.speed_mps * stride_time_s_; }
  double nominal_stance_fraction(Side s) const { return stance_[index(s)]; }

 private:
  // Per-stride random draws, blended smoothly from one stride to the next.
  struct StrideDraw {
    double period_s = 1.0;
    std::array<double, 2> hip_scale{{1, 1}}, knee_scale{{1, 1}};
    std::array<double, 2> hip_offset{}, knee_offset{}, stance_delta{};  // rad, rad, phase
    // The speed's gait (set_gait_for_speed) when the stride was drawn, so a
    // speed change blends in over a stride like any other draw.
    std::array<double, 2> stance{}, hip_rom{{1, 1}}, knee_rom{{1, 1}};
  };
  // Everything the model says at one gait position (strides since walking began).
  struct Pose {
    std::array<Eigen::Quaterniond, kNumSegments> q_wb;
    LegAngles angles;
    std::array<double, 2> phase, stance, psi, pitch, chain_h, share, heel_frac;
    std::array<double, 2> flat_h;   // each leg's chain with the foot flat on the belt
    std::array<double, 2> bound_h;  // lowest mid-hip height that keeps that foot out of the belt
    std::array<double, 2> clearance;
    std::array<bool, 2> contact;
    double alpha;  // start-up ramp, 0 standing .. 1 walking
    double envelope;  // smooth maximum of bound_h
    double com_h;
  };

  void set_gait_for_speed(double v);  // cadence, stance and ranges of the strides drawn from now on
  void draw_stride(int64_t k);
  const StrideDraw& stride(int64_t k) const { return strides_[static_cast<size_t>(k & 3)]; }
  StrideDraw blended(double Phi) const;
  void evaluate(double Phi, Pose& out) const;
  void evaluate_pose(double Phi, Pose& out) const;  // everything but the CoM and the stance-foot pitch
  double hip_flexion_at(Side s, double Phi) const;
  double leg_phase(int side, double Phi) const;
  double period_at(double Phi) const;
  double advance(double Phi, double t0, double t1) const;  // Phi after walking from t0 to t1
  void find_events(double Phi0, double Phi1, double t0, const std::array<bool, 2>& c0, const std::array<bool, 2>& c1);
  void push_event(GaitEvent::Kind k, Side s, double t);

  WalkerConfig cfg_;
  BodyGeometry body_;
  const NormativeCurves& curves_;
  Rng var_rng_;
  double dt_;
  double stride_time_s_;
  std::array<double, 2> stance_{}, hip_rom_{}, knee_rom_{}, knee_delay_{}, circumduction_{}, hike_{};
  std::array<double, 2> phase0_{};
  double sd_period_ = 0, sd_amp_ = 0, sd_offset_ = 0, sd_stance_ = 0;
  std::array<StrideDraw, 4> strides_{};
  int64_t drawn_upto_ = -1;

  int64_t n_ = 0;     // index of the sample step() returns next
  double Phi_prev_ = 0.0, Phi_now_ = 0.0, Phi_next_ = 0.0;
  std::array<int, 2> cycle_{{-1, -1}};
  Pose prev_{}, now_{}, next_{};
  WalkerSample out_{};
};

}  // namespace bws::subject
