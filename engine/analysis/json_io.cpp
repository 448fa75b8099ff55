#include "analysis/json_io.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/strict_json.hpp"

namespace bws::analysis::json_io {

using nlohmann::json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json to_json(const MeanSd& m) { return {{"mean", number(m.mean)}, {"sd", number(m.sd)}, {"n", m.n}}; }

json to_json(const Curve& c) {
  json mean = json::array(), sd = json::array();
  if (c.n > 0)
    for (int i = 0; i < kCurvePoints; ++i) {
      mean.push_back(number(c.mean[static_cast<size_t>(i)]));
      sd.push_back(number(c.sd[static_cast<size_t>(i)]));
    }
  return {{"mean", mean}, {"sd", sd}, {"n", c.n}};
}

json to_json(const SafetyTransition& t) {
  return {{"t_s", t.t_s}, {"from", t.from}, {"to", t.to}, {"cause", t.cause}, {"text", t.text}};
}

void In::fail(const std::string& path, const std::string& message) const {
  throw Error(source_ + ": key " + path + ": " + message);
}

const json& In::member(const json& obj, const std::string& path, const char* key) const {
  if (!obj.is_object()) fail(path.empty() ? "(top level)" : path, "expected an object, got " + strict_json::value_text(obj));
  const auto it = obj.find(key);
  if (it == obj.end()) fail(join(path, key), "missing");
  return *it;
}

const json& In::object(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_object()) fail(join(path, key), "expected an object, got " + strict_json::value_text(v));
  return v;
}

const json& In::array(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_array()) fail(join(path, key), "expected an array, got " + strict_json::value_text(v));
  return v;
}

double In::number(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (v.is_null()) return kNaN;
  if (!v.is_number()) fail(join(path, key), "expected a number or null, got " + strict_json::value_text(v));
  return v.get<double>();
}

double In::number_in(const json& obj, const std::string& path, const char* key, double lo, double hi,
                     const char* what) const {
  const double v = number(obj, path, key);
  if (!std::isnan(v) && !(v >= lo && v <= hi))
    fail(join(path, key), std::string("expected ") + what + " or null, got " + strict_json::value_text(obj[key]));
  return v;
}

int In::integer(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > 1'000'000'000)
    fail(join(path, key), "expected a count (integer >= 0), got " + strict_json::value_text(v));
  return v.get<int>();
}

std::string In::string(const json& obj, const std::string& path, const char* key) const {
  const json& v = member(obj, path, key);
  if (!v.is_string()) fail(join(path, key), "expected a string, got " + strict_json::value_text(v));
  return v.get<std::string>();
}

MeanSd In::mean_sd(const json& obj, const std::string& path, const char* key) const {
  const json& v = object(obj, path, key);
  const std::string p = join(path, key);
  return {number(v, p, "mean"), number_in(v, p, "sd", 0.0, kInf, "a standard deviation (>= 0)"), integer(v, p, "n")};
}

Curve In::curve(const json& obj, const std::string& path, const char* key) const {
  const json& v = object(obj, path, key);
  const std::string p = join(path, key);
  Curve c;
  c.n = integer(v, p, "n");
  c.mean.fill(kNaN);
  c.sd.fill(kNaN);
  for (const char* part : {"mean", "sd"}) {
    const json& a = array(v, p, part);
    if (!a.empty() && a.size() != static_cast<size_t>(kCurvePoints))
      fail(join(p, part), "expected 0 or " + std::to_string(kCurvePoints) + " values, got " + std::to_string(a.size()));
    auto& out = std::string(part) == "mean" ? c.mean : c.sd;
    const bool spread = &out == &c.sd;
    for (size_t i = 0; i < a.size(); ++i) {
      if (a[i].is_null()) continue;
      if (!a[i].is_number()) fail(index(join(p, part), i), "expected a number or null, got " + strict_json::value_text(a[i]));
      out[i] = a[i].get<double>();
      if (spread && !(out[i] >= 0.0))
        fail(index(join(p, part), i), "expected a standard deviation (>= 0) or null, got " + strict_json::value_text(a[i]));
    }
  }
  return c;
}

SafetyTransition In::safety(const json& j, const std::string& path) const {
  return {number(j, path, "t_s"), string(j, path, "from"), string(j, path, "to"), string(j, path, "cause"),
          string(j, path, "text")};
}

void In::format(const json& j, const std::string& path, const char* expected) const {
  const std::string f = string(j, path, "format");
  if (f != expected) fail(join(path, "format"), "expected \"" + std::string(expected) + "\", got \"" + f + "\"");
}

}  // namespace bws::analysis::json_io
