// compare_sessions: conditions grouped by the factor (the first `by` key)
// within strata (the other keys), one one-way ANOVA per metric. The ANOVA
// needs only each group's n, mean and SD, so it runs on analysis files as
// well as on fresh analyses; pooling conditions into a group is exact.
#include "analysis/compare.hpp"

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>

#include "analysis/json_io.hpp"
#include "core/error.hpp"

namespace bws::analysis {
namespace {

using nlohmann::json;

struct Metric {
  std::string name, unit;
  std::function<MeanSd(const Condition&, size_t paretic)> get;
};

const std::vector<Metric>& metrics() {
  static const std::vector<Metric> kMetrics = [] {
    std::vector<Metric> m;
    // Swing is 100 - stance per cycle: its test would repeat stance's.
    const std::vector<std::pair<MeanSd SideMetrics::*, std::pair<const char*, const char*>>> side = {
        {&SideMetrics::hip_rom_deg, {"hip_rom_deg", "deg"}},
        {&SideMetrics::knee_rom_deg, {"knee_rom_deg", "deg"}},
        {&SideMetrics::stance_pct_kinematics, {"stance_pct_kinematics", "%"}},
        {&SideMetrics::stance_pct_insole, {"stance_pct_insole", "%"}},
        {&SideMetrics::loading_response_pct, {"loading_response_pct", "%"}},
        {&SideMetrics::single_support_pct, {"single_support_pct", "%"}},
        {&SideMetrics::pre_swing_pct, {"pre_swing_pct", "%"}},
        {&SideMetrics::knee_velocity_midstance_degps, {"knee_velocity_midstance_degps", "deg/s"}},
        {&SideMetrics::knee_velocity_preswing_degps, {"knee_velocity_preswing_degps", "deg/s"}},
    };
    for (const auto& [field, names] : side) {
      const auto f = field;
      m.push_back({std::string(names.first) + ".paretic", names.second,
                   [f](const Condition& c, size_t p) { return c.side[p].*f; }});
      m.push_back({std::string(names.first) + ".non_paretic", names.second,
                   [f](const Condition& c, size_t p) { return c.side[1 - p].*f; }});
    }
    const std::vector<std::pair<MeanSd Condition::*, std::pair<const char*, const char*>>> whole = {
        {&Condition::stance_asymmetry_pct_kinematics, {"stance_asymmetry_pct_kinematics", "%"}},
        {&Condition::stance_asymmetry_pct_insole, {"stance_asymmetry_pct_insole", "%"}},
        {&Condition::com_peak_difference_norm, {"com_peak_difference_norm", "1"}},
        {&Condition::com_range_mm, {"com_range_mm", "mm"}},
        {&Condition::estimation_rmse_mm, {"estimation_rmse_mm", "mm"}},
    };
    for (const auto& [field, names] : whole) {
      const auto f = field;
      m.push_back({names.first, names.second, [f](const Condition& c, size_t) { return c.*f; }});
    }
    return m;
  }();
  return kMetrics;
}

const std::vector<std::string> kKeys = {"strategy", "speed", "support_ratio", "subject"};

std::string rounded(double v, const char* fmt) {
  if (!std::isfinite(v)) return "unknown";
  char b[32];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

// The replicate unit: the subject's pseudonym; a session without one (e.g.
// `bws simulate`) counts as its own subject.
std::string subject_of(const SessionAnalysis& s) { return s.subject.empty() ? s.session_id : s.subject; }

std::string level(const std::string& key, const SessionAnalysis& s, const Condition& c) {
  if (key == "strategy") return c.strategy;
  if (key == "speed") return rounded(c.speed_mps, "%.1f");           // belt speeds are set in 0.1 m/s steps
  if (key == "support_ratio") return rounded(c.support_ratio, "%.2f");
  return subject_of(s);
}

// Several MeanSd of the same quantity pooled into one, exactly: the total
// sum of squares is the within parts plus the spread of the means.
MeanSd pool(const std::vector<MeanSd>& parts) {
  MeanSd r;
  double sum = 0.0;
  for (const auto& p : parts) {
    r.n += p.n;
    sum += p.n * p.mean;
  }
  if (r.n == 0) return r;
  r.mean = sum / r.n;
  if (r.n < 2) return r;
  double ss = 0.0;
  for (const auto& p : parts) {
    if (p.n >= 2) ss += (p.n - 1) * p.sd * p.sd;
    ss += p.n * (p.mean - r.mean) * (p.mean - r.mean);
  }
  r.sd = std::sqrt(ss / (r.n - 1));
  return r;
}

MeanSd of_values(const std::vector<double>& v) {
  std::vector<MeanSd> parts;
  for (double x : v) parts.push_back({x, kNaN, 1});
  return pool(parts);
}

void anova(AnovaResult& r) {
  const int k = static_cast<int>(r.groups.size());
  int n = 0;
  double grand = 0.0;
  for (const auto& g : r.groups) {
    n += g.value.n;
    grand += g.value.n * g.value.mean;
  }
  r.df_between = std::max(k - 1, 0);
  r.df_within = std::max(n - k, 0);
  if (k < 2 || r.df_within < 1) return;
  grand /= n;
  double ssb = 0.0, ssw = 0.0;
  for (const auto& g : r.groups) {
    ssb += g.value.n * (g.value.mean - grand) * (g.value.mean - grand);
    if (g.value.n >= 2) ssw += (g.value.n - 1) * g.value.sd * g.value.sd;
  }
  if (!(ssw > 0.0)) return;  // no within-group variance: F undefined
  r.f = (ssb / r.df_between) / (ssw / r.df_within);
  const boost::math::fisher_f_distribution<double> dist(r.df_between, r.df_within);
  r.p = boost::math::cdf(boost::math::complement(dist, r.f));
}

// One metric in one stratum: values per level, per subject.
AnovaResult test(const Metric& metric, const std::map<std::string, std::map<std::string, std::vector<MeanSd>>>& data) {
  AnovaResult r;
  r.metric = metric.name;
  r.unit = metric.unit;
  bool by_subjects = !data.empty();
  for (const auto& [lvl, subjects] : data) by_subjects = by_subjects && subjects.size() >= 2;
  r.replicates = by_subjects ? "subjects" : "cycles";
  for (const auto& [lvl, subjects] : data) {
    GroupStats g;
    g.level = lvl;
    g.subjects = static_cast<int>(subjects.size());
    if (by_subjects) {
      std::vector<double> means;  // per-subject mean over all its cycles in the group
      for (const auto& [subject, parts] : subjects) means.push_back(pool(parts).mean);
      g.value = of_values(means);
    } else {
      std::vector<MeanSd> all;
      for (const auto& [subject, parts] : subjects) all.insert(all.end(), parts.begin(), parts.end());
      g.value = pool(all);
    }
    r.groups.push_back(g);
  }
  anova(r);
  return r;
}

}  // namespace

Comparison compare_sessions(std::vector<SessionAnalysis> sessions, const std::vector<std::string>& by) {
  if (sessions.empty()) throw Error("compare: no sessions to compare");
  if (by.empty()) throw Error("compare: no grouping key (strategy, speed, support_ratio, subject)");
  for (size_t i = 0; i < by.size(); ++i) {
    if (std::find(kKeys.begin(), kKeys.end(), by[i]) == kKeys.end())
      throw Error("compare: unknown grouping key '" + by[i] + "' (strategy, speed, support_ratio, subject)");
    if (std::find(by.begin(), by.begin() + static_cast<long>(i), by[i]) != by.begin() + static_cast<long>(i))
      throw Error("compare: grouping key '" + by[i] + "' given twice");
  }
  // A session given twice (the same folder, or a copy of it) is not a second
  // sample: its cycles would count twice and shrink every p value.
  std::map<std::string, std::string> seen;  // session_id -> folder
  for (const SessionAnalysis& a : sessions) {
    const auto [at, fresh] = seen.emplace(a.session_id, a.session_dir);
    if (!fresh)
      throw Error("compare: session " + a.session_id + " is given twice (" + at->second + " and " + a.session_dir +
                  "): a copy of a session is not more data");
  }
  Comparison out;
  out.by = by;
  // stratum label -> metric -> level -> subject -> the conditions' values
  std::map<std::string, std::vector<std::map<std::string, std::map<std::string, std::vector<MeanSd>>>>> strata;
  for (const auto& s : sessions) {
    const size_t paretic = s.paretic_side == "left" ? 1 : 0;  // "none": right stands in
    for (const auto& c : s.conditions) {
      std::string label;
      for (size_t i = 1; i < by.size(); ++i) label += (i > 1 ? "," : "") + by[i] + "=" + level(by[i], s, c);
      auto& per_metric = strata[label];
      per_metric.resize(metrics().size());
      const std::string lvl = level(by[0], s, c);
      for (size_t m = 0; m < metrics().size(); ++m) {
        const MeanSd v = metrics()[m].get(c, paretic);
        if (v.n > 0 && std::isfinite(v.mean)) per_metric[m][lvl][subject_of(s)].push_back(v);
      }
    }
  }
  for (const auto& [label, per_metric] : strata) {
    Stratum st;
    st.label = label;
    for (size_t m = 0; m < per_metric.size(); ++m)
      if (!per_metric[m].empty()) st.tests.push_back(test(metrics()[m], per_metric[m]));
    out.strata.push_back(st);
  }
  out.sessions = std::move(sessions);
  return out;
}

json to_json(const Comparison& c) {
  json j = {{"format", "bws-comparison/1"}, {"by", c.by}, {"sessions", json::array()}, {"strata", json::array()}};
  for (const auto& s : c.sessions) j["sessions"].push_back(to_json(s));
  for (const auto& st : c.strata) {
    json tests = json::array();
    for (const auto& t : st.tests) {
      json groups = json::array();
      for (const auto& g : t.groups)
        groups.push_back({{"level", g.level}, {"value", json_io::to_json(g.value)}, {"subjects", g.subjects}});
      tests.push_back({{"metric", t.metric}, {"unit", t.unit}, {"groups", groups}, {"f", json_io::number(t.f)},
                       {"df_between", t.df_between}, {"df_within", t.df_within}, {"p", json_io::number(t.p)},
                       {"replicates", t.replicates}});
    }
    j["strata"].push_back({{"label", st.label}, {"tests", tests}});
  }
  return j;
}

Comparison comparison_from_json(const json& j, const std::string& source) {
  const json_io::In in(source);
  in.format(j, "", "bws-comparison/1");
  Comparison c;
  const json& by = in.array(j, "", "by");
  for (size_t i = 0; i < by.size(); ++i) {
    if (!by[i].is_string()) in.fail(json_io::In::index("by", i), "expected a string");
    c.by.push_back(by[i].get<std::string>());
  }
  const json& sessions = in.array(j, "", "sessions");
  for (size_t i = 0; i < sessions.size(); ++i)
    c.sessions.push_back(json_io::session_from(in, sessions[i], json_io::In::index("sessions", i)));
  const json& strata = in.array(j, "", "strata");
  for (size_t i = 0; i < strata.size(); ++i) {
    const std::string sp = json_io::In::index("strata", i);
    Stratum st;
    st.label = in.string(strata[i], sp, "label");
    const json& tests = in.array(strata[i], sp, "tests");
    for (size_t k = 0; k < tests.size(); ++k) {
      const std::string tp = json_io::In::index(json_io::In::join(sp, "tests"), k);
      const json& t = tests[k];
      AnovaResult r;
      r.metric = in.string(t, tp, "metric");
      r.unit = in.string(t, tp, "unit");
      const json& groups = in.array(t, tp, "groups");
      for (size_t g = 0; g < groups.size(); ++g) {
        const std::string gp = json_io::In::index(json_io::In::join(tp, "groups"), g);
        r.groups.push_back({in.string(groups[g], gp, "level"), in.mean_sd(groups[g], gp, "value"),
                            in.integer(groups[g], gp, "subjects")});
      }
      r.f = in.number_in(t, tp, "f", 0.0, json_io::kInf, "an F statistic (>= 0)");
      r.df_between = in.integer(t, tp, "df_between");
      r.df_within = in.integer(t, tp, "df_within");
      r.p = in.number_in(t, tp, "p", 0.0, 1.0, "a p value in 0..1");
      r.replicates = in.string(t, tp, "replicates");
      st.tests.push_back(r);
    }
    c.strata.push_back(st);
  }
  return c;
}

}  // namespace bws::analysis
