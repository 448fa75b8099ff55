#pragma once
// The five IMUs of the paper (waist, both thighs, both shanks) on the virtual walker.
//
// Inputs : the nominal mounting (what the protocol sheet says), an error model
//          and a seed; per sample, a WalkerSample (true segment orientations).
// Outputs: an ImuFrame of sensor-to-world quaternions, q_ws = q_wb * q_sb_true^-1
//          corrupted as the error model says, plus per-sensor device timestamps.
// Error terms, each drawn from its own Rng stream so that switching one on does
// not change the others' draws:
//   misalignment : fixed rotation of exactly misalignment_deg about a random axis
//                  per sensor (sensor frame), composed with the nominal mounting;
//   drift        : rotation growing at drift_deg_per_min about a random world axis
//                  per sensor, from t = 0;
//   white noise  : per-sample rotation vector, isotropic, per-axis sd = value/sqrt(3),
//                  so the RMS total noise angle is white_noise_deg_rms;
//   dropout      : the sample is flagged invalid (its quaternion repeats the last
//                  delivered one so no NaN travels on);
//   duplicate    : the sensor resends its previous sample (same quaternion, same
//                  device time), still flagged valid -- detecting it is the reader's job;
//   jitter       : device timestamp = true time + N(0, timestamp_jitter_ms).

#include "core/mounting.hpp"
#include "core/rng.hpp"
#include "core/types.hpp"
#include "subject/walker.hpp"

#include <array>
#include <nlohmann/json.hpp>

namespace bws::subject {

struct ImuErrorModel {
  double white_noise_deg_rms = 0;
  double misalignment_deg = 0;
  double drift_deg_per_min = 0;
  double dropout_prob = 0;
  double duplicate_prob = 0;
  double timestamp_jitter_ms = 0;
  void validate() const;  // throws bws::Error naming the bad field and value
  // The error model of the accuracy benchmark and of the default
  // simulations and cohorts: 0.5 deg RMS noise, 5 deg misalignment, 0.5 deg/min drift.
  static ImuErrorModel measurement_default();
  nlohmann::json to_json() const;  // every field, for manifests and dataset headers
};

class ImuSimulator {
 public:
  ImuSimulator(const MountingConfig& nominal, const ImuErrorModel& err, uint64_t seed);

  struct Output {
    ImuFrame frame;
    std::array<double, kNumSegments> device_time_s{};
  };
  const Output& measure(const WalkerSample& s);  // no heap allocation

  const MountingConfig& true_mounting() const { return true_; }
  const MountingConfig& nominal_mounting() const { return nominal_; }
  const ImuErrorModel& error_model() const { return err_; }
  // World-frame unit axis of each sensor's drift.
  const Eigen::Vector3d& drift_axis(Segment s) const { return drift_axis_[index(s)]; }

 private:
  MountingConfig nominal_, true_;
  ImuErrorModel err_;
  std::array<Eigen::Vector3d, kNumSegments> drift_axis_{};
  std::array<Rng, kNumSegments> noise_rng_, event_rng_, jitter_rng_;
  bool have_previous_ = false;
  Output out_{};
};

}  // namespace bws::subject
