// The analysis file ("format": "bws-analysis/1"): keys are the C++ field
// names of session_analysis.hpp; NaN is null; a curve without cycles has
// empty arrays. Field lists are written once (the X-macros below) so that
// writer and reader cannot drift apart.
#include "analysis/json_io.hpp"
#include "analysis/session_analysis.hpp"

namespace bws::analysis {

using nlohmann::json;
using json_io::In;

#define BWS_SIDE_MEAN_SD(X)                                                                                   \
  X(hip_rom_deg) X(knee_rom_deg) X(stance_pct_kinematics) X(swing_pct_kinematics) X(stance_pct_insole)      \
  X(swing_pct_insole) X(loading_response_pct) X(single_support_pct) X(pre_swing_pct)                      \
  X(knee_velocity_midstance_degps) X(knee_velocity_preswing_degps)
#define BWS_SIDE_CURVES(X) X(hip_flexion_deg) X(knee_flexion_deg)
#define BWS_CONDITION_MEAN_SD(X) \
  X(stance_asymmetry_pct_kinematics) X(stance_asymmetry_pct_insole) X(com_peak_difference_norm) X(com_range_mm) X(estimation_rmse_mm)
// Numbers with the range a reader holds them to (json_io::In::number_in).
#define BWS_CONDITION_NUMBERS(X)                                                                              \
  X(start_s, 0.0, json_io::kInf, "a time (>= 0 s)") X(end_s, 0.0, json_io::kInf, "a time (>= 0 s)")         \
  X(beta, 0.0, 1.0, "a blend in 0..1") X(support_ratio, 0.0, 1.0, "a support ratio in 0..1")                 \
  X(speed_mps, 0.0, json_io::kInf, "a speed (>= 0)")                                                          \
  X(estimation_max_error_mm, 0.0, json_io::kInf, "an error magnitude (>= 0)")
#define BWS_CONDITION_STRINGS(X) X(name) X(phase) X(strategy)
#define BWS_SESSION_STRINGS(X) X(session_id) X(session_dir) X(subject) X(paretic_side) X(lovett) X(protocol) X(outcome)
#define BWS_SESSION_NUMBERS(X)                                                     \
  X(body_height_m, json_io::kTiniestPositive, json_io::kInf, "a positive height") \
  X(mass_kg, json_io::kTiniestPositive, json_io::kInf, "a positive mass")

namespace {

json side_json(const SideMetrics& s) {
  json j = {{"cycles", s.cycles}};
#define W(f) j[#f] = json_io::to_json(s.f);
  BWS_SIDE_MEAN_SD(W)
  BWS_SIDE_CURVES(W)
#undef W
  return j;
}

json safety_json(const std::vector<SafetyTransition>& v) {
  json a = json::array();
  for (const auto& t : v) a.push_back(json_io::to_json(t));
  return a;
}

json condition_json(const Condition& c) {
  json j;
#define W(f) j[#f] = c.f;
  BWS_CONDITION_STRINGS(W)
#undef W
#define W(f, lo, hi, what) j[#f] = json_io::number(c.f);
  BWS_CONDITION_NUMBERS(W)
#undef W
  j["side"] = json::array({side_json(c.side[0]), side_json(c.side[1])});
#define W(f) j[#f] = json_io::to_json(c.f);
  BWS_CONDITION_MEAN_SD(W)
#undef W
  j["com_height_norm"] = json_io::to_json(c.com_height_norm);
  j["predictions"] = c.predictions;
  j["safety"] = safety_json(c.safety);
  return j;
}

SideMetrics side_from(const In& in, const json& j, const std::string& p) {
  SideMetrics s;
  s.cycles = in.integer(j, p, "cycles");
#define R(f) s.f = in.mean_sd(j, p, #f);
  BWS_SIDE_MEAN_SD(R)
#undef R
#define R(f) s.f = in.curve(j, p, #f);
  BWS_SIDE_CURVES(R)
#undef R
  return s;
}

std::vector<SafetyTransition> safety_from(const In& in, const json& j, const std::string& p) {
  std::vector<SafetyTransition> out;
  const json& a = in.array(j, p, "safety");
  for (size_t i = 0; i < a.size(); ++i) out.push_back(in.safety(a[i], In::index(In::join(p, "safety"), i)));
  return out;
}

Condition condition_from(const In& in, const json& j, const std::string& p) {
  Condition c;
#define R(f) c.f = in.string(j, p, #f);
  BWS_CONDITION_STRINGS(R)
#undef R
#define R(f, lo, hi, what) c.f = in.number_in(j, p, #f, lo, hi, what);
  BWS_CONDITION_NUMBERS(R)
#undef R
  const json& sides = in.array(j, p, "side");
  if (sides.size() != 2) in.fail(In::join(p, "side"), "expected 2 sides (right, left), got " + std::to_string(sides.size()));
  for (size_t i = 0; i < 2; ++i) c.side[i] = side_from(in, sides[i], In::index(In::join(p, "side"), i));
#define R(f) c.f = in.mean_sd(j, p, #f);
  BWS_CONDITION_MEAN_SD(R)
#undef R
  c.com_height_norm = in.curve(j, p, "com_height_norm");
  c.predictions = in.integer(j, p, "predictions");
  c.safety = safety_from(in, j, p);
  return c;
}

}  // namespace

json to_json(const SessionAnalysis& a) {
  json j = {{"format", "bws-analysis/1"}};
#define W(f) j[#f] = a.f;
  BWS_SESSION_STRINGS(W)
#undef W
#define W(f, lo, hi, what) j[#f] = json_io::number(a.f);
  BWS_SESSION_NUMBERS(W)
#undef W
  j["conditions"] = json::array();
  for (const auto& c : a.conditions) j["conditions"].push_back(condition_json(c));
  j["safety"] = safety_json(a.safety);
  j["issues"] = a.issues;
  return j;
}

SessionAnalysis json_io::session_from(const In& in, const json& j, const std::string& p) {
  in.format(j, p, "bws-analysis/1");
  SessionAnalysis a;
#define R(f) a.f = in.string(j, p, #f);
  BWS_SESSION_STRINGS(R)
#undef R
#define R(f, lo, hi, what) a.f = in.number_in(j, p, #f, lo, hi, what);
  BWS_SESSION_NUMBERS(R)
#undef R
  const json& conditions = in.array(j, p, "conditions");
  for (size_t i = 0; i < conditions.size(); ++i)
    a.conditions.push_back(condition_from(in, conditions[i], In::index(In::join(p, "conditions"), i)));
  a.safety = safety_from(in, j, p);
  const json& issues = in.array(j, p, "issues");
  for (size_t i = 0; i < issues.size(); ++i) {
    if (!issues[i].is_string()) in.fail(In::index(In::join(p, "issues"), i), "expected a string");
    a.issues.push_back(issues[i].get<std::string>());
  }
  return a;
}

SessionAnalysis session_from_json(const json& j, const std::string& source) {
  return json_io::session_from(In(source), j, "");
}

}  // namespace bws::analysis
