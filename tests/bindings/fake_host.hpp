#pragma once
// A ScriptHost for the binding tests: records every call as a line of text
// (so two runs can be compared), and applies a small envelope like the
// session's: support ratio in [0, 0.6], beta in [0, 1], height offset in
// [-0.05, 0.05] m, belt speed in [0, 2.0] m/s; mode "vcha" is refused while
// `vcha_allowed` is false. Tests advance time and cycles by hand.

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "lua/script_host.hpp"

namespace bws::test {

class FakeHost : public lua::ScriptHost {
 public:
  std::vector<std::string> calls;  // "set_beta 0.5 -> 0.5", "mark start", ...
  std::vector<std::string> clips;  // "bws.lift.set_support_ratio 0.9 -> 0.6 (support_ratio max 0.6)"
  std::vector<std::string> logs;
  double now = 0.0;
  std::map<std::string, int> cycles{{"right", 0}, {"left", 0}};
  bool vcha_allowed = true;
  lua::LiftStatus lift_status{"constant", 0.3, 0.0, 0.0, 0.9, 240.0, "normal", ""};
  double speed = 0.0;
  std::string model = "lstm-v1";
  std::uint64_t seed = 42;

  void finish_cycle(const std::string& side) { ++cycles[side]; }

  double now_s() const override { return now; }
  lua::SessionInfo session() const override {
    return {"/tmp/session-1", "test.lua", seed, true, false};
  }
  lua::SubjectInfo subject() const override { return {"S07", 1.72, 0.89, 68.5, "right", "III"}; }
  std::vector<lua::ImuStatus> imus() const override {
    lua::ImuStatus pelvis{"pelvis", true, 100.0, 0.004, {{0, 0, 0, 1}}};
    lua::ImuStatus thigh{"thigh_r", false, 0.0, 1.5, {{0, 0, 0.7071, 0.7071}}};
    return {pelvis, thigh};
  }
  lua::JointAngles joint_angles() const override {
    lua::JointAngles a;
    a.hip_flexion_r = 21.5;
    a.knee_flexion_l = 5.0;
    a.valid = true;
    return a;
  }
  int cycles_completed(const std::string& side) const override {
    if (side == "any") return cycles.at("right") + cycles.at("left");
    return cycles.at(side);
  }
  std::string model_name() const override { return model; }
  lua::PredictionInfo prediction() const override {
    lua::PredictionInfo p;
    p.valid = true;
    p.cycle_index = 3;
    p.duration_s = 1.1;
    p.com_height_m.assign(100, 0.95);
    p.latency_ms = 2.5;
    return p;
  }
  void swap_model(const std::string& path) override {
    if (path.find("missing") != std::string::npos) throw Error(path + ": cannot open model file");
    model = path;
    calls.push_back("swap_model " + path);
  }
  lua::LiftStatus lift() const override { return lift_status; }
  lua::Granted set_lift_mode(const std::string& mode) override {
    lua::Granted g{0, 0, false, ""};
    if (mode == "vcha" && !vcha_allowed) {
      g.clipped = true;
      g.limit = "vcha needs a valid prediction";
    } else {
      lift_status.mode = mode;
    }
    calls.push_back("set_lift_mode " + mode + (g.clipped ? " refused" : ""));
    return g;
  }
  lua::Granted set_support_ratio(double r) override {
    return record("set_support_ratio", clip(r, 0.0, 0.6, "support_ratio", &lift_status.support_ratio));
  }
  lua::Granted set_beta(double beta) override {
    return record("set_beta", clip(beta, 0.0, 1.0, "beta", &lift_status.beta));
  }
  lua::Granted set_height_offset(double m) override {
    return record("set_height_offset", clip(m, -0.05, 0.05, "height_offset", &lift_status.height_offset_m));
  }
  double treadmill_speed() const override { return speed; }
  lua::Granted set_treadmill_speed(double mps, double ramp) override {
    lua::Granted g = clip(mps, 0.0, 2.0, "speed", &speed);
    calls.push_back("set_treadmill_speed " + num(mps) + " ramp " + num(ramp) + " -> " + num(g.granted));
    return g;
  }
  void phase(const std::string& name) override { calls.push_back("phase " + name); }
  void mark(const std::string& label) override { calls.push_back("mark " + label); }
  void annotate(const std::string& text) override { calls.push_back("annotate " + text); }
  void capture_start(const std::string& segment) override { calls.push_back("capture_start " + segment); }
  void capture_stop() override { calls.push_back("capture_stop"); }
  void log(const std::string& text) override {
    logs.push_back(text);
    calls.push_back("log " + text);
  }
  void report_clip(const std::string& command, const lua::Granted& g) override {
    clips.push_back(command + " " + num(g.requested) + " -> " + num(g.granted) + " (" + g.limit + ")");
  }

  static std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
  }

 private:
  static lua::Granted clip(double v, double lo, double hi, const char* what, double* state) {
    lua::Granted g;
    g.requested = v;
    g.granted = std::clamp(v, lo, hi);
    g.clipped = g.granted != v;
    if (g.clipped) g.limit = std::string(what) + (v > hi ? " max " + num(hi) : " min " + num(lo));
    *state = g.granted;
    return g;
  }
  lua::Granted record(const char* name, const lua::Granted& g) {
    calls.push_back(std::string(name) + " " + num(g.requested) + " -> " + num(g.granted));
    return g;
  }
};

}  // namespace bws::test
