#include "kinematics/functional_calibration.hpp"

#include "core/error.hpp"
#include "core/rotation.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>

namespace bws::kinematics {
namespace {

// Off-hinge components of R_knee = Exp(dt)^T * C * Exp(ds), C = R_thigh^T R_shank
// with the static calibration.
struct KneeHinge {
  Eigen::Matrix3d C;
  double w;
  template <typename T>
  bool operator()(const T* dt, const T* ds, T* r) const {
    T Rt[9], Rs[9];  // column-major
    ceres::AngleAxisToRotationMatrix(dt, Rt);
    ceres::AngleAxisToRotationMatrix(ds, Rs);
    // M = C * Rs; K = Rt^T * M. Needed entries K(2,0), K(1,0).
    T M[3];  // column 0 of C * Rs
    for (int i = 0; i < 3; ++i) M[i] = C(i, 0) * Rs[0] + C(i, 1) * Rs[1] + C(i, 2) * Rs[2];
    // K(r,0) = sum_i Rt(i,r) * M(i) ; Rt(i,r) = Rt[r*3+i]
    r[0] = w * (Rt[6] * M[0] + Rt[7] * M[1] + Rt[8] * M[2]);
    r[1] = w * (Rt[3] * M[0] + Rt[4] * M[1] + Rt[5] * M[2]);
    return true;
  }
};

struct Prior {
  double w;
  template <typename T>
  bool operator()(const T* d, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = w * d[i];
    return true;
  }
};

Eigen::Quaterniond exp_rotvec(const double* d) { return quat_from_rotvec(Eigen::Vector3d(d[0], d[1], d[2])); }

double off_hinge_rms(const std::vector<Eigen::Matrix3d>& Cs) {
  double s = 0;
  for (const auto& C : Cs) s += C(2, 0) * C(2, 0) + C(1, 0) * C(1, 0);
  return Cs.empty() ? 0.0 : deg(std::sqrt(s / (2.0 * Cs.size())));
}

}  // namespace

FunctionalCalibrationResult calibrate_functional(const std::vector<ImuFrame>& frames, const TimeWindow& walking,
                                                 const std::array<Eigen::Quaterniond, kNumSegments>& q_sb,
                                                 const FunctionalCalibrationOptions& opt, const SensorSet& worn) {
  std::vector<Side> legs;
  for (Side side : kSides)
    if (leg_worn(worn, side)) legs.push_back(side);
  std::vector<size_t> idx;
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    if (!walking.contains(f.t_s)) continue;
    bool ok = true;
    for (Side side : legs) ok = ok && f.valid[index(thigh(side))] && f.valid[index(shank(side))];
    if (ok) idx.push_back(i);
  }
  if (idx.size() < 50)
    throw Error("functional calibration: only " + std::to_string(idx.size()) +
                " walking samples with all leg sensors valid (need 50)");
  const size_t n = std::min<size_t>(idx.size(), static_cast<size_t>(std::max(opt.max_samples, 50)));

  FunctionalCalibrationResult res;
  res.q_sb = q_sb;
  res.n_samples = static_cast<int>(n);
  std::array<std::array<double, 3>, kNumSegments> delta{};
  ceres::Problem problem;
  const double w = 1.0 / (rad(opt.hinge_sd_deg) * std::sqrt(2.0 * n));
  std::array<std::vector<Eigen::Matrix3d>, 2> Cs;
  for (Side side : legs) {
    const int th = index(thigh(side)), sh = index(shank(side));
    for (size_t j = 0; j < n; ++j) {
      const ImuFrame& f = frames[idx[j * idx.size() / n]];
      const Eigen::Matrix3d C =
          ((f.q_ws[th] * q_sb[th]).conjugate() * (f.q_ws[sh] * q_sb[sh])).toRotationMatrix();
      Cs[index(side)].push_back(C);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<KneeHinge, 2, 3, 3>(new KneeHinge{C, w}), nullptr,
                               delta[th].data(), delta[sh].data());
    }
    for (int k : {th, sh})
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior, 3, 3>(new Prior{1.0 / rad(opt.prior_sd_deg)}),
                               nullptr, delta[k].data());
  }
  double before = 0;
  for (Side side : legs) before += off_hinge_rms(Cs[index(side)]) / static_cast<double>(legs.size());
  res.rms_off_hinge_before_deg = before;
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = 1;  // deterministic and polite on a shared machine
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.converged = summary.termination_type == ceres::CONVERGENCE;

  double after = 0;
  for (Side side : legs) {
    const int th = index(thigh(side)), sh = index(shank(side));
    const Eigen::Matrix3d Et = exp_rotvec(delta[th].data()).toRotationMatrix();
    const Eigen::Matrix3d Es = exp_rotvec(delta[sh].data()).toRotationMatrix();
    std::vector<Eigen::Matrix3d> corrected;
    corrected.reserve(Cs[index(side)].size());
    for (const auto& C : Cs[index(side)]) corrected.push_back(Et.transpose() * C * Es);
    after += off_hinge_rms(corrected) / static_cast<double>(legs.size());
  }
  res.rms_off_hinge_after_deg = after;
  for (int k = 0; k < kNumSegments; ++k) {
    res.q_sb[k] = (q_sb[k] * exp_rotvec(delta[k].data())).normalized();
    res.correction_deg[k] = deg(Eigen::Vector3d(delta[k][0], delta[k][1], delta[k][2]).norm());
  }
  return res;
}

}  // namespace bws::kinematics
