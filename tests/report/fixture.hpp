#pragma once
// Synthetic inputs for the report tests: a two-condition session analysis
// (constant BWS and VCHA) with known values, a comparison, and a small LCM log
// with lift state, lift command, gait cycles and predictions whose values
// follow closed-form curves, so the tests know what the page must show.

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>

#include "analysis/compare.hpp"
#include "analysis/session_analysis.hpp"
#include "session/capture/log_reader.hpp"

namespace bws::test {

inline constexpr double kPi = 3.14159265358979323846;

inline analysis::MeanSd msd(double mean, double sd, int n) { return {mean, sd, n}; }

inline analysis::Curve curve(double offset, double amplitude, double sd, int n) {
  analysis::Curve c;
  c.n = n;
  for (int i = 0; i < analysis::kCurvePoints; ++i) {
    c.mean[static_cast<size_t>(i)] = offset + amplitude * std::cos(2 * kPi * i / analysis::kCurvePoints);
    c.sd[static_cast<size_t>(i)] = sd;
  }
  return c;
}

inline analysis::SideMetrics side(double scale, bool insole) {
  analysis::SideMetrics m;
  m.cycles = 20;
  m.hip_rom_deg = msd(38.25 * scale, 2.125, 20);
  m.knee_rom_deg = msd(55.5 * scale, 3.375, 20);
  m.stance_pct_kinematics = msd(60.0 + 4 * (scale - 1), 1.5, 20);
  m.swing_pct_kinematics = msd(40.0 - 4 * (scale - 1), 1.5, 20);
  if (insole) {
    m.stance_pct_insole = msd(61.25, 1.25, 20);
    m.swing_pct_insole = msd(38.75, 1.25, 20);
    m.loading_response_pct = msd(10.5, 0.75, 20);
    m.single_support_pct = msd(40.25, 1.0, 20);
    m.pre_swing_pct = msd(10.5, 0.5, 20);
  }
  m.knee_velocity_midstance_degps = msd(-35.0 * scale, 6.0, 20);
  m.knee_velocity_preswing_degps = msd(210.0 * scale, 12.5, 20);
  m.hip_flexion_deg = curve(10.0, 20.0 * scale, 2.0, 20);
  m.knee_flexion_deg = curve(30.0, -25.0 * scale, 3.0, 20);
  return m;
}

// Conditions: "constant-0.8" [10, 30] s and "vcha-0.8 <&>\"" [40, 60] s (the
// name tests escaping); the paretic side is the right one (side[0]).
inline analysis::SessionAnalysis make_analysis(const std::string& session_dir = "") {
  analysis::SessionAnalysis a;
  a.session_id = "run-test-seed1";
  a.session_dir = session_dir;
  a.subject = "SIM-HEMI-01";
  a.paretic_side = "right";
  a.lovett = "III";
  a.body_height_m = 1.7;
  a.mass_kg = 70.0;
  a.protocol = "protocols/vcha_study.lua";
  a.outcome = "completed";
  for (int k = 0; k < 2; ++k) {
    analysis::Condition c;
    c.name = k == 0 ? "constant-0.8" : "vcha-0.8 <&>\"";
    c.phase = k == 0 ? "constant-0.8" : "vcha-0.8";
    c.start_s = k == 0 ? 10.0 : 40.0;
    c.end_s = c.start_s + 20.0;
    c.strategy = k == 0 ? "constant" : "vcha";
    c.beta = k == 0 ? 0.0 : 1.0;
    c.support_ratio = 0.4;
    c.speed_mps = 0.8;
    c.side[0] = side(0.8, true);  // paretic: smaller range of motion
    c.side[1] = side(1.0, true);
    c.stance_asymmetry_pct_kinematics = msd(5.5, 1.25, 20);
    c.stance_asymmetry_pct_insole = msd(4.75, 1.0, 20);
    c.com_height_norm = curve(0.53, 0.01, 0.002, 20);
    c.com_peak_difference_norm = msd(0.0025, 0.0005, 20);
    c.com_range_mm = msd(34.0, 2.5, 20);
    c.estimation_rmse_mm = k == 0 ? msd(4.5, 1.25, 18) : msd(3.25, 0.5, 19);
    c.estimation_max_error_mm = k == 0 ? 9.75 : 7.5;
    c.predictions = k == 0 ? 18 : 19;
    a.conditions.push_back(c);
  }
  // The non-paretic knee has a gap in its mean curve: the plot must break there.
  for (int i = 40; i < 45; ++i) a.conditions[1].side[1].knee_flexion_deg.mean[static_cast<size_t>(i)] = analysis::kNaN;
  a.safety.push_back({45.5, "normal", "degrade", "imu_stale", "IMU shank_l stale for 120 ms <check>"});
  a.safety.push_back({46.0, "degrade", "normal", "recovered", "all IMUs fresh & ok"});
  a.conditions[1].safety = a.safety;
  a.issues.push_back("example issue: 3 events skipped");
  return a;
}

inline analysis::Comparison make_comparison() {
  analysis::Comparison c;
  c.by = {"strategy", "speed"};
  c.sessions.push_back(make_analysis());
  for (int s = 0; s < 2; ++s) {
    analysis::Stratum st;
    st.label = s == 0 ? "speed=0.8" : "speed=1.0";
    analysis::AnovaResult t;
    t.metric = "hip_rom_deg.paretic";
    t.unit = "deg";
    t.groups = {{"constant", msd(30.5 + s, 2.25, 3), 3}, {"vcha", msd(34.75 + s, 2.5, 3), 3}};
    t.f = 8.125;
    t.df_between = 1;
    t.df_within = 4;
    t.p = 0.04625;
    t.replicates = "subjects";
    analysis::AnovaResult u = t;
    u.metric = "com_range_mm";
    u.unit = "mm";
    u.groups = {{"constant", msd(30.0, 3.0, 3), 3}, {"vcha", msd(36.0, analysis::kNaN, 1), 1}};
    u.f = analysis::kNaN;
    u.p = analysis::kNaN;
    u.replicates = "cycles";
    st.tests = {t, u};
    c.strata.push_back(st);
  }
  return c;
}

// --- a small LCM log in the capture format (see capture/log_reader.hpp) ---

inline void put_be(std::string& out, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out += static_cast<char>((v >> (8 * i)) & 0xff);
}

template <class Msg>
void put_msg(std::string& out, int64_t& num, int64_t utime, const Msg& m) {
  std::string data(static_cast<size_t>(m.getEncodedSize()), '\0');
  m.encode(data.data(), 0, static_cast<int>(data.size()));
  const std::string channel = channel_of<Msg>::name;
  put_be(out, capture::LogReader::kSync, 4);
  put_be(out, static_cast<uint64_t>(num++), 8);
  put_be(out, static_cast<uint64_t>(utime), 8);
  put_be(out, channel.size(), 4);
  put_be(out, data.size(), 4);
  out += channel;
  out += data;
}

// Lift state and command at 200 Hz from 0 to 70 s: commanded z = 1.35 +
// 0.02 sin(2 pi t), measured 5 mm lower. Gait cycles of the left side
// (non-paretic) every 1.0 s, and from t = 40 s a prediction per cycle whose
// CoM height / H is 0.53 + 0.01 sin(2 pi i / 100) over 1.0 s.
inline double commanded_z(double t) { return 1.35 + 0.02 * std::sin(2 * kPi * t); }

inline void write_log(const std::string& path) {
  std::string out;
  int64_t num = 0;
  int cycle = 0;
  for (int64_t us = 0; us <= 70'000'000; us += 5'000) {
    const double t = static_cast<double>(us) * 1e-6;
    if (us % 1'000'000 == 0 && us > 0) {
      gait_cycle_t g{};
      g.utime = us;
      g.side = 1;
      g.index = cycle;
      g.start_s = t - 1.0;
      g.end_s = t;
      g.duration_s = 1.0;
      put_msg(out, num, us, g);
      if (t >= 40.0) {
        com_prediction_t p{};
        p.utime = us + 20'000;  // made 20 ms after the cycle closed: the start must still be end_s
        p.side = 1;
        p.cycle_index = cycle + 1;
        p.model_id = "test@sha256:0";
        p.body_height_m = 1.7;
        p.duration_s = 1.0;
        for (int i = 0; i < 100; ++i) p.height_norm[i] = 0.53 + 0.01 * std::sin(2 * kPi * i / 100.0);
        for (int i = 0; i < 99; ++i) p.dt_s[i] = 0.01;
        put_msg(out, num, p.utime, p);
      }
      ++cycle;
    }
    lift_command_t c{};
    c.utime = us;
    c.mode = lift_command_t::MODE_VCHA;
    c.position_m = commanded_z(t);
    put_msg(out, num, us, c);
    lift_state_t s{};
    s.utime = us;
    s.position_m = commanded_z(t) - 0.005;
    put_msg(out, num, us, s);
  }
  std::ofstream f(path, std::ios::binary);
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
}

}  // namespace bws::test
