// Stage 1 of identify(): the harness spring-damper from force against the
// rope's stretch and stretch rate (identify.hpp).
#include "core/error.hpp"
#include "identification/identify.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <sstream>

namespace bws::identification {
namespace {

// One taut sample: F = k * stretch + c * rate + f0.
struct HarnessResidual {
  double stretch_m, rate_mps, force_n, inv_sigma;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = (T(force_n) - (p[0] * stretch_m + p[1] * rate_mps + p[2])) * inv_sigma;
    return true;
  }
};

}  // namespace

HarnessModel identify_harness(const std::vector<ResponseRecord>& records, const IdentificationOptions& opt,
                              double* rms_residual_n, int* samples, bool* converged) {
  opt.validate();
  if (records.empty()) throw Error("identification: no records");
  double p[3] = {5000.0, 100.0, 0.0};
  ceres::Problem problem;
  ceres::LossFunction* loss = opt.huber_n > 0.0 ? new ceres::HuberLoss(opt.huber_n) : nullptr;
  ceres::Problem::Options po;
  int n_used = 0;
  for (const ResponseRecord& rec : records) {
    validate(rec);
    const double dt = rec.dt_s();
    const bool has_pelvis = !rec.pelvis_height_m.empty();
    for (size_t i = 1; i + 1 < rec.t_s.size(); ++i) {
      if (rec.measured_force_n[i] < opt.taut_force_n) continue;
      const double zp = has_pelvis ? rec.pelvis_height_m[i] : 0.0;
      const double zp_rate = has_pelvis ? (rec.pelvis_height_m[i + 1] - rec.pelvis_height_m[i - 1]) / (2.0 * dt) : 0.0;
      const double z_rate = (rec.measured_position_m[i + 1] - rec.measured_position_m[i - 1]) / (2.0 * dt);
      const HarnessResidual res{rec.measured_position_m[i] - zp - opt.rest_length_m, z_rate - zp_rate,
                                rec.measured_force_n[i], 1.0 / opt.force_sigma_n};
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HarnessResidual, 1, 3>(new HarnessResidual(res)), loss,
                               p);
      ++n_used;
    }
  }
  if (n_used < static_cast<int>(kMinRecordSamples)) {
    std::ostringstream os;
    os << "identification: only " << n_used << " taut harness samples (force >= " << opt.taut_force_n
       << " N), need at least " << kMinRecordSamples;
    throw Error(os.str());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 50;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (rms_residual_n) *rms_residual_n = opt.force_sigma_n * std::sqrt(2.0 * summary.final_cost / n_used);
  if (samples) *samples = n_used;
  if (converged) *converged = summary.termination_type == ceres::CONVERGENCE;
  return HarnessModel{p[0], p[1], p[2]};
}

}  // namespace bws::identification
