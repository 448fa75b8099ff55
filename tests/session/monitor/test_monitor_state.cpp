// bws monitor's state keeping (engine/session/monitor): known messages in,
// the operator's text and the JSON out. Receive times are given explicitly, so
// every rate and age here is exact arithmetic, not wall time.
#include "session/monitor/monitor_state.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace bws::monitor {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using json = nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

safety_state_t safety(int64_t utime, int8_t from, int8_t to, int32_t cause, const std::string& text) {
  safety_state_t m{};
  m.utime = utime;
  m.previous_state = from;
  m.state = to;
  m.cause = cause;
  m.text = text;
  m.force_min_n = 50;
  m.force_max_n = 600;
  return m;
}

imu_sample_t imu(int8_t sensor, int32_t status, int64_t utime = 0) {
  imu_sample_t m{};
  m.utime = utime;
  m.sensor_id = sensor;
  m.status = status;
  m.q_ws[0] = 1;
  return m;
}

const json& channel(const json& view, const std::string& name) {
  for (const auto& c : view["channels"])
    if (c["channel"] == name) return c;
  throw std::runtime_error("no channel " + name + " in the view");
}

TEST(MonitorState, SafetyTransitionIsShownWithItsCauseName) {
  using S = safety_state_t;
  MonitorState st;
  st.feed(safety(1'000'000, S::STATE_NORMAL, S::STATE_NORMAL, S::CAUSE_NONE, "normal"), 1.0);
  EXPECT_TRUE(st.to_json(1.0)["safety"]["last_transition"].is_null());
  EXPECT_THAT(st.render(1.0), HasSubstr("last transition: none"));

  st.feed(safety(3'000'000, S::STATE_NORMAL, S::STATE_DEGRADE, S::CAUSE_IMU_STALE, "pelvis IMU stale for 62 ms"), 3.0);
  // The periodic report that follows repeats the state and cause: not a new transition, not a note.
  st.feed(safety(3'100'000, S::STATE_DEGRADE, S::STATE_DEGRADE, S::CAUSE_IMU_STALE, "degrade after imu_stale_pelvis"),
          3.1);
  const json v = st.to_json(3.2);
  EXPECT_EQ(v["safety"]["state"], "degrade");
  EXPECT_EQ(v["safety"]["cause"], "imu_stale");
  EXPECT_EQ(v["safety"]["transitions"], 1);
  const json& tr = v["safety"]["last_transition"];
  EXPECT_EQ(tr["from"], "normal");
  EXPECT_EQ(tr["to"], "degrade");
  EXPECT_EQ(tr["cause"], "imu_stale");
  EXPECT_EQ(tr["text"], "pelvis IMU stale for 62 ms");
  EXPECT_NEAR(tr["t_s"].get<double>(), 3.0, 1e-12);
  EXPECT_TRUE(v["safety"]["last_note"].is_null());
  const std::string text = st.render(3.2);
  EXPECT_THAT(text, HasSubstr("SAFETY    degrade  cause imu_stale  \"degrade after imu_stale_pelvis\""));
  EXPECT_THAT(text,
              HasSubstr("last transition at 00:03.0: normal -> degrade  imu_stale: \"pelvis IMU stale for 62 ms\""));
  EXPECT_THAT(st.render_line(3.2), HasSubstr("safety degrade (last normal->degrade imu_stale)"));
}

TEST(MonitorState, AnEnvelopeClipIsANoteNotATransition) {
  using S = safety_state_t;
  MonitorState st;
  st.feed(safety(0, S::STATE_NORMAL, S::STATE_NORMAL, S::CAUSE_NONE, "normal"), 0.0);
  st.feed(safety(500'000, S::STATE_NORMAL, S::STATE_NORMAL, S::CAUSE_ENVELOPE,
                 "envelope limiting lift speed; treadmill none"),
          0.5);
  const json v = st.to_json(0.6);
  EXPECT_EQ(v["safety"]["transitions"], 0);
  EXPECT_TRUE(v["safety"]["last_transition"].is_null());
  EXPECT_EQ(v["safety"]["last_note"]["cause"], "envelope");
  EXPECT_THAT(st.render(0.6), HasSubstr("last note at 00:00.5: envelope: \"envelope limiting lift speed; treadmill none\""));
}

// Texts come from the session (a protocol's log and phase names, safety
// texts); a terminal escape in one is shown escaped, never sent to the
// operator's terminal. The JSON view keeps the text as it was.
TEST(MonitorState, ControlCharactersInTextsAreShownEscaped) {
  using S = safety_state_t;
  MonitorState st;
  st.feed(safety(0, S::STATE_NORMAL, S::STATE_NORMAL, S::CAUSE_NONE, "normal"), 0.0);
  st.feed(safety(500'000, S::STATE_NORMAL, S::STATE_NORMAL, S::CAUSE_ENVELOPE, "clip\x1b[2J\x1b[31mfake"), 0.5);
  const std::string text = st.render(0.6);
  EXPECT_THAT(text, HasSubstr("envelope: \"clip\\x1b[2J\\x1b[31mfake\""));
  EXPECT_EQ(text.find('\x1b'), std::string::npos);
  EXPECT_EQ(st.to_json(0.6)["safety"]["last_note"]["text"], "clip\x1b[2J\x1b[31mfake");
}

TEST(MonitorState, ASilentChannelIsFlaggedAfterItsTimeoutOnly) {
  MonitorState st;
  harness_force_t f{};
  f.force_n = 140;
  for (int k = 1; k <= 100; ++k) st.feed(f, k / 100.0);  // 100 Hz for one second
  protocol_event_t p{};
  p.phase = "walk";
  st.feed(p, 0.5);

  EXPECT_DOUBLE_EQ(channel(st.to_json(1.0), "BWS_FORCE")["rate_hz"].get<double>(), 100.0);
  // 0.4 s without a message: inside BWS_FORCE's 0.5 s.
  EXPECT_TRUE(st.silent_channels(1.4).empty());
  EXPECT_FALSE(channel(st.to_json(1.4), "BWS_FORCE")["silent"].get<bool>());
  // 0.6 s: flagged, with its timeout, in all three views.
  EXPECT_EQ(st.silent_channels(1.6), std::vector<std::string>{"BWS_FORCE"});
  const json v = st.to_json(1.6);
  EXPECT_TRUE(channel(v, "BWS_FORCE")["silent"].get<bool>());
  EXPECT_NEAR(channel(v, "BWS_FORCE")["age_s"].get<double>(), 0.6, 1e-9);
  EXPECT_EQ(v["silent"], json::array({"BWS_FORCE"}));
  EXPECT_DOUBLE_EQ(channel(v, "BWS_FORCE")["rate_hz"].get<double>(), 40.0);  // samples in (0.6, 1.6]
  EXPECT_THAT(st.render(1.6), HasSubstr("SILENT (> 0.5 s)"));
  EXPECT_THAT(st.render_line(1.6), HasSubstr("| SILENT BWS_FORCE"));
  // An event channel is quiet by nature: never flagged, however long.
  EXPECT_FALSE(channel(st.to_json(1000.0), "BWS_PROTOCOL")["silent"].get<bool>());
  EXPECT_TRUE(channel(st.to_json(1000.0), "BWS_PROTOCOL")["silent_after_s"].is_null());
  EXPECT_DOUBLE_EQ(silent_after_s("BWS_LOOP"), 3.0);
  EXPECT_TRUE(std::isinf(silent_after_s("SOMEONE_ELSES_CHANNEL")));
}

TEST(MonitorState, ImuRateAndAgeComeFromStatusBitsAndReceiveTimes) {
  using I = imu_sample_t;
  MonitorState st;
  for (int k = 1; k <= 100; ++k) {
    const double t = k / 100.0;
    st.feed(imu(I::SENSOR_PELVIS, 0), t);                                        // all good
    st.feed(imu(I::SENSOR_THIGH_R, k % 2 ? I::STATUS_DROPPED : 0), t);           // every other one dropped
    st.feed(imu(I::SENSOR_SHANK_R, k <= 50 ? 0 : I::STATUS_STALE | I::STATUS_NAN), t);  // invalid after 0.5 s
    if (k <= 20) st.feed(imu(I::SENSOR_SHANK_L, 0), t);                         // stops at 0.2 s
  }
  const json v = st.to_json(1.0);
  const json& pelvis = v["imu"][0];
  EXPECT_EQ(pelvis["sensor"], "pelvis");
  EXPECT_DOUBLE_EQ(pelvis["rate_hz"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(pelvis["valid_rate_hz"].get<double>(), 100.0);
  EXPECT_NEAR(pelvis["last_valid_age_s"].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(pelvis["health"], "ok");

  const json& thigh_r = v["imu"][1];
  EXPECT_DOUBLE_EQ(thigh_r["rate_hz"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(thigh_r["valid_rate_hz"].get<double>(), 50.0);
  EXPECT_NEAR(thigh_r["last_valid_age_s"].get<double>(), 0.0, 1e-12);  // k = 100 was good
  EXPECT_EQ(thigh_r["health"], "degraded");

  const json& shank_r = v["imu"][2];
  EXPECT_DOUBLE_EQ(shank_r["valid_rate_hz"].get<double>(), 50.0);
  EXPECT_NEAR(shank_r["last_valid_age_s"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(shank_r["status"], json::array({"nan", "stale"}));
  EXPECT_EQ(shank_r["health"], "stale");  // samples still arrive, none valid for 0.5 s > 0.2 s

  EXPECT_EQ(v["imu"][3]["health"], "none");
  EXPECT_TRUE(v["imu"][3]["last_valid_age_s"].is_null());
  const json& shank_l = v["imu"][4];
  EXPECT_DOUBLE_EQ(shank_l["rate_hz"].get<double>(), 20.0);  // 20 samples in the last second
  EXPECT_NEAR(shank_l["last_valid_age_s"].get<double>(), 0.8, 1e-9);
  EXPECT_EQ(shank_l["health"], "silent");

  const std::string text = st.render(1.0);
  EXPECT_THAT(text, HasSubstr("pelvis       100.0     100.0      0.00 s  ok               ok"));
  EXPECT_THAT(text, HasSubstr("shank_r      100.0      50.0      0.50 s  nan,stale        stale"));
  EXPECT_THAT(text, HasSubstr("thigh_l        0.0       0.0           -  ok               none"));
  EXPECT_THAT(st.render_line(1.0), HasSubstr("| imu 1/5 ok"));
}

TEST(MonitorState, NaNValuesRenderAsMissingAndJsonAsNull) {
  MonitorState st;
  using S = safety_state_t;
  st.feed(safety(0, S::STATE_NORMAL, S::STATE_NORMAL, S::CAUSE_NONE, "normal"), 0.0);
  lift_state_t l{};
  l.mode = lift_command_t::MODE_CONSTANT_FORCE;
  l.position_m = kNaN;
  l.force_n = kNaN;
  l.beta = 0;
  l.support_ratio = 0.2;
  l.homed = 1;
  st.feed(l, 0.1);
  harness_force_t f{};
  f.force_n = kNaN;
  f.status = harness_force_t::STATUS_NAN;
  st.feed(f, 0.1);
  const json v = st.to_json(0.2);
  EXPECT_TRUE(v["force"]["in_band"].is_null());  // a NaN force is neither in nor out of the band
  const std::string dumped = v.dump();
  EXPECT_THAT(dumped, HasSubstr("\"position_m\":null"));
  EXPECT_THAT(dumped, HasSubstr("\"force\":{\"force_n\":null,\"in_band\":null,\"status\":[\"nan\"]}"));
  EXPECT_THAT(dumped, Not(HasSubstr(":nan")));
  EXPECT_THAT(dumped, Not(HasSubstr("NaN")));
  EXPECT_EQ(json::parse(dumped)["lift"]["mode"], "constant_force");
  const std::string text = st.render(0.2);
  EXPECT_THAT(text, HasSubstr("LIFT      constant_force  pos - m  vel +0.000 m/s  force - N  r 0.20  beta 0.00"));
  EXPECT_THAT(text, HasSubstr("HARNESS   - N  band 50 .. 600 N  status nan"));
  EXPECT_THAT(text, Not(HasSubstr("nan N")));
  EXPECT_THAT(st.render_line(0.2), HasSubstr("| lift constant_force - m - N r 0.20 b 0.00 | harness - N"));
}

TEST(MonitorState, RawPayloadsDecodeAndBadOnesAreCountedNotThrown) {
  MonitorState st;
  harness_force_t f{};
  f.utime = 65'500'000;
  f.force_n = 137.25;
  std::vector<uint8_t> buf(static_cast<size_t>(f.getEncodedSize()));
  ASSERT_EQ(f.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_TRUE(st.feed("BWS_FORCE", buf.data(), buf.size(), 1.0));
  const uint8_t junk[3] = {1, 2, 3};
  EXPECT_FALSE(st.feed("BWS_FORCE", junk, sizeof junk, 1.1));
  EXPECT_FALSE(st.feed("SOMEONE_ELSES_CHANNEL", junk, sizeof junk, 1.2));
  EXPECT_FALSE(st.feed("LCM_SELF_TEST", junk, sizeof junk, 1.2));  // LCM's own check: not counted at all

  const json v = st.to_json(1.2);
  EXPECT_EQ(v["messages"], 3);
  EXPECT_DOUBLE_EQ(v["force"]["force_n"].get<double>(), 137.25);
  EXPECT_TRUE(v["force"]["in_band"].is_null());  // no BWS_SAFETY yet: the band is unknown
  EXPECT_EQ(channel(v, "BWS_FORCE")["count"], 2);
  EXPECT_EQ(channel(v, "BWS_FORCE")["bad"], 1);
  EXPECT_EQ(channel(v, "SOMEONE_ELSES_CHANNEL")["count"], 1);
  EXPECT_THROW(channel(v, "LCM_SELF_TEST"), std::runtime_error);
  EXPECT_EQ(v["last_bad"], "BWS_FORCE: a 3-byte message did not decode as harness_force_t");
  EXPECT_NEAR(v["session_clock_s"].get<double>(), 65.5, 1e-12);
  const std::string text = st.render(1.2);
  EXPECT_THAT(text, HasSubstr("bws monitor   session 01:05.5   3 messages, last 0.00 s ago"));
  EXPECT_THAT(text, HasSubstr("1 undecodable"));
  EXPECT_THAT(text, HasSubstr("last problem: BWS_FORCE: a 3-byte message did not decode as harness_force_t"));

  // A sensor id outside SENSOR_* is counted as bad, never used as an index.
  st.feed(imu(7, 0), 1.3);
  EXPECT_EQ(st.to_json(1.3)["last_bad"], "BWS_IMU: sensor_id 7 is not one of the five sensors");
}

TEST(MonitorState, LiftBeltProtocolAndForceBandAreShown) {
  using S = safety_state_t;
  MonitorState st;
  st.feed(safety(0, S::STATE_NORMAL, S::STATE_NORMAL, S::CAUSE_NONE, "normal"), 0.0);
  lift_state_t l{};
  l.mode = lift_command_t::MODE_VCHA;
  l.position_m = 0.9125;
  l.velocity_mps = -0.012;
  l.force_n = 143.4;
  l.support_ratio = 0.2;
  l.beta = 1.0;
  l.drive_state = lift_state_t::DRIVE_OPERATION_ENABLED;
  l.homed = 1;
  l.following_error_m = 0.0005;
  l.error_code = 0x8611;  // CiA 402 following error EMCY
  st.feed(l, 0.1);
  lift_command_t c{};
  c.mode = lift_command_t::MODE_VCHA;
  c.position_m = 0.913;
  c.force_n = 137.3;
  c.support_ratio = 0.2;
  c.beta = 1.0;
  c.limited = lift_command_t::LIMIT_SPEED | lift_command_t::LIMIT_JERK;
  st.feed(c, 0.1);
  harness_force_t f{};
  f.force_n = 612;
  st.feed(f, 0.1);
  treadmill_t t{};
  t.commanded_speed_mps = 1.0;
  t.actual_speed_mps = 0.98;
  t.running = 1;
  st.feed(t, 0.1);
  protocol_event_t p{};
  p.utime = 20'000'000;
  p.phase_index = 2;
  p.phase = "vcha_1.0";
  p.kind = protocol_event_t::KIND_PHASE_START;
  p.text = "VCHA at 1.0 m/s";
  st.feed(p, 0.1);
  const std::string text = st.render(0.2);
  EXPECT_THAT(text, HasSubstr("LIFT      vcha  pos 0.912 m  vel -0.012 m/s  force 143.4 N  r 0.20  beta 1.00\n"
                              "  drive   operation_enabled  homed  following error +0.5 mm  EMCY 0x8611\n"));
  EXPECT_THAT(text, HasSubstr("  command vcha  pos 0.913 m  force 137.3 N  r 0.20  beta 1.00  limited speed,jerk"));
  EXPECT_THAT(text, HasSubstr("HARNESS   612.0 N  band 50 .. 600 N  OUT OF BAND  status ok"));
  EXPECT_THAT(text, HasSubstr("BELT      commanded 1.00 m/s  actual 0.98 m/s  running"));
  EXPECT_THAT(text, HasSubstr("PROTOCOL  phase 2 vcha_1.0  last at 00:20.0: phase_start \"VCHA at 1.0 m/s\""));
  EXPECT_FALSE(st.to_json(0.2)["force"]["in_band"].get<bool>());
}

// The gains in force, in the console's terms (bandwidth and damping ratio
// of the admittance), from the raw BWS_GAINS payload.
TEST(MonitorState, TheGainsInForceAreShownAsTheConsoleTunesThem) {
  MonitorState st;
  EXPECT_THAT(st.render(0.0), HasSubstr("GAINS     - (no BWS_GAINS yet)"));
  controller_gains_t g{};
  g.utime = 6'000'000;
  g.harness_stiffness_npm = 8000.0;
  g.admittance_mass_kg = 8000.0 / (62.5 * 62.5);
  g.admittance_damping_nspm = 2.0 * 0.7 * 8000.0 / 62.5;
  g.force_filter_hz = 25.0;
  g.tracking_gain_per_s = 20.0;
  g.beta_rate_per_s = 0.5;
  g.ratio_rate_per_s = 0.2;
  std::vector<uint8_t> buf(static_cast<size_t>(g.getEncodedSize()));
  g.encode(buf.data(), 0, static_cast<int>(buf.size()));
  ASSERT_TRUE(st.feed("BWS_GAINS", buf.data(), buf.size(), 0.1));
  const nlohmann::json j = st.to_json(0.2)["gains"];
  EXPECT_NEAR(j["admittance_bandwidth_rad_s"].get<double>(), 62.5, 1e-9);
  EXPECT_NEAR(j["admittance_damping_ratio"].get<double>(), 0.7, 1e-12);
  EXPECT_EQ(j["t_s"].get<double>(), 6.0);
  EXPECT_THAT(st.render(0.2), HasSubstr("GAINS     since 00:06.0  k 8000 N/m  admittance 62.5 rad/s, damping 0.70  "
                                        "tracking 20.0 /s  rates beta 0.50 r 0.20 /s"));
}

TEST(MonitorState, GaitCyclePerSideAndThePredictionAgainstTheCycleItPredicted) {
  MonitorState st;
  com_prediction_t p{};
  p.side = gait_cycle_t::SIDE_LEFT;
  p.cycle_index = 5;
  p.model_id = "default.bwsm@sha256:5905";
  p.duration_s = 1.10;
  st.feed(p, 0.0);
  EXPECT_TRUE(st.to_json(0.0)["prediction"]["actual_duration_s"].is_null());
  EXPECT_THAT(st.render(0.0), HasSubstr("PREDICT   cycle 5 left  predicted 1.10 s  actual - (open)  model default.bwsm"));

  gait_cycle_t c{};
  c.utime = 7'250'000;
  c.side = gait_cycle_t::SIDE_LEFT;
  c.index = 5;
  c.duration_s = 1.05;
  c.stance_pct = 61.84;
  c.hip_rom_deg = 40.21;
  c.knee_rom_deg = 55.26;
  st.feed(c, 1.0);
  c.side = gait_cycle_t::SIDE_RIGHT;  // the other side's cycle of the same index does not close the prediction
  c.index = 6;
  c.duration_s = 1.2;
  st.feed(c, 1.1);
  const json v = st.to_json(1.2);
  EXPECT_DOUBLE_EQ(v["prediction"]["actual_duration_s"].get<double>(), 1.05);
  EXPECT_EQ(v["gait"]["left"]["index"], 5);
  EXPECT_EQ(v["gait"]["right"]["index"], 6);
  const std::string text = st.render(1.2);
  EXPECT_THAT(text, HasSubstr("left        5  00:07.2   1.05      61.8     40.2      55.3"));
  EXPECT_THAT(text, HasSubstr("predicted 1.10 s  actual 1.05 s"));
  c.side = 4;  // a cycle with an invalid side is counted, not stored
  st.feed(c, 1.4);
  EXPECT_EQ(st.to_json(1.4)["last_bad"], "BWS_GAIT_CYCLE: side 4 is neither right (0) nor left (1)");
}

TEST(MonitorState, NothingReceivedRendersWithoutValues) {
  MonitorState st;
  const json v = st.to_json(5.0);
  EXPECT_EQ(v["messages"], 0);
  EXPECT_TRUE(v["session_clock_s"].is_null());
  EXPECT_TRUE(v["channels"].empty());
  const std::string text = st.render(5.0);
  EXPECT_THAT(text, HasSubstr("bws monitor   session -   0 messages, last never"));
  EXPECT_THAT(text, HasSubstr("(nothing received yet)"));
  EXPECT_THAT(text, HasSubstr("SAFETY    - (no BWS_SAFETY yet)"));
}

TEST(MonitorState, NamesOfEnumsAndBits) {
  EXPECT_EQ(safety_cause_name(safety_state_t::CAUSE_LOADCELL_STUCK), "loadcell_stuck");
  EXPECT_EQ(safety_cause_name(99), "cause 99");
  EXPECT_EQ(safety_state_name(safety_state_t::STATE_STOP), "stop");
  EXPECT_EQ(lift_mode_name(lift_command_t::MODE_QUICK_STOP), "quick_stop");
  EXPECT_EQ(drive_state_name(lift_state_t::DRIVE_FAULT), "fault");
  EXPECT_EQ(imu_status_names(imu_sample_t::STATUS_DUPLICATE | 64), (std::vector<std::string>{"duplicate", "bits 0x40"}));
  EXPECT_EQ(force_status_names(0), std::vector<std::string>{});
}

}  // namespace
}  // namespace bws::monitor
