// Stage 2 of identify(): the grey-box lift model against the encoder, the
// delay scanned and then refined (identify.hpp, lift_model.hpp).
#include "core/error.hpp"
#include "identification/identify.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

namespace bws::identification {
namespace {

using Params = std::array<double, kNumLiftParams>;

// Model position minus encoder position at every sample of one record.
struct LiftResponseCost {
  const ResponseRecord* record;
  int substeps;
  double force_at_rest_n;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* p, T* residuals) const {
    simulate_lift(*record, p, substeps, force_at_rest_n, residuals);
    for (size_t i = 0; i < record->t_s.size(); ++i) {
      residuals[i] = (residuals[i] - record->measured_position_m[i]) * inv_sigma;
    }
    return true;
  }
};

// The record starts at rest: its first 50 ms of force is the static load.
double force_at_rest(const ResponseRecord& r) {
  const size_t n0 = std::max<size_t>(1, static_cast<size_t>(std::lround(0.05 / r.dt_s())));
  double sum = 0.0;
  for (size_t i = 0; i < n0; ++i) sum += r.measured_force_n[i];
  return sum / static_cast<double>(n0);
}

struct Fit {
  Params p;
  double cost;
  bool converged;
};

Fit solve(const std::vector<ResponseRecord>& records, const IdentificationOptions& opt, Params p, bool fix_delay,
          double delay_lo, double delay_hi, int max_iterations) {
  ceres::Problem problem;
  for (const ResponseRecord& rec : records) {
    auto* cost = new ceres::AutoDiffCostFunction<LiftResponseCost, ceres::DYNAMIC, kNumLiftParams>(
        new LiftResponseCost{&rec, opt.substeps, force_at_rest(rec), 1.0 / opt.position_sigma_m},
        static_cast<int>(rec.t_s.size()));
    problem.AddResidualBlock(cost, nullptr, p.data());
  }
  const std::array<std::pair<double, double>, kNumLiftParams> bounds{{
      {delay_lo, delay_hi}, {0.5, 100.0}, {0.1, 3.0}, {0.0, 1.0}, {1e-4, 1.0}, {0.0, 100.0}, {0.0, 50.0}}};
  for (int k = 0; k < kNumLiftParams; ++k) {
    p[k] = std::clamp(p[k], bounds[k].first, bounds[k].second);
    problem.SetParameterLowerBound(p.data(), k, bounds[k].first);
    problem.SetParameterUpperBound(p.data(), k, bounds[k].second);
  }
  if (fix_delay) problem.SetManifold(p.data(), new ceres::SubsetManifold(kNumLiftParams, {kDelay}));
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return Fit{p, summary.final_cost, summary.termination_type == ceres::CONVERGENCE};
}

}  // namespace

LiftModel identify_lift(const std::vector<ResponseRecord>& records, const IdentificationOptions& opt,
                        double* rms_residual_m, bool* converged) {
  opt.validate();
  if (records.empty()) throw Error("identification: no records");
  size_t n_total = 0;
  for (const ResponseRecord& rec : records) {
    validate(rec);
    n_total += rec.t_s.size();
  }
  const LiftModel& m0 = opt.initial;
  Params start{0.0, m0.bandwidth_hz, m0.damping, m0.integral_ratio, m0.load_per_kg, m0.viscous_per_s, m0.coulomb_mps2};
  // 1-D scan over the delay; each point warm-starts from the best so far.
  Fit best{start, std::numeric_limits<double>::infinity(), false};
  const double step = opt.delay_scan_step_s;
  for (double tau = 0.0; tau <= opt.delay_scan_max_s + 1e-12; tau += step) {
    Params p = std::isfinite(best.cost) ? best.p : start;
    p[kDelay] = tau;
    const Fit f = solve(records, opt, p, true, 0.0, opt.delay_scan_max_s + step, opt.delay_scan_iterations);
    if (f.cost < best.cost) best = f;
  }
  // Refinement with the delay free within one scan step of the best point.
  const double lo = std::max(0.0, best.p[kDelay] - step), hi = best.p[kDelay] + step;
  const Fit fin = solve(records, opt, best.p, false, lo, hi, 100);
  if (rms_residual_m) *rms_residual_m = opt.position_sigma_m * std::sqrt(2.0 * fin.cost / static_cast<double>(n_total));
  if (converged) *converged = fin.converged;
  const Params& p = fin.p;
  return LiftModel{p[kDelay], p[kBandwidth], p[kDamping], p[kIntegralRatio], p[kLoadPerKg], p[kViscous], p[kCoulomb]};
}

}  // namespace bws::identification
