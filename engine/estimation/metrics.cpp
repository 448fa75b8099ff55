#include "estimation/metrics.hpp"
#include "core/text.hpp"

#include "core/error.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace bws::estimation {
namespace {


nlohmann::json summary_json(const ErrorSummary& s) {
  return {{"group", s.group},
          {"n", s.n},
          {"mean_rmse_mm", s.mean_rmse_mm},
          {"mean_rmse_pct", s.mean_rmse_pct},
          {"max_abs_mm", s.max_abs_mm}};
}

nlohmann::json comparison_obj(const PairedComparison& c, const std::string& a, const std::string& b) {
  return {{"a", a},
          {"b", b},
          {"n", c.n},
          {"a_better", c.a_better},
          {"b_better", c.b_better},
          {"ties", c.ties},
          {"frac_a_better", c.frac_a_better},
          {"mean_diff_mm", c.mean_diff_mm},
          {"sd_diff_mm", c.sd_diff_mm},
          {"t_stat", c.t_stat},
          {"sign_test_p", c.sign_test_p}};
}

// log of C(n, k), via lgamma (exact enough for p-values; n is at most ~1e5).
double log_choose(double n, double k) { return std::lgamma(n + 1) - std::lgamma(k + 1) - std::lgamma(n - k + 1); }

}  // namespace

std::vector<PairError> pair_errors(const std::vector<CyclePair>& pairs, const std::vector<Curve>& predictions,
                                   const ErrorOptions& opt) {
  if (pairs.size() != predictions.size())
    throw Error("pair_errors: " + std::to_string(predictions.size()) + " predictions for " +
                std::to_string(pairs.size()) + " pairs");
  std::vector<PairError> out;
  out.reserve(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    const CyclePair& p = pairs[i];
    const Curve& y = predictions[i];
    double mean_ref = 0, mean_pred = 0;
    for (int j = 0; j < kCyclePoints; ++j) {
      if (!std::isfinite(y[static_cast<size_t>(j)]))
        throw Error("pair_errors: pair " + std::to_string(i) + " (subject " + std::to_string(p.subject) + ", cycle " +
                    std::to_string(p.cycle) + "): prediction point " + std::to_string(j) + " is not finite");
      mean_ref += p.com_next[static_cast<size_t>(j)];
      mean_pred += y[static_cast<size_t>(j)];
    }
    mean_ref /= kCyclePoints;
    mean_pred /= kCyclePoints;
    if (!opt.remove_cycle_mean) mean_ref = mean_pred = 0;
    const double h_mm = 1000.0 * p.height_m;
    double sq = 0, mx = 0;
    std::array<double, kCycleTenths> tenth_sq{};
    const auto [lo, hi] = std::minmax_element(p.com_next.begin(), p.com_next.end());
    for (int j = 0; j < kCyclePoints; ++j) {
      const double e = ((y[static_cast<size_t>(j)] - mean_pred) - (p.com_next[static_cast<size_t>(j)] - mean_ref)) * h_mm;
      sq += e * e;
      mx = std::max(mx, std::abs(e));
      tenth_sq[static_cast<size_t>(j * kCycleTenths / kCyclePoints)] += e * e;
    }
    PairError r;
    r.sq_by_tenth_mm2 = tenth_sq;
    r.subject = p.subject;
    r.profile = p.profile;
    r.speed_mps = p.speed_mps;
    r.cycle = p.cycle;
    r.range_mm = (static_cast<double>(*hi) - *lo) * h_mm;
    if (!(r.range_mm > 0))
      throw Error("pair_errors: pair " + std::to_string(i) + " (subject " + std::to_string(p.subject) + ", cycle " +
                  std::to_string(p.cycle) + "): reference CoM range is 0, RMSE in % of range is undefined");
    r.rmse_mm = std::sqrt(sq / kCyclePoints);
    r.rmse_pct = 100.0 * r.rmse_mm / r.range_mm;
    r.max_abs_mm = mx;
    out.push_back(r);
  }
  return out;
}

ErrorSummary summarise_group(const std::vector<PairError>& e, const std::string& group) {
  if (e.empty()) throw Error("summarise: no cycles in group '" + group + "'");
  ErrorSummary s;
  s.group = group;
  s.n = e.size();
  for (const PairError& x : e) {
    s.mean_rmse_mm += x.rmse_mm;
    s.mean_rmse_pct += x.rmse_pct;
    s.max_abs_mm = std::max(s.max_abs_mm, x.max_abs_mm);
  }
  s.mean_rmse_mm /= static_cast<double>(e.size());
  s.mean_rmse_pct /= static_cast<double>(e.size());
  return s;
}

AccuracyReport summarise(const std::vector<PairError>& e) {
  AccuracyReport r;
  r.overall = summarise_group(e, "all");
  for (const PairError& x : e)
    for (size_t k = 0; k < r.rmse_by_tenth_mm.size(); ++k) r.rmse_by_tenth_mm[k] += x.sq_by_tenth_mm2[k];
  const double per_tenth = static_cast<double>(e.size()) * (kCyclePoints / kCycleTenths);
  for (double& v : r.rmse_by_tenth_mm) v = std::sqrt(v / per_tenth);
  // Speeds are grouped at 0.01 m/s: cohort speeds are exact multiples of 0.2,
  // recorded speeds are estimates and are only told apart to a cm/s.
  std::map<long, std::vector<PairError>> by_speed;
  std::map<int32_t, std::vector<PairError>> by_subject;
  std::map<int, std::vector<PairError>> by_profile;
  for (const PairError& x : e) {
    by_speed[std::lround(x.speed_mps * 100.0)].push_back(x);
    by_subject[x.subject].push_back(x);
    by_profile[static_cast<int>(x.profile)].push_back(x);
  }
  for (const auto& [k, v] : by_speed) r.per_speed.push_back(summarise_group(v, formatted("%.2f m/s", k / 100.0)));
  for (const auto& [k, v] : by_subject) r.per_subject.push_back(summarise_group(v, "subject " + std::to_string(k)));
  for (const auto& [k, v] : by_profile)
    r.per_profile.push_back(summarise_group(v, profile_name(static_cast<SubjectProfile>(k))));
  return r;
}

std::string format_report(const AccuracyReport& r, const std::string& title) {
  std::string s = title + "\n";
  char line[160];
  auto row = [&](const ErrorSummary& x) {
    std::snprintf(line, sizeof line, "  %-16s %7zu %10.3f %10.3f %10.3f\n", x.group.c_str(), x.n, x.mean_rmse_mm,
                  x.mean_rmse_pct, x.max_abs_mm);
    s += line;
  };
  auto section = [&](const char* name, const std::vector<ErrorSummary>& v) {
    std::snprintf(line, sizeof line, "  %-16s %7s %10s %10s %10s\n", name, "cycles", "RMSE mm", "RMSE %rng",
                  "max mm");
    s += line;
    for (const ErrorSummary& x : v) row(x);
  };
  section("per speed", r.per_speed);
  section("per subject", r.per_subject);
  section("per profile", r.per_profile);
  s += "  overall\n";
  row(r.overall);
  s += "  RMSE mm by tenth of the cycle:";
  for (double v : r.rmse_by_tenth_mm) {
    std::snprintf(line, sizeof line, " %.2f", v);
    s += line;
  }
  s += "\n";
  return s;
}

std::string report_json(const AccuracyReport& r) {
  nlohmann::json j;
  for (const auto& [key, v] : {std::pair{"per_speed", &r.per_speed}, std::pair{"per_subject", &r.per_subject},
                               std::pair{"per_profile", &r.per_profile}}) {
    j[key] = nlohmann::json::array();
    for (const ErrorSummary& x : *v) j[key].push_back(summary_json(x));
  }
  j["overall"] = summary_json(r.overall);
  j["rmse_by_tenth_mm"] = r.rmse_by_tenth_mm;
  return j.dump(2);
}

PairedComparison compare_paired(const std::vector<PairError>& a, const std::vector<PairError>& b) {
  if (a.size() != b.size())
    throw Error("compare_paired: " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " cycles");
  if (a.empty()) throw Error("compare_paired: no cycles");
  PairedComparison c;
  c.n = a.size();
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].subject != b[i].subject || a[i].cycle != b[i].cycle)
      throw Error("compare_paired: cycle " + std::to_string(i) + " is subject " + std::to_string(a[i].subject) +
                  " cycle " + std::to_string(a[i].cycle) + " in A but subject " + std::to_string(b[i].subject) +
                  " cycle " + std::to_string(b[i].cycle) + " in B");
    d[i] = a[i].rmse_mm - b[i].rmse_mm;
    if (std::abs(d[i]) < 1e-9)
      ++c.ties;
    else if (d[i] < 0)
      ++c.a_better;
    else
      ++c.b_better;
    c.mean_diff_mm += d[i];
  }
  const double n = static_cast<double>(c.n);
  c.mean_diff_mm /= n;
  double ss = 0;
  for (double x : d) ss += (x - c.mean_diff_mm) * (x - c.mean_diff_mm);
  c.sd_diff_mm = c.n > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  if (c.sd_diff_mm > 0)
    c.t_stat = c.mean_diff_mm / (c.sd_diff_mm / std::sqrt(n));
  else
    c.t_stat = c.mean_diff_mm == 0 ? 0.0 : std::copysign(INFINITY, c.mean_diff_mm);
  c.frac_a_better = static_cast<double>(c.a_better) / n;
  // Two-sided exact sign test: P(X <= min(a, b)) * 2 for X ~ Bin(m, 1/2), m = untied cycles.
  const size_t m = c.a_better + c.b_better;
  if (m > 0) {
    const size_t k = std::min(c.a_better, c.b_better);
    double tail = 0;
    for (size_t i = 0; i <= k; ++i)
      tail += std::exp(log_choose(static_cast<double>(m), static_cast<double>(i)) - static_cast<double>(m) * std::log(2.0));
    c.sign_test_p = std::min(1.0, 2.0 * tail);
  }
  return c;
}

std::string format_comparison(const PairedComparison& c, const std::string& name_a, const std::string& name_b) {
  char b[512];
  std::snprintf(b, sizeof b,
                "paired per cycle, %s vs %s (%zu cycles): %s better in %zu (%.1f %%), %s better in %zu, ties %zu;\n"
                "  mean RMSE difference %+.3f mm (sd %.3f), paired t = %.2f, sign test p = %.3g\n",
                name_a.c_str(), name_b.c_str(), c.n, name_a.c_str(), c.a_better, 100.0 * c.frac_a_better,
                name_b.c_str(), c.b_better, c.ties, c.mean_diff_mm, c.sd_diff_mm, c.t_stat, c.sign_test_p);
  return b;
}

std::string comparison_json(const PairedComparison& c, const std::string& name_a, const std::string& name_b) {
  return comparison_obj(c, name_a, name_b).dump(2);
}

}  // namespace bws::estimation
