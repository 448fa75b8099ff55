#include "subject/imu_sim.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <cmath>
#include <sstream>

namespace bws::subject {

ImuErrorModel ImuErrorModel::measurement_default() {
  ImuErrorModel e;
  e.white_noise_deg_rms = 0.5;
  e.misalignment_deg = 5.0;
  e.drift_deg_per_min = 0.5;
  return e;
}

nlohmann::json ImuErrorModel::to_json() const {
  return {{"white_noise_deg_rms", white_noise_deg_rms}, {"misalignment_deg", misalignment_deg},
          {"drift_deg_per_min", drift_deg_per_min},     {"dropout_prob", dropout_prob},
          {"duplicate_prob", duplicate_prob},           {"timestamp_jitter_ms", timestamp_jitter_ms}};
}

namespace {

void check(const char* field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os << "ImuErrorModel." << field << " = " << v << " is outside " << lo << " .. " << hi;
    throw Error(os.str());
  }
}

Eigen::Vector3d random_unit(Rng& r) {
  // Normalised Gaussian vector: uniform on the sphere.
  for (;;) {
    const Eigen::Vector3d v(r.normal(), r.normal(), r.normal());
    const double n = v.norm();
    if (n > 1e-6) return v / n;
  }
}

std::array<Rng, kNumSegments> streams(const Rng& base, uint64_t first) {
  return {base.fork(first), base.fork(first + 1), base.fork(first + 2), base.fork(first + 3), base.fork(first + 4)};
}

}  // namespace

void ImuErrorModel::validate() const {
  check("white_noise_deg_rms", white_noise_deg_rms, 0.0, 45.0);
  check("misalignment_deg", misalignment_deg, 0.0, 180.0);
  check("drift_deg_per_min", drift_deg_per_min, 0.0, 360.0);
  check("dropout_prob", dropout_prob, 0.0, 1.0);
  check("duplicate_prob", duplicate_prob, 0.0, 1.0);
  check("timestamp_jitter_ms", timestamp_jitter_ms, 0.0, 1000.0);
}

ImuSimulator::ImuSimulator(const MountingConfig& nominal, const ImuErrorModel& err, uint64_t seed)
    : nominal_(nominal),
      true_(nominal),
      err_((err.validate(), err)),
      noise_rng_(streams(Rng(seed), 100)),
      event_rng_(streams(Rng(seed), 200)),
      jitter_rng_(streams(Rng(seed), 300)) {
  Rng mis = Rng(seed).fork(10);
  Rng drift = Rng(seed).fork(11);
  for (int i = 0; i < kNumSegments; ++i) {
    // Misalignment expressed in the sensor frame: R_SB_true = R_mis * R_SB_nominal.
    const Eigen::Vector3d axis = random_unit(mis);
    const Eigen::Quaterniond q_mis = quat_from_rotvec(rad(err_.misalignment_deg) * axis);
    true_.sensor[i].q_sb = (q_mis * nominal_.sensor[i].q_sb).normalized();
    drift_axis_[i] = random_unit(drift);
  }
}

const ImuSimulator::Output& ImuSimulator::measure(const WalkerSample& s) {
  const double noise_sd = rad(err_.white_noise_deg_rms) / std::sqrt(3.0);
  const double drift_rad_per_s = rad(err_.drift_deg_per_min) / 60.0;
  for (int i = 0; i < kNumSegments; ++i) {
    // Event draws happen every sample, whatever the probabilities, so the
    // streams stay aligned between configurations.
    const double u_drop = event_rng_[i].uniform();
    const double u_dup = event_rng_[i].uniform();
    const double jitter = jitter_rng_[i].normal() * err_.timestamp_jitter_ms * 1e-3;
    const Eigen::Vector3d n(noise_rng_[i].normal(), noise_rng_[i].normal(), noise_rng_[i].normal());

    if (have_previous_ && u_dup < err_.duplicate_prob) {
      out_.frame.valid[i] = true;  // a resent sample: same quaternion and device time
      continue;
    }
    const Eigen::Quaterniond q_true = s.q_wb[i] * true_.sensor[i].q_sb.conjugate();
    const Eigen::Quaterniond q_drift = quat_from_rotvec(drift_rad_per_s * s.t_s * drift_axis_[i]);
    const Eigen::Quaterniond q = (q_drift * q_true * quat_from_rotvec(noise_sd * n)).normalized();
    out_.device_time_s[i] = s.t_s + jitter;
    if (u_drop < err_.dropout_prob) {
      out_.frame.valid[i] = false;
      if (!have_previous_) out_.frame.q_ws[i] = q;  // nothing delivered yet: keep a finite value
      continue;
    }
    out_.frame.q_ws[i] = q;
    out_.frame.valid[i] = true;
  }
  out_.frame.t_s = s.t_s;
  have_previous_ = true;
  return out_;
}

}  // namespace bws::subject
