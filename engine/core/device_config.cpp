// Device config loader and validator (format: docs/device-config.md).
//
// Strict on purpose: every key is required, unknown and duplicate keys are
// refused, and only JSON numbers count as numbers. A limit that silently fell
// back to a default because of a typo would be a limit nobody chose.
#include "core/device_config.hpp"
#include "core/input_file.hpp"

#include "core/error.hpp"
#include "core/strict_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace bws {
namespace {

using nlohmann::json;

// ---- the one list of keys -----------------------------------------------------
// Each key is named by the member it fills (the macros stringify the member),
// so the file format and the struct cannot drift apart.
struct NumberKey {
  const char* section;
  const char* key;
  double& (*ref)(DeviceConfig&);
  double (*get)(const DeviceConfig&);
};
struct IntegerKey {
  const char* section;
  const char* key;
  int& (*ref)(DeviceConfig&);
};
struct StringKey {
  const char* section;  // nullptr: top level
  const char* key;
  std::string& (*ref)(DeviceConfig&);
};

#define BWS_NUMBER_KEY(sec, field)                                                       \
  NumberKey {                                                                            \
    #sec, #field, [](DeviceConfig& c) -> double& { return c.sec.field; },                \
        [](const DeviceConfig& c) { return c.sec.field; }                                \
  }
#define BWS_INTEGER_KEY(sec, field) \
  IntegerKey { #sec, #field, [](DeviceConfig& c) -> int& { return c.sec.field; } }

const NumberKey kNumberKeys[] = {
    BWS_NUMBER_KEY(lift, position_min_m),       BWS_NUMBER_KEY(lift, position_max_m),
    BWS_NUMBER_KEY(lift, speed_max_mps),        BWS_NUMBER_KEY(lift, accel_max_mps2),
    BWS_NUMBER_KEY(lift, jerk_max_mps3),        BWS_NUMBER_KEY(lift, rated_force_n),
    BWS_NUMBER_KEY(lift, park_position_m),      BWS_NUMBER_KEY(lift, end_stop_margin_m),
    BWS_NUMBER_KEY(harness, force_min_n),       BWS_NUMBER_KEY(harness, force_max_n),
    BWS_NUMBER_KEY(harness, rest_length_m),     BWS_NUMBER_KEY(harness, slack_margin_m),
    BWS_NUMBER_KEY(harness, pretension_n),      BWS_NUMBER_KEY(treadmill, speed_max_mps),
    BWS_NUMBER_KEY(treadmill, accel_max_mps2),  BWS_NUMBER_KEY(load_cell, range_min_n),
    BWS_NUMBER_KEY(load_cell, range_max_n),     BWS_NUMBER_KEY(load_cell, counts_per_n),
    BWS_NUMBER_KEY(load_cell, stuck_window_s),  BWS_NUMBER_KEY(load_cell, stuck_tolerance_n),
    BWS_NUMBER_KEY(watchdogs, imu_stale_s),     BWS_NUMBER_KEY(watchdogs, heartbeat_timeout_s),
    BWS_NUMBER_KEY(watchdogs, prediction_timeout_s), BWS_NUMBER_KEY(watchdogs, script_timeout_s),
    BWS_NUMBER_KEY(watchdogs, console_timeout_s),    BWS_NUMBER_KEY(watchdogs, force_stale_s),
    BWS_NUMBER_KEY(control, rate_hz),
};
const IntegerKey kIntegerKeys[] = {
    BWS_INTEGER_KEY(can, lift_node),
    BWS_INTEGER_KEY(can, treadmill_node),
    BWS_INTEGER_KEY(can, load_cell_node),
    BWS_INTEGER_KEY(can, imu_first_node),
};
const StringKey kStringKeys[] = {
    {nullptr, "name", [](DeviceConfig& c) -> std::string& { return c.name; }},
    {"can", "interface", [](DeviceConfig& c) -> std::string& { return c.can.interface; }},
};
#undef BWS_NUMBER_KEY
#undef BWS_INTEGER_KEY

constexpr double kMaxWatchdogS = 5.0;      // watchdogs.*
constexpr double kMaxStuckWindowS = 30.0;  // load_cell.stuck_window_s: a detection window, longer
const char* const kSections[] = {"lift", "harness", "treadmill", "load_cell", "watchdogs", "control", "can"};

std::string dotted(const char* section, const char* key) {
  return section ? std::string(section) + "." + key : std::string(key);
}

bool same(const char* a, const char* b) {
  if (a == nullptr || b == nullptr) return a == b;
  return std::string(a) == b;
}

// The keys a section (nullptr = top level) may hold, in file order.
std::vector<std::string> allowed_keys(const char* section) {
  std::vector<std::string> keys;
  if (section == nullptr)
    for (const char* s : kSections) keys.emplace_back(s);
  for (const auto& k : kStringKeys)
    if (same(k.section, section)) keys.emplace_back(k.key);
  for (const auto& k : kNumberKeys)
    if (same(k.section, section)) keys.emplace_back(k.key);
  for (const auto& k : kIntegerKeys)
    if (same(k.section, section)) keys.emplace_back(k.key);
  return keys;
}

using strict_json::number_text;
std::string json_text(const json& v) { return strict_json::value_text(v); }

// ---- parsing ------------------------------------------------------------------

json parse_file(const std::string& path) {
  require_regular_file(path, path + ": device config");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open device config");
  std::ostringstream text;
  text << in.rdbuf();
  return strict_json::parse(text.str(), path);
}

void check_keys(const std::string& file, const json& object, const char* section) {
  const std::vector<std::string> allowed = allowed_keys(section);
  for (const auto& item : object.items()) {
    bool known = false;
    for (const auto& k : allowed) known = known || k == item.key();
    if (!known) throw Error(file + ": unknown key " + dotted(section, item.key().c_str()));
  }
  for (const auto& k : allowed)
    if (!object.contains(k)) throw Error(file + ": missing key " + dotted(section, k.c_str()));
}

const json& member(const json& root, const char* section, const char* key) {
  return section ? root.at(section).at(key) : root.at(key);
}

// ---- validation ---------------------------------------------------------------

class Checker {
 public:
  explicit Checker(const DeviceConfig& c) : c_(c), file_(c.source.empty() ? "built-in device config" : c.source) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": " + what); }

  void positive(const char* key, double v) const {
    if (!(v > 0)) fail(std::string(key) + " (" + number_text(v) + ") must be positive");
  }
  void non_negative(const char* key, double v) const {
    if (!(v >= 0)) fail(std::string(key) + " (" + number_text(v) + ") must not be negative");
  }
  void above(const char* hi_key, double hi, const char* lo_key, double lo) const {
    if (!(hi > lo))
      fail(std::string(hi_key) + " (" + number_text(hi) + ") must be above " + lo_key + " (" + number_text(lo) + ")");
  }
  void not_above(const char* key, double v, const char* limit_key, double limit) const {
    if (!(v <= limit))
      fail(std::string(key) + " (" + number_text(v) + ") must not exceed " + limit_key + " (" + number_text(limit) + ")");
  }
  void not_below(const char* key, double v, const char* limit_key, double limit) const {
    if (!(v >= limit))
      fail(std::string(key) + " (" + number_text(v) + ") must not be below " + limit_key + " (" + number_text(limit) + ")");
  }
  void within(const char* key, double v, const char* lo_key, double lo, const char* hi_key, double hi) const {
    if (!(v >= lo && v <= hi))
      fail(std::string(key) + " (" + number_text(v) + ") must lie within [" + lo_key + " (" + number_text(lo) + "), " +
           hi_key + " (" + number_text(hi) + ")]");
  }
  // A watchdog shorter than one control period could never be met; one
  // longer than `max_s` no longer guards a patient in the harness (1e308 s
  // passed every check and switched the watchdog off).
  void timeout(const char* key, double v, double max_s = kMaxWatchdogS) const {
    positive(key, v);
    const double period = 1.0 / c_.control.rate_hz;
    if (v < period)
      fail(std::string(key) + " (" + number_text(v) + " s) must be at least one control period (" + number_text(period) +
           " s at control.rate_hz " + number_text(c_.control.rate_hz) + ")");
    if (v > max_s)
      fail(std::string(key) + " (" + number_text(v) + " s) must be at most " + number_text(max_s) +
           " s: a watchdog that waits longer does not guard a patient");
  }
  void node(const char* key, int id, int hi = 127) const {
    if (id < 1 || id > hi) {
      std::string why = std::string(key) + " (" + std::to_string(id) + ") must be a CANopen node id in 1.." + std::to_string(hi);
      if (hi != 127) why += " so that its five IMU nodes stay within 1..127";
      fail(why);
    }
  }

 private:
  const DeviceConfig& c_;
  std::string file_;
};

}  // namespace

void validate(const DeviceConfig& c) {
  const Checker check(c);
  if (c.name.empty()) check.fail("name must not be empty");
  for (const auto& k : kNumberKeys) {
    const double v = k.get(c);
    if (!std::isfinite(v)) check.fail(dotted(k.section, k.key) + " (" + number_text(v) + ") must be a finite number");
  }

  const LiftLimits& l = c.lift;
  check.non_negative("lift.position_min_m", l.position_min_m);
  check.above("lift.position_max_m", l.position_max_m, "lift.position_min_m", l.position_min_m);
  check.positive("lift.speed_max_mps", l.speed_max_mps);
  check.positive("lift.accel_max_mps2", l.accel_max_mps2);
  check.positive("lift.jerk_max_mps3", l.jerk_max_mps3);
  check.positive("lift.rated_force_n", l.rated_force_n);
  check.non_negative("lift.end_stop_margin_m", l.end_stop_margin_m);
  if (!(2 * l.end_stop_margin_m < l.position_max_m - l.position_min_m))
    check.fail("lift.end_stop_margin_m (" + number_text(l.end_stop_margin_m) + ") leaves no travel between " +
               "lift.position_min_m (" + number_text(l.position_min_m) + ") and lift.position_max_m (" +
               number_text(l.position_max_m) + ")");
  check.within("lift.park_position_m", l.park_position_m, "lift.position_min_m", l.position_min_m,
               "lift.position_max_m", l.position_max_m);

  const LoadCellConfig& lc = c.load_cell;
  check.above("load_cell.range_max_n", lc.range_max_n, "load_cell.range_min_n", lc.range_min_n);
  check.positive("load_cell.counts_per_n", lc.counts_per_n);
  check.non_negative("load_cell.stuck_tolerance_n", lc.stuck_tolerance_n);

  const HarnessConfig& h = c.harness;
  check.non_negative("harness.force_min_n", h.force_min_n);
  check.above("harness.force_max_n", h.force_max_n, "harness.force_min_n", h.force_min_n);
  check.not_below("harness.force_min_n", h.force_min_n, "load_cell.range_min_n", lc.range_min_n);
  check.not_above("harness.force_max_n", h.force_max_n, "load_cell.range_max_n", lc.range_max_n);
  if (!(h.force_max_n < l.rated_force_n))
    check.fail("harness.force_max_n (" + number_text(h.force_max_n) + ") must be below lift.rated_force_n (" +
               number_text(l.rated_force_n) + ")");
  check.positive("harness.rest_length_m", h.rest_length_m);
  check.non_negative("harness.slack_margin_m", h.slack_margin_m);
  check.within("harness.pretension_n", h.pretension_n, "harness.force_min_n", h.force_min_n, "harness.force_max_n",
               h.force_max_n);

  check.positive("treadmill.speed_max_mps", c.treadmill.speed_max_mps);
  check.positive("treadmill.accel_max_mps2", c.treadmill.accel_max_mps2);

  if (!(c.control.rate_hz >= 100 && c.control.rate_hz <= 10000))
    check.fail("control.rate_hz (" + number_text(c.control.rate_hz) + ") must lie within [100, 10000]");

  const WatchdogConfig& w = c.watchdogs;
  check.timeout("watchdogs.imu_stale_s", w.imu_stale_s);
  check.timeout("watchdogs.heartbeat_timeout_s", w.heartbeat_timeout_s);
  check.timeout("watchdogs.prediction_timeout_s", w.prediction_timeout_s);
  check.timeout("watchdogs.script_timeout_s", w.script_timeout_s);
  check.timeout("watchdogs.console_timeout_s", w.console_timeout_s);
  check.timeout("watchdogs.force_stale_s", w.force_stale_s);
  check.timeout("load_cell.stuck_window_s", lc.stuck_window_s, kMaxStuckWindowS);

  const CanConfig& can = c.can;
  if (can.interface.empty()) check.fail("can.interface must not be empty");
  check.node("can.lift_node", can.lift_node);
  check.node("can.treadmill_node", can.treadmill_node);
  check.node("can.load_cell_node", can.load_cell_node);
  check.node("can.imu_first_node", can.imu_first_node, 127 - 4);
  const std::pair<const char*, int> single[] = {
      {"can.lift_node", can.lift_node}, {"can.treadmill_node", can.treadmill_node}, {"can.load_cell_node", can.load_cell_node}};
  for (size_t i = 0; i < 3; ++i) {
    for (size_t j = i + 1; j < 3; ++j)
      if (single[i].second == single[j].second)
        check.fail(std::string(single[j].first) + " (" + std::to_string(single[j].second) + ") is the same node as " +
                   single[i].first);
    const int id = single[i].second;
    if (id >= can.imu_first_node && id <= can.imu_first_node + 4)
      check.fail(std::string(single[i].first) + " (" + std::to_string(id) + ") collides with the IMU nodes " +
                 "can.imu_first_node..+4 (" + std::to_string(can.imu_first_node) + ".." +
                 std::to_string(can.imu_first_node + 4) + ")");
  }
}

DeviceConfig load_device_config(const std::string& path) {
  const json root = parse_file(path);
  if (!root.is_object()) throw Error(path + ": a device config is a JSON object, got " + json_text(root));
  check_keys(path, root, nullptr);
  for (const char* s : kSections) {
    const json& sec = root.at(s);
    if (!sec.is_object()) throw Error(path + ": " + s + " must be an object, got " + json_text(sec));
    check_keys(path, sec, s);
  }

  DeviceConfig c;
  c.source = path;
  for (const auto& k : kStringKeys) {
    const json& v = member(root, k.section, k.key);
    if (!v.is_string()) throw Error(path + ": " + dotted(k.section, k.key) + " must be a string, got " + json_text(v));
    k.ref(c) = v.get<std::string>();
  }
  for (const auto& k : kNumberKeys) {
    const json& v = member(root, k.section, k.key);
    if (!v.is_number()) throw Error(path + ": " + dotted(k.section, k.key) + " must be a number, got " + json_text(v));
    k.ref(c) = v.get<double>();
  }
  for (const auto& k : kIntegerKeys) {
    const json& v = member(root, k.section, k.key);
    // Range-checked before narrowing, so a huge id is reported as written, not wrapped.
    const bool fits = v.is_number_unsigned()  ? v.get<uint64_t>() <= 1'000'000
                      : v.is_number_integer() ? v.get<int64_t>() >= -1'000'000 && v.get<int64_t>() <= 1'000'000
                                              : false;
    if (!fits) throw Error(path + ": " + dotted(k.section, k.key) + " must be an integer in -1000000..1000000, got " + json_text(v));
    k.ref(c) = static_cast<int>(v.get<int64_t>());
  }
  validate(c);
  return c;
}

}  // namespace bws
