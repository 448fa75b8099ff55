#pragma once
// What a protocol script may see and ask of a session (DESIGN.md §7). The Lua
// bindings (bindings/lua) call only this interface; the session that runs the
// script implements it (the simulated session for `bws run --sim` and
// `bws check`, a fake in the binding tests). Every request goes through the
// session's safety envelope: the host answers with what was granted, and the
// bindings report a clipped request on BWS_SAFETY / to `bws check`.
//
// Threading: called only from the script thread, between control ticks; the
// host copies what it needs. No call blocks.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace bws::lua {

// The outcome of one request that passes through the envelope.
struct Granted {
  double requested = 0.0;
  double granted = 0.0;   // == requested unless clipped
  bool clipped = false;
  std::string limit;      // which limit clipped it, e.g. "support_ratio max 0.6 (device config)"
};

struct SubjectInfo {
  std::string pseudonym;
  double height_m = 0.0, leg_length_m = 0.0, mass_kg = 0.0;
  std::string paretic_side;  // "right", "left" or "none"
  std::string lovett;        // "III", "IV", ... or "" for a healthy subject
};

struct SessionInfo {
  std::string session_dir;
  std::string protocol;       // the protocol file's name
  uint64_t seed = 0;
  bool simulated = true;
  bool clinic = false;
};

struct ImuStatus {
  std::string segment;        // "pelvis", "thigh_r", ...
  bool healthy = false;       // fresh samples within the configured staleness
  double rate_hz = 0.0;       // measured over the last second
  double age_s = 0.0;         // since the last sample
  std::array<double, 4> quaternion_xyzw{{0, 0, 0, 1}};  // latest sample
};

struct JointAngles {          // latest, degrees, anatomical signs
  double hip_flexion_r = 0, hip_flexion_l = 0, knee_flexion_r = 0, knee_flexion_l = 0;
  double hip_abduction_r = 0, hip_abduction_l = 0, hip_rotation_r = 0, hip_rotation_l = 0;
  bool valid = false;
};

// One finished gait cycle, as handed to the protocol's cycle callbacks.
struct CycleEvent {
  int index = 0;              // that side's cycle index
  std::string side;           // "right" / "left"
  bool paretic = false;
  double start_s = 0, end_s = 0, duration_s = 0;
  double stance_pct = 0, swing_pct = 0;
  double hip_rom_deg = 0, knee_rom_deg = 0;
  double speed_mps = 0;
  // Symmetry index between the two sides' latest cycles (0 = symmetric), in %:
  // 100 * |a - b| / (0.5 (a + b)) of stance %; NaN until both sides have one.
  double stance_symmetry_pct = 0;
};

struct PredictionInfo {
  bool valid = false;
  int cycle_index = -1;
  double duration_s = 0;
  std::vector<double> com_height_m;  // 100 points
  double latency_ms = 0;
};

struct LiftStatus {
  std::string mode;           // "constant", "vcha", "blend", "hold", "idle", ...
  double support_ratio = 0, beta = 0, height_offset_m = 0;
  double position_m = 0, force_n = 0;
  std::string safety_state;   // "normal", "degrade", "hold", "stop"
  std::string safety_cause;
};

// The controller gains a session lets a script or the console tune live
// (bws.lift.gains / bws.lift.set_gains; the allowed ranges are the host's and
// are listed in docs/console.md). NaN in a request = leave unchanged.
struct GainsInfo {
  bool available = false;                 // false: this session has no lift
  double admittance_bandwidth_rad_s = 0;  // w_n of the admittance (M = k / w_n^2, D = 2 zeta k / w_n)
  double admittance_damping_ratio = 0;    // zeta
  double tracking_gain_per_s = 0;         // K_t
  double beta_rate_per_s = 0;             // max |d beta / dt|
  double ratio_rate_per_s = 0;            // max |d r / dt|
  double prediction_feedforward = 0;      // gamma: 0 = classic constant BWS, 1 = moves with the predicted CoM
};

// A CoM model file read and checked ahead of its swap; what it holds is the
// session's (session::StagedModel).
struct PreparedModel {
  virtual ~PreparedModel() = default;
};

class ScriptHost {
 public:
  virtual ~ScriptHost() = default;

  // Clock and session.
  virtual double now_s() const = 0;             // session clock
  virtual SessionInfo session() const = 0;
  virtual SubjectInfo subject() const = 0;

  // Sensing.
  virtual std::vector<ImuStatus> imus() const = 0;
  virtual JointAngles joint_angles() const = 0;
  virtual int cycles_completed(const std::string& side) const = 0;  // "right", "left", "any"

  // Estimator.
  virtual std::string model_name() const = 0;
  virtual PredictionInfo prediction() const = 0;
  // Swaps the CoM model at the next cycle boundary; throws bws::Error naming the file.
  virtual void swap_model(const std::string& path) = 0;
  // The cheap half of a swap whose file was read elsewhere: a script on its
  // own thread reads, checks and unpacks the model there (GatedHost), outside
  // the session gate, and only this hand-over waits for the session. A host
  // that takes no prepared model (the default) swaps by path.
  virtual void swap_prepared_model(const std::string& path, std::unique_ptr<PreparedModel> prepared) {
    (void)prepared;
    swap_model(path);
  }

  // Lift (through the envelope).
  virtual LiftStatus lift() const = 0;
  virtual Granted set_lift_mode(const std::string& mode) = 0;  // "constant", "vcha", "blend"
  virtual Granted set_support_ratio(double r) = 0;
  virtual Granted set_beta(double beta) = 0;
  virtual Granted set_height_offset(double m) = 0;
  // Live gain tuning. A host without it (the default) has no gains to tune:
  // every request is refused (clipped, with the reason in limit).
  virtual GainsInfo gains() const { return {}; }
  virtual Granted set_gains(const GainsInfo& request) {
    (void)request;
    Granted g;
    g.clipped = true;
    g.limit = "this session has no tunable gains";
    return g;
  }

  // Treadmill (through the envelope). ramp 0 = the device's limit.
  virtual double treadmill_speed() const = 0;
  virtual Granted set_treadmill_speed(double mps, double ramp_mps2) = 0;

  // Capture and protocol structure (BWS_PROTOCOL).
  virtual void phase(const std::string& name) = 0;
  virtual void mark(const std::string& label) = 0;
  virtual void annotate(const std::string& text) = 0;
  virtual void capture_start(const std::string& segment) = 0;
  virtual void capture_stop() = 0;
  virtual void log(const std::string& text) = 0;
  // A clipped or refused request (also reported on BWS_SAFETY by the host).
  virtual void report_clip(const std::string& command, const Granted& g) = 0;
};

}  // namespace bws::lua
