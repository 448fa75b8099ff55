#pragma once
// Across sessions and subjects: `bws analyze SESSION... --by strategy,speed`.
//
// Inputs : SessionAnalysis of each session (session_analysis.hpp) and the
//          grouping keys (`by`: any of "strategy", "speed", "support_ratio",
//          "subject"; the first key is the factor compared, the others
//          stratify), e.g. {"strategy", "speed"}: constant BWS against VCHA
//          at each speed.
// Outputs: per stratum and per metric, the groups (level, mean, SD, n) and a
//          one-way ANOVA (F, degrees of freedom, p from the F distribution).
//          Replicates are subjects (per-subject means of the condition), as in
//          the paper; when a group has fewer than two subjects the replicates
//          are cycles instead, and `replicates` says so.
// Errors : bws::Error for an unknown key, or no sessions.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/session_analysis.hpp"

namespace bws::analysis {

struct GroupStats {
  std::string level;     // e.g. "constant", "vcha"
  MeanSd value;
  int subjects = 0;
};

struct AnovaResult {
  std::string metric;    // e.g. "hip_rom_deg.paretic"
  std::string unit;      // "deg", "%", "mm", "1"
  std::vector<GroupStats> groups;
  double f = kNaN;
  int df_between = 0, df_within = 0;
  double p = kNaN;       // NaN when not computable (one group, no within variance)
  std::string replicates;  // "subjects" or "cycles"
};

struct Stratum {
  std::string label;     // e.g. "speed=0.8"; "" when only the factor is given
  std::vector<AnovaResult> tests;
};

struct Comparison {
  std::vector<std::string> by;
  std::vector<SessionAnalysis> sessions;
  std::vector<Stratum> strata;
};

Comparison compare_sessions(std::vector<SessionAnalysis> sessions, const std::vector<std::string>& by);

nlohmann::json to_json(const Comparison& comparison);
Comparison comparison_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace bws::analysis
