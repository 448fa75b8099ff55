#pragma once
// Accuracy of CoM-height predictions against the reference of each cycle pair.
//
// Inputs : the pairs (reference com_next = CoM height / body height over cycle
//          k+1) and one prediction per pair (same normalisation, 100 points).
// Outputs: per pair RMSE [mm] (error x body height), RMSE as % of that
//          cycle's reference CoM range (max - min of com_next x height) and the
//          maximum absolute error [mm]; summaries per speed, subject, profile
//          and overall (mean RMSE, mean %, max of max), the overall RMSE by
//          tenth of the cycle (the error is largest at the cycle's ends); a paired per-cycle
//          comparison of two predictors; printable tables and JSON.
// Errors : bws::Error for a size mismatch, a non-finite prediction (names the
//          pair and point) or a reference with zero range (names the pair).

#include "estimation/dataset.hpp"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace bws::estimation {

struct ErrorOptions {
  // Subtract each cycle's mean from both curves before comparing: the shape
  // error without the offset (used on real data, where the reference height
  // has an unknown constant offset from the walker's definition).
  bool remove_cycle_mean = false;
};

// Where in the cycle the error sits: the cycle cut into tenths of 10 points.
inline constexpr int kCycleTenths = 10;

struct PairError {
  int32_t subject = 0;
  SubjectProfile profile = SubjectProfile::Healthy;
  float speed_mps = 0;
  int32_t cycle = 0;
  double rmse_mm = 0, rmse_pct = 0, max_abs_mm = 0, range_mm = 0;
  std::array<double, kCycleTenths> sq_by_tenth_mm2{};  // sum of squared errors over each tenth
};

std::vector<PairError> pair_errors(const std::vector<CyclePair>& pairs, const std::vector<Curve>& predictions,
                                   const ErrorOptions& opt = {});

struct ErrorSummary {
  std::string group;  // e.g. "0.40 m/s", "subject 3", "healthy", "all"
  size_t n = 0;       // cycles
  double mean_rmse_mm = 0, mean_rmse_pct = 0, max_abs_mm = 0;
};
// Mean RMSE, mean RMSE %, max of the per-cycle max errors. Throws on an empty input.
ErrorSummary summarise_group(const std::vector<PairError>& e, const std::string& group);

struct AccuracyReport {
  std::vector<ErrorSummary> per_speed;    // ascending speed, grouped at 0.01 m/s
  std::vector<ErrorSummary> per_subject;  // ascending id
  std::vector<ErrorSummary> per_profile;  // profile enum order
  ErrorSummary overall;
  // RMSE over each tenth of the cycle (points 0-9, 10-19, ...), pooled over all cycles.
  std::array<double, kCycleTenths> rmse_by_tenth_mm{};
};
AccuracyReport summarise(const std::vector<PairError>& e);

// Fixed-width text table (one section per grouping, then the overall line).
std::string format_report(const AccuracyReport& r, const std::string& title);
std::string report_json(const AccuracyReport& r);  // JSON text, pretty-printed

// Paired per cycle on RMSE [mm]; d = rmse_A - rmse_B (negative: A better).
struct PairedComparison {
  size_t n = 0;
  size_t a_better = 0, b_better = 0, ties = 0;  // tie: |d| < 1e-9 mm
  double frac_a_better = 0;                    // a_better / n
  double mean_diff_mm = 0, sd_diff_mm = 0;
  double t_stat = 0;       // mean / (sd / sqrt n); 0 when sd = 0 and mean = 0
  double sign_test_p = 1;  // exact two-sided binomial sign test over untied cycles
};
// a and b must describe the same pairs in the same order (subject and cycle are checked).
PairedComparison compare_paired(const std::vector<PairError>& a, const std::vector<PairError>& b);
std::string format_comparison(const PairedComparison& c, const std::string& name_a, const std::string& name_b);
std::string comparison_json(const PairedComparison& c, const std::string& name_a, const std::string& name_b);

}  // namespace bws::estimation
