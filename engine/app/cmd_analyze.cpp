// bws analyze: gait analysis per condition of a session, and across sessions
// the strategies compared by one-way ANOVA (docs/analysis.md).
//   bws analyze SESSION                    per-condition table; --out: the analysis file
//   bws analyze SESSION... [--by K1,K2]    ANOVA table; --out: the comparison file
// SESSION is a session folder or a folder of session folders (all of them, sorted).
// Exit 0 also when a log had damage: the analysis lists it under "issues"
// (printed to stderr); 1 for a missing or invalid session; 2 for usage errors.
#include "analysis/compare.hpp"
#include "analysis/session_analysis.hpp"
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bws::app {
namespace {

namespace fs = std::filesystem;
using namespace bws::analysis;

const std::vector<std::string> kValueOptions = {"by", "out", "csv"};


// A session folder, or a folder whose sub-folders are sessions (sorted).
std::vector<std::string> expand(const std::string& arg) {
  const fs::path p(arg);
  if (!fs::is_directory(p)) throw Error(arg + ": no such session folder");
  if (fs::exists(p / "manifest.json")) return {arg};
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(p))
    if (e.is_directory() && fs::exists(e.path() / "manifest.json")) out.push_back(e.path().string());
  if (out.empty()) throw Error(arg + ": not a session folder, and no session folders inside (no manifest.json)");
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> split_keys(const std::string& text) {
  std::vector<std::string> keys;
  std::stringstream ss(text);
  std::string k;
  while (std::getline(ss, k, ',')) {
    if (k != "strategy" && k != "speed" && k != "support_ratio" && k != "subject")
      throw UsageError("analyze: --by: unknown key '" + k + "' (strategy, speed, support_ratio, subject)");
    if (std::find(keys.begin(), keys.end(), k) != keys.end()) throw UsageError("analyze: --by: key '" + k + "' given twice");
    keys.push_back(k);
  }
  if (keys.empty()) throw UsageError("analyze: --by needs at least one key (strategy, speed, support_ratio, subject)");
  return keys;
}

std::string num(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string pm(const MeanSd& m, int decimals) {
  if (m.n == 0) return "-";
  return num(m.mean, decimals) + (std::isfinite(m.sd) ? "±" + num(m.sd, decimals) : "");
}

void print_session(const SessionAnalysis& a) {
  std::printf("session %s  subject %s  paretic %s  height %s m\n", a.session_id.c_str(),
              a.subject.empty() ? "-" : a.subject.c_str(), a.paretic_side.c_str(), num(a.body_height_m, 2).c_str());
  std::vector<std::vector<std::string>> rows = {
      {"condition", "strategy", "speed_mps", "hip_rom_deg_R", "hip_rom_deg_L", "knee_rom_deg_R", "knee_rom_deg_L",
       "stance_kin_pct_R", "stance_kin_pct_L", "stance_insole_pct_R", "stance_insole_pct_L", "asym_kin_pct",
       "asym_insole_pct", "com_peak_diff_norm", "rmse_mm"}};
  for (const auto& c : a.conditions) {
    const auto& r = c.side[0];
    const auto& l = c.side[1];
    rows.push_back({c.name, c.strategy, num(c.speed_mps, 2), pm(r.hip_rom_deg, 1), pm(l.hip_rom_deg, 1),
                    pm(r.knee_rom_deg, 1), pm(l.knee_rom_deg, 1), pm(r.stance_pct_kinematics, 1),
                    pm(l.stance_pct_kinematics, 1), pm(r.stance_pct_insole, 1), pm(l.stance_pct_insole, 1),
                    pm(c.stance_asymmetry_pct_kinematics, 1), pm(c.stance_asymmetry_pct_insole, 1),
                    pm(c.com_peak_difference_norm, 4), pm(c.estimation_rmse_mm, 2)});
  }
  print_table(rows);
}

void print_comparison(const Comparison& c) {
  std::string by;
  for (const auto& k : c.by) by += (by.empty() ? "" : ",") + k;
  std::printf("%zu session%s, factor %s, by %s\n", c.sessions.size(), c.sessions.size() == 1 ? "" : "s", c.by[0].c_str(),
              by.c_str());
  std::vector<std::vector<std::string>> rows = {
      {"stratum", "metric", "unit", "replicates", "groups: mean±SD (n)", "F(df1,df2)", "p"}};
  for (const auto& st : c.strata)
    for (const auto& t : st.tests) {
      std::string groups;
      for (const auto& g : t.groups)
        groups += (groups.empty() ? "" : "  ") + g.level + " " + pm(g.value, t.unit == "1" ? 5 : 3) + " (" +
                  std::to_string(g.value.n) + ")";
      const std::string f = "F(" + std::to_string(t.df_between) + "," + std::to_string(t.df_within) + ")=" + num(t.f, 3);
      char p[32] = "-";
      if (std::isfinite(t.p)) std::snprintf(p, sizeof p, "%.3g", t.p);
      rows.push_back({st.label.empty() ? "-" : st.label, t.metric, t.unit, t.replicates, groups, f, p});
    }
  print_table(rows);
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw Error(path + ": cannot write");
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// Long format, one row per condition, side and metric.
std::string session_csv(const std::vector<SessionAnalysis>& sessions) {
  std::string out = "session_id,subject,condition,strategy,speed_mps,support_ratio,beta,side,metric,mean,sd,n\n";
  for (const auto& a : sessions)
    for (const auto& c : a.conditions) {
      const std::string head = csv_cell(a.session_id) + "," + csv_cell(a.subject) + "," + csv_cell(c.name) + "," +
                               c.strategy + "," + csv_number(c.speed_mps) + "," + csv_number(c.support_ratio) + "," +
                               csv_number(c.beta) + ",";
      auto row = [&](const char* side, const char* metric, const MeanSd& m) {
        out += head + side + "," + metric + "," + csv_number(m.mean) + "," + csv_number(m.sd) + "," +
               std::to_string(m.n) + "\n";
      };
      for (int s = 0; s < 2; ++s) {
        const SideMetrics& m = c.side[static_cast<size_t>(s)];
        const char* side = s == 0 ? "right" : "left";
        row(side, "hip_rom_deg", m.hip_rom_deg);
        row(side, "knee_rom_deg", m.knee_rom_deg);
        row(side, "stance_pct_kinematics", m.stance_pct_kinematics);
        row(side, "swing_pct_kinematics", m.swing_pct_kinematics);
        row(side, "stance_pct_insole", m.stance_pct_insole);
        row(side, "swing_pct_insole", m.swing_pct_insole);
        row(side, "loading_response_pct", m.loading_response_pct);
        row(side, "single_support_pct", m.single_support_pct);
        row(side, "pre_swing_pct", m.pre_swing_pct);
        row(side, "knee_velocity_midstance_degps", m.knee_velocity_midstance_degps);
        row(side, "knee_velocity_preswing_degps", m.knee_velocity_preswing_degps);
      }
      row("", "stance_asymmetry_pct_kinematics", c.stance_asymmetry_pct_kinematics);
      row("", "stance_asymmetry_pct_insole", c.stance_asymmetry_pct_insole);
      row("", "com_peak_difference_norm", c.com_peak_difference_norm);
      row("", "com_range_mm", c.com_range_mm);
      row("", "estimation_rmse_mm", c.estimation_rmse_mm);
    }
  return out;
}

std::string comparison_csv(const Comparison& c) {
  std::string out = "stratum,metric,unit,replicates,level,mean,sd,n,subjects,f,df_between,df_within,p\n";
  for (const auto& st : c.strata)
    for (const auto& t : st.tests)
      for (const auto& g : t.groups)
        out += csv_cell(st.label) + "," + t.metric + "," + t.unit + "," + t.replicates + "," + csv_cell(g.level) + "," +
               csv_number(g.value.mean) + "," + csv_number(g.value.sd) + "," + std::to_string(g.value.n) + "," +
               std::to_string(g.subjects) + "," + csv_number(t.f) + "," + std::to_string(t.df_between) + "," +
               std::to_string(t.df_within) + "," + csv_number(t.p) + "\n";
  return out;
}

}  // namespace

int cmd_analyze(const std::vector<std::string>& argv) {
  const size_t n = count_positionals(argv, kValueOptions);
  const Args args("analyze",
                  "Gait analysis of each SESSION per condition (its capture segments): hip and knee range of\n"
                  "motion, stance/swing % per side from the kinematic gait events and the insoles, stance\n"
                  "sub-phases, asymmetry, CoM height / body height and the difference of its two peaks, knee\n"
                  "angular velocity in mid-stance and pre-swing, estimation RMSE against BWS_TRUTH.\n"
                  "One SESSION without --by: a per-condition table. Several sessions, or --by: conditions\n"
                  "grouped by the first key and stratified by the others, a one-way ANOVA per metric (replicates\n"
                  "are subjects when every group has two or more, else cycles). SESSION may be a folder of\n"
                  "session folders. Definitions: docs/analysis.md.",
                  {
                      {"by", "K1,K2", "grouping keys: strategy, speed, support_ratio, subject (first = factor)",
                       "strategy,speed with several sessions"},
                      {"out", "FILE.json", "write the analysis (one session) or the comparison as JSON", ""},
                      {"csv", "FILE.csv", "write the metrics (one session) or the ANOVA groups as CSV", ""},
                      {"no-curves", "", "leave the 100-point mean curves out of the JSON", ""},
                  },
                  std::vector<std::string>(std::max<size_t>(n, 1), "SESSION..."), argv);
  if (args.print_help_if_requested()) return 0;
  const std::vector<std::string> by = args.has("by") ? split_keys(args.str("by")) : std::vector<std::string>{};

  std::vector<std::string> dirs;
  for (size_t i = 0; i < n; ++i)
    for (auto& d : expand(args.positional(i))) dirs.push_back(d);
  AnalysisOptions options;
  options.include_curves = !args.flag("no-curves");
  std::vector<SessionAnalysis> sessions;
  for (const auto& d : dirs) {
    sessions.push_back(analyze_session(d, options));
    for (const auto& issue : sessions.back().issues) std::fprintf(stderr, "bws analyze: %s\n", issue.c_str());
  }

  if (sessions.size() == 1 && by.empty()) {
    print_session(sessions[0]);
    if (args.has("out")) write_file(args.str("out"), to_json(sessions[0]).dump(2) + "\n");
    if (args.has("csv")) write_file(args.str("csv"), session_csv(sessions));
    return 0;
  }
  const Comparison c = compare_sessions(std::move(sessions), by.empty() ? std::vector<std::string>{"strategy", "speed"} : by);
  print_comparison(c);
  if (args.has("out")) write_file(args.str("out"), to_json(c).dump(2) + "\n");
  if (args.has("csv")) write_file(args.str("csv"), comparison_csv(c));
  return 0;
}

}  // namespace bws::app
