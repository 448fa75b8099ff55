// Device config loader: the reference file loads to the header's defaults, and
// every refusal names the file, the key and the value.
#include "core/device_config.hpp"
#include "core/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <unistd.h>
#include <filesystem>
#include <functional>
#include <string>

using namespace bws;
using ::testing::HasSubstr;
using nlohmann::json;

namespace {

std::string reference_path() {
  const char* src = std::getenv("BWS_SOURCE_DIR");
  return std::string(src ? src : ".") + "/hardware/devices/reference_lift.json";
}

json reference_json() {
  std::ifstream in(reference_path());
  EXPECT_TRUE(in.good()) << reference_path();
  return json::parse(in);
}

// A folder per process: ctest runs each test as its own process, in parallel.
std::string write_text(const std::string& name, const std::string& text) {
  const std::string dir = ::testing::TempDir() + "bws-device-config-" + std::to_string(::getpid()) + "/";
  std::filesystem::create_directories(dir);
  const std::string path = dir + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Loads `text` from a file called `name` and returns the error message ("" if it loaded).
std::string load_error_text(const std::string& name, const std::string& text) {
  try {
    load_device_config(write_text(name, text));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The reference file with one edit applied, loaded; returns the error message.
std::string load_error(const std::function<void(json&)>& edit) {
  json j = reference_json();
  edit(j);
  return load_error_text("edited_lift.json", j.dump(2));
}

std::string validate_error(const std::function<void(DeviceConfig&)>& edit) {
  DeviceConfig c;
  c.source = "bench.json";
  edit(c);
  try {
    validate(c);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DeviceConfig, ReferenceFileLoadsToTheHeaderDefaults) {
  const DeviceConfig c = load_device_config(reference_path());
  const DeviceConfig d;
  EXPECT_EQ(c.source, reference_path());
  EXPECT_EQ(c.name, d.name);
  EXPECT_EQ(c.lift.position_min_m, d.lift.position_min_m);
  EXPECT_EQ(c.lift.position_max_m, d.lift.position_max_m);
  EXPECT_EQ(c.lift.speed_max_mps, d.lift.speed_max_mps);
  EXPECT_EQ(c.lift.accel_max_mps2, d.lift.accel_max_mps2);
  EXPECT_EQ(c.lift.jerk_max_mps3, d.lift.jerk_max_mps3);
  EXPECT_EQ(c.lift.rated_force_n, d.lift.rated_force_n);
  EXPECT_EQ(c.lift.park_position_m, d.lift.park_position_m);
  EXPECT_EQ(c.lift.end_stop_margin_m, d.lift.end_stop_margin_m);
  EXPECT_EQ(c.harness.force_min_n, d.harness.force_min_n);
  EXPECT_EQ(c.harness.force_max_n, d.harness.force_max_n);
  EXPECT_EQ(c.harness.rest_length_m, d.harness.rest_length_m);
  EXPECT_EQ(c.harness.slack_margin_m, d.harness.slack_margin_m);
  EXPECT_EQ(c.harness.pretension_n, d.harness.pretension_n);
  EXPECT_EQ(c.treadmill.speed_max_mps, d.treadmill.speed_max_mps);
  EXPECT_EQ(c.treadmill.accel_max_mps2, d.treadmill.accel_max_mps2);
  EXPECT_EQ(c.load_cell.range_min_n, d.load_cell.range_min_n);
  EXPECT_EQ(c.load_cell.range_max_n, d.load_cell.range_max_n);
  EXPECT_EQ(c.load_cell.counts_per_n, d.load_cell.counts_per_n);
  EXPECT_EQ(c.load_cell.stuck_window_s, d.load_cell.stuck_window_s);
  EXPECT_EQ(c.load_cell.stuck_tolerance_n, d.load_cell.stuck_tolerance_n);
  EXPECT_EQ(c.watchdogs.imu_stale_s, d.watchdogs.imu_stale_s);
  EXPECT_EQ(c.watchdogs.heartbeat_timeout_s, d.watchdogs.heartbeat_timeout_s);
  EXPECT_EQ(c.watchdogs.prediction_timeout_s, d.watchdogs.prediction_timeout_s);
  EXPECT_EQ(c.watchdogs.script_timeout_s, d.watchdogs.script_timeout_s);
  EXPECT_EQ(c.watchdogs.console_timeout_s, d.watchdogs.console_timeout_s);
  EXPECT_EQ(c.watchdogs.force_stale_s, d.watchdogs.force_stale_s);
  EXPECT_EQ(c.control.rate_hz, d.control.rate_hz);
  EXPECT_EQ(c.can.interface, d.can.interface);
  EXPECT_EQ(c.can.lift_node, d.can.lift_node);
  EXPECT_EQ(c.can.treadmill_node, d.can.treadmill_node);
  EXPECT_EQ(c.can.load_cell_node, d.can.load_cell_node);
  EXPECT_EQ(c.can.imu_first_node, d.can.imu_first_node);
}

TEST(DeviceConfig, BuiltInDefaultsAreValid) { EXPECT_NO_THROW(validate(DeviceConfig{})); }

TEST(DeviceConfig, EveryKeyIsRequired) {
  const json ref = reference_json();
  int checked = 0;
  for (const auto& section : ref.items()) {
    if (!section.value().is_object()) {
      const std::string msg = load_error([&](json& j) { j.erase(section.key()); });
      EXPECT_THAT(msg, HasSubstr("edited_lift.json: missing key " + section.key()));
      ++checked;
      continue;
    }
    for (const auto& key : section.value().items()) {
      const std::string msg = load_error([&](json& j) { j[section.key()].erase(key.key()); });
      EXPECT_THAT(msg, HasSubstr("edited_lift.json: missing key " + section.key() + "." + key.key()));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1 + 8 + 5 + 2 + 5 + 6 + 1 + 5);
  EXPECT_THAT(load_error([](json& j) { j.erase("watchdogs"); }), HasSubstr("missing key watchdogs"));
}

TEST(DeviceConfig, MissingLimitNamesFileAndKey) {
  json j = reference_json();
  j["lift"].erase("jerk_max_mps3");
  EXPECT_THAT(load_error_text("reference_lift.json", j.dump()), HasSubstr("reference_lift.json: missing key lift.jerk_max_mps3"));
}

TEST(DeviceConfig, UnknownKeysAreRefused) {
  EXPECT_THAT(load_error([](json& j) {
                j["lift"]["jerk_max_mp3"] = j["lift"]["jerk_max_mps3"];
                j["lift"].erase("jerk_max_mps3");
              }),
              HasSubstr("edited_lift.json: unknown key lift.jerk_max_mp3"));
  EXPECT_THAT(load_error([](json& j) { j["watchdog"] = json::object(); }), HasSubstr("unknown key watchdog"));
  EXPECT_THAT(load_error([](json& j) { j["source"] = "x"; }), HasSubstr("unknown key source"));
}

TEST(DeviceConfig, DuplicateKeysAreRefused) {
  json j = reference_json();
  std::string text = j.dump();
  const std::string needle = "\"speed_max_mps\":0.5";
  const size_t at = text.find(needle);
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "\"speed_max_mps\":5.0,");
  EXPECT_THAT(load_error_text("dup.json", text), HasSubstr("dup.json: duplicate key lift.speed_max_mps"));
}

TEST(DeviceConfig, NonNumbersAreRefused) {
  EXPECT_THAT(load_error([](json& j) { j["lift"]["speed_max_mps"] = "0.5"; }),
              HasSubstr("edited_lift.json: lift.speed_max_mps must be a number, got string \"0.5\""));
  EXPECT_THAT(load_error([](json& j) { j["harness"]["force_max_n"] = true; }),
              HasSubstr("harness.force_max_n must be a number, got boolean true"));
  EXPECT_THAT(load_error([](json& j) { j["control"]["rate_hz"] = nullptr; }),
              HasSubstr("control.rate_hz must be a number, got null"));
  EXPECT_THAT(load_error([](json& j) { j["can"]["lift_node"] = 1.5; }),
              HasSubstr("can.lift_node must be an integer in -1000000..1000000, got number 1.5"));
  EXPECT_THAT(load_error([](json& j) { j["can"]["imu_first_node"] = uint64_t{18446744073709551615u}; }),
              HasSubstr("can.imu_first_node must be an integer in -1000000..1000000, got number 18446744073709551615"));
  EXPECT_THAT(load_error([](json& j) { j["can"]["interface"] = 0; }),
              HasSubstr("can.interface must be a string, got number 0"));
  EXPECT_THAT(load_error([](json& j) { j["lift"] = 3; }), HasSubstr("lift must be an object, got number 3"));
  EXPECT_THAT(load_error_text("list.json", "[1, 2]"), HasSubstr("list.json: a device config is a JSON object"));
}

TEST(DeviceConfig, ParseErrorsNameFileLineAndByte) {
  const std::string msg = load_error_text("broken.json", "{\n  \"name\": \"x\",\n  \"lift\": {,\n}\n");
  EXPECT_THAT(msg, HasSubstr("broken.json: JSON parse error at byte 29"));
  EXPECT_THAT(msg, HasSubstr("line 3, column 12"));
  EXPECT_THAT(load_error_text("empty.json", ""), HasSubstr("empty.json: JSON parse error at byte 1"));
}

TEST(DeviceConfig, MissingFileIsNamed) {
  try {
    load_device_config("/nonexistent/lift.json");
    FAIL() << "loaded a missing file";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/lift.json: cannot open device config"));
  }
}

TEST(DeviceConfig, InvertedLimitsAreRefusedWithBothValues) {
  EXPECT_THAT(load_error([](json& j) {
                j["lift"]["position_min_m"] = 0.6;
                j["lift"]["position_max_m"] = 0.5;
                j["lift"]["park_position_m"] = 0.55;
              }),
              HasSubstr("edited_lift.json: lift.position_max_m (0.5) must be above lift.position_min_m (0.6)"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.harness.force_max_n = 10; }),
              HasSubstr("bench.json: harness.force_max_n (10) must be above harness.force_min_n (20)"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.load_cell.range_max_n = -300; }),
              HasSubstr("load_cell.range_max_n (-300) must be above load_cell.range_min_n (-200)"));
}

TEST(DeviceConfig, NonPositiveRatesAndTimeoutsAreRefused) {
  const std::pair<std::string, std::function<void(DeviceConfig&)>> cases[] = {
      {"lift.speed_max_mps (0)", [](DeviceConfig& c) { c.lift.speed_max_mps = 0; }},
      {"lift.accel_max_mps2 (-1)", [](DeviceConfig& c) { c.lift.accel_max_mps2 = -1; }},
      {"lift.jerk_max_mps3 (0)", [](DeviceConfig& c) { c.lift.jerk_max_mps3 = 0; }},
      {"lift.rated_force_n (0)", [](DeviceConfig& c) { c.lift.rated_force_n = 0; }},
      {"treadmill.speed_max_mps (0)", [](DeviceConfig& c) { c.treadmill.speed_max_mps = 0; }},
      {"treadmill.accel_max_mps2 (-0.5)", [](DeviceConfig& c) { c.treadmill.accel_max_mps2 = -0.5; }},
      {"load_cell.counts_per_n (0)", [](DeviceConfig& c) { c.load_cell.counts_per_n = 0; }},
      {"watchdogs.imu_stale_s (0)", [](DeviceConfig& c) { c.watchdogs.imu_stale_s = 0; }},
      {"watchdogs.heartbeat_timeout_s (-0.1)", [](DeviceConfig& c) { c.watchdogs.heartbeat_timeout_s = -0.1; }},
      {"watchdogs.prediction_timeout_s (0)", [](DeviceConfig& c) { c.watchdogs.prediction_timeout_s = 0; }},
      {"watchdogs.script_timeout_s (0)", [](DeviceConfig& c) { c.watchdogs.script_timeout_s = 0; }},
      {"watchdogs.console_timeout_s (0)", [](DeviceConfig& c) { c.watchdogs.console_timeout_s = 0; }},
      {"watchdogs.force_stale_s (0)", [](DeviceConfig& c) { c.watchdogs.force_stale_s = 0; }},
      {"load_cell.stuck_window_s (0)", [](DeviceConfig& c) { c.load_cell.stuck_window_s = 0; }},
  };
  for (const auto& [expected, edit] : cases)
    EXPECT_THAT(validate_error(edit), HasSubstr("bench.json: " + expected + " must be positive")) << expected;
  // Through the file, too.
  EXPECT_THAT(load_error([](json& j) { j["lift"]["jerk_max_mps3"] = -60; }),
              HasSubstr("edited_lift.json: lift.jerk_max_mps3 (-60) must be positive"));
}

TEST(DeviceConfig, WatchdogShorterThanAControlPeriodIsRefused) {
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.watchdogs.imu_stale_s = 0.0005; }),
              HasSubstr("watchdogs.imu_stale_s (0.0005 s) must be at least one control period (0.001 s at "
                        "control.rate_hz 1000)"));
}

// A watchdog of 1e308 s passed every check and switched the watchdog off.
TEST(DeviceConfig, AWatchdogTooLongToGuardAPatientIsRefused) {
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.watchdogs.heartbeat_timeout_s = 1e308; }),
              HasSubstr("watchdogs.heartbeat_timeout_s (1e+308 s) must be at most 5 s: a watchdog that waits longer "
                        "does not guard a patient"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.load_cell.stuck_window_s = 31; }),
              HasSubstr("load_cell.stuck_window_s (31 s) must be at most 30 s"));
  EXPECT_EQ(validate_error([](DeviceConfig& c) { c.watchdogs.console_timeout_s = 5; }), "");
}

TEST(DeviceConfig, NonFiniteValuesAreRefused) {
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.lift.speed_max_mps = std::nan(""); }),
              HasSubstr("lift.speed_max_mps (nan) must be a finite number"));
  // nlohmann refuses a number that overflows a double; the file is named.
  EXPECT_THAT(load_error_text("huge.json", [] {
                std::string t = reference_json().dump();
                const std::string needle = "\"rated_force_n\":1500.0";
                t.replace(t.find(needle), needle.size(), "\"rated_force_n\":1e999");
                return t;
              }()),
              HasSubstr("huge.json: JSON error: [json.exception.out_of_range.406] number overflow parsing '1e999'"));
}

TEST(DeviceConfig, ParkPositionMustLieInsideTheRange) {
  EXPECT_THAT(load_error([](json& j) { j["lift"]["park_position_m"] = 1.7; }),
              HasSubstr("lift.park_position_m (1.7) must lie within [lift.position_min_m (0.6), lift.position_max_m (1.6)]"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.lift.park_position_m = 0.5; }),
              HasSubstr("lift.park_position_m (0.5) must lie within"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.lift.end_stop_margin_m = 0.5; }),
              HasSubstr("lift.end_stop_margin_m (0.5) leaves no travel"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.lift.position_min_m = -0.1; }),
              HasSubstr("lift.position_min_m (-0.1) must not be negative"));
}

TEST(DeviceConfig, HarnessBandMustFitLoadCellAndLift) {
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.load_cell.range_max_n = 500; }),
              HasSubstr("bench.json: harness.force_max_n (600) must not exceed load_cell.range_max_n (500)"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.load_cell.range_min_n = 30; }),
              HasSubstr("harness.force_min_n (20) must not be below load_cell.range_min_n (30)"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) {
                c.lift.rated_force_n = 600;
                c.load_cell.range_max_n = 600;
              }),
              HasSubstr("harness.force_max_n (600) must be below lift.rated_force_n (600)"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.harness.pretension_n = 10; }),
              HasSubstr("harness.pretension_n (10) must lie within [harness.force_min_n (20), harness.force_max_n (600)]"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.harness.force_min_n = -5; }),
              HasSubstr("harness.force_min_n (-5) must not be negative"));
}

TEST(DeviceConfig, ControlRateRange) {
  EXPECT_THAT(load_error([](json& j) { j["control"]["rate_hz"] = 50; }),
              HasSubstr("edited_lift.json: control.rate_hz (50) must lie within [100, 10000]"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.control.rate_hz = 20000; }),
              HasSubstr("control.rate_hz (20000) must lie within [100, 10000]"));
  EXPECT_EQ(validate_error([](DeviceConfig& c) { c.control.rate_hz = 100; }), "");
  EXPECT_EQ(validate_error([](DeviceConfig& c) { c.control.rate_hz = 10000; }), "");
}

TEST(DeviceConfig, CanNodeIdsInRangeAndDistinct) {
  EXPECT_THAT(load_error([](json& j) { j["can"]["lift_node"] = 0; }),
              HasSubstr("edited_lift.json: can.lift_node (0) must be a CANopen node id in 1..127"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.can.treadmill_node = 128; }),
              HasSubstr("can.treadmill_node (128) must be a CANopen node id in 1..127"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.can.imu_first_node = 124; }),
              HasSubstr("can.imu_first_node (124) must be a CANopen node id in 1..123 so that its five IMU nodes"));
  EXPECT_EQ(validate_error([](DeviceConfig& c) { c.can.imu_first_node = 123; }), "");
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.can.load_cell_node = 1; }),
              HasSubstr("can.load_cell_node (1) is the same node as can.lift_node"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.can.treadmill_node = 20; }),
              HasSubstr("can.treadmill_node (20) collides with the IMU nodes can.imu_first_node..+4 (16..20)"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.can.imu_first_node = 3; }),
              HasSubstr("can.load_cell_node (3) collides with the IMU nodes can.imu_first_node..+4 (3..7)"));
  EXPECT_THAT(validate_error([](DeviceConfig& c) { c.can.interface.clear(); }), HasSubstr("can.interface must not be empty"));
}

TEST(DeviceConfig, EmptyNameAndBuiltInSourceAreNamed) {
  DeviceConfig c;
  c.name.clear();
  try {
    validate(c);
    FAIL() << "validated an unnamed device";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("built-in device config: name must not be empty"));
  }
}
