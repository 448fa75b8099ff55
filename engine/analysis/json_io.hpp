#pragma once
// JSON helpers shared by the analysis and comparison files: NaN is written as
// null (JSON has no NaN) and read back as NaN; readers name the source and
// the full key path of anything missing or of the wrong type:
//   "a.json: key conditions[0].side[1].hip_rom_deg.mean: expected a number or null, got string \"x\""

#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "analysis/session_analysis.hpp"

namespace bws::analysis::json_io {

// The ranges readers hold values to: a value outside one was not written by
// bws analyze, and would be drawn (a negative SD band, a 0 m body height).
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kTiniestPositive = std::numeric_limits<double>::denorm_min();

nlohmann::json number(double v);  // null when not finite
nlohmann::json to_json(const MeanSd& m);
nlohmann::json to_json(const Curve& c);  // n = 0: empty arrays
nlohmann::json to_json(const SafetyTransition& t);

class In {
 public:
  explicit In(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const std::string& path, const std::string& message) const;
  const nlohmann::json& member(const nlohmann::json& obj, const std::string& path, const char* key) const;
  const nlohmann::json& object(const nlohmann::json& obj, const std::string& path, const char* key) const;
  const nlohmann::json& array(const nlohmann::json& obj, const std::string& path, const char* key) const;
  double number(const nlohmann::json& obj, const std::string& path, const char* key) const;  // number or null
  // A number or null that must lie in lo..hi; `what` names the range in the
  // error ("expected a standard deviation (>= 0) or null, got number -1").
  double number_in(const nlohmann::json& obj, const std::string& path, const char* key, double lo, double hi,
                   const char* what) const;
  int integer(const nlohmann::json& obj, const std::string& path, const char* key) const;
  std::string string(const nlohmann::json& obj, const std::string& path, const char* key) const;
  MeanSd mean_sd(const nlohmann::json& obj, const std::string& path, const char* key) const;
  Curve curve(const nlohmann::json& obj, const std::string& path, const char* key) const;
  SafetyTransition safety(const nlohmann::json& j, const std::string& path) const;
  // Checks j["format"] (at path) == expected.
  void format(const nlohmann::json& j, const std::string& path, const char* expected) const;
  static std::string join(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }
  static std::string index(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

 private:
  std::string source_;
};

// A SessionAnalysis object at `path` (the top level: ""), format checked
// (analysis_json.cpp; the comparison file embeds its sessions this way).
SessionAnalysis session_from(const In& in, const nlohmann::json& j, const std::string& path);

}  // namespace bws::analysis::json_io
