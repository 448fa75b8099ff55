#include "kinematics/mounting_file.hpp"
#include "core/strict_json.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace bws::kinematics {

MountingConfig parse_mounting_json(const std::string& text, const std::string& source) {
  nlohmann::json j;
  strict_json::require_shallow(text, source);
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(source + ": not valid JSON at byte " + std::to_string(e.byte) + " (" + e.what() + ")");
  }
  if (!j.is_object()) throw Error(source + ": expected a JSON object naming the five sensors");
  MountingConfig m;
  for (int k = 0; k < kNumSegments; ++k) {
    const char* name = segment_name(static_cast<Segment>(k));
    const auto it = j.find(name);
    if (it == j.end()) throw Error(source + ": sensor '" + name + "' is missing");
    if (!it->is_string()) throw Error(source + ": sensor '" + name + "' must be a string such as \"+z,-y,+x\"");
    try {
      m.sensor[k] = parse_mounting(it->get<std::string>());
    } catch (const Error& e) {
      throw Error(source + ": sensor '" + name + "': " + e.what());
    }
  }
  for (const auto& item : j.items()) {
    bool known = false;
    for (int k = 0; k < kNumSegments; ++k) known = known || item.key() == segment_name(static_cast<Segment>(k));
    if (!known) throw Error(source + ": unknown sensor '" + item.key() + "' (expected pelvis, thigh_r, shank_r, thigh_l, shank_l)");
  }
  return m;
}

MountingConfig read_mounting_file(const std::string& path) {
  require_regular_file(path, path + ": mounting file");
  std::ifstream f(path);
  if (!f) throw Error(path + ": cannot open mounting file");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_mounting_json(ss.str(), path);
}

std::string mounting_json(const MountingConfig& m) {
  nlohmann::ordered_json j;
  for (int k = 0; k < kNumSegments; ++k) j[segment_name(static_cast<Segment>(k))] = format_mounting(m.sensor[k]);
  return j.dump(2) + "\n";
}

}  // namespace bws::kinematics
