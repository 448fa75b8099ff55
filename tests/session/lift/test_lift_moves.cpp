// Planned lift moves in the session workflow (issue "motion" §3): a phase
// change of the height band, back to rest at the end, recovery after a hold,
// determinism, and a plan that cannot be made. Each test runs a whole
// simulated session (SimClock, as fast as possible) steered by a small
// driver that makes requests at fixed session times, and judges it from the
// session log (BWS_LIFT_PLAN, BWS_SAFETY, BWS_TREADMILL), the manifest's plan
// log and the simulated plant's truth sampled at 100 Hz.

#include "bws/lift_plan_t.hpp"
#include "bws/safety_state_t.hpp"
#include "bws/treadmill_t.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "motion/planning/escape_path.hpp"
#include "motion/planning/lift_planner.hpp"
#include "session/simulation/simulate.hpp"
#include "support/schedule_driver.hpp"
#include "support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace bws::test {
namespace {

using session::LiftSession;
using session::Strategy;
using ::testing::HasSubstr;

constexpr double kRestS = 3.0;

using Step = ScheduledRequest;

struct TruthSample {
  double t_s, force_n, lift_m;
};

// Requests at fixed times (ScheduleDriver), the plant's truth every sample.
class TruthRecorder : public ScheduleDriver {
 public:
  using ScheduleDriver::ScheduleDriver;
  std::vector<TruthSample> truth;
  double height_offset = 0.0;

 private:
  void observe(session::SessionControl& s, LiftSession& lift) override {
    truth.push_back({s.now_s(), lift.plant().true_harness_force_n(), lift.plant().true_lift_position_m()});
    height_offset = lift.height_offset();
  }
};

struct MoveRun {
  nlohmann::json lift;            // the manifest's lift summary
  std::vector<lift_plan_t> plans;  // BWS_LIFT_PLAN in log order
  std::vector<std::string> plan_bytes;
  std::vector<safety_state_t> safety;
  std::vector<treadmill_t> belt;
  std::vector<TruthSample> truth;
  double height_offset = 0.0;
  double duration_s = 0.0;
  DeviceConfig device;

  const nlohmann::json* plan_of(const std::string& kind, size_t nth = 0) const {
    for (const auto& p : lift["plan_log"])
      if (p["kind"] == kind && nth-- == 0) return &p;
    return nullptr;
  }
  size_t count(const std::string& kind) const {
    size_t n = 0;
    for (const auto& p : lift["plan_log"]) n += p["kind"] == kind;
    return n;
  }
  const lift_plan_t* message(int id) const {
    for (const auto& m : plans)
      if (m.plan_id == id) return &m;
    return nullptr;
  }
  // Lowest and highest true harness force over [t0, t1].
  std::pair<double, double> force_range(double t0, double t1) const {
    double lo = 1e300, hi = -1e300;
    for (const auto& s : truth)
      if (s.t_s >= t0 && s.t_s <= t1) lo = std::min(lo, s.force_n), hi = std::max(hi, s.force_n);
    return {lo, hi};
  }
  double mean_force(double t0, double t1) const {
    double sum = 0.0;
    int n = 0;
    for (const auto& s : truth)
      if (s.t_s >= t0 && s.t_s <= t1) sum += s.force_n, ++n;
    return n ? sum / n : std::nan("");
  }
  double belt_speed_at(double t_s) const {
    double v = std::nan("");
    for (const auto& b : belt)
      if (static_cast<double>(b.utime) * 1e-6 <= t_s) v = b.actual_speed_mps;
    return v;
  }
};

template <typename M>
M decode(const lcm::LogEvent& e) {
  M m;
  if (m.decode(e.data, 0, static_cast<int>(e.datalen)) != e.datalen) throw Error("a " + e.channel + " message does not decode");
  return m;
}

MoveRun run_session(Strategy strategy, double r, std::vector<Step> steps, double finish_s, bool model,
                std::vector<std::string> faults = {}, uint64_t seed = 5) {
  TempDir out("bws-moves");
  session::SimulateOptions sim;
  sim.duration_s = finish_s + kRestS + 5.0;
  sim.rest_s = kRestS;
  sim.seed = seed;
  sim.out_dir = out.path().string();
  if (model) sim.model_path = BWS_DEFAULT_MODEL;
  sim.lift = test::sim_rig_lift(strategy, r, faults);
  TruthRecorder driver(std::move(steps), finish_s);
  sim.driver = &driver;
  SimClock clock;
  const session::SimulateSummary summary = session::run_simulation(sim, clock, 1765540800);

  MoveRun run;
  run.lift = summary.lift;
  run.truth = driver.truth;
  run.height_offset = driver.height_offset;
  run.duration_s = summary.duration_s;
  run.device = sim.lift->device;
  lcm::LogFile log(summary.session_dir + "/events.lcmlog", "r");
  if (!log.good()) throw Error("cannot open the session log");
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == "BWS_LIFT_PLAN") {
      run.plans.push_back(decode<lift_plan_t>(*e));
      run.plan_bytes.emplace_back(static_cast<const char*>(e->data), static_cast<size_t>(e->datalen));
    } else if (e->channel == "BWS_SAFETY") {
      run.safety.push_back(decode<safety_state_t>(*e));
    } else if (e->channel == "BWS_TREADMILL") {
      run.belt.push_back(decode<treadmill_t>(*e));
    }
  }
  return run;
}

// Every point of a logged plan inside the device's position and speed limits.
void expect_inside_limits(const lift_plan_t& m, const DeviceConfig& d) {
  for (int i = 0; i < m.count; ++i) {
    EXPECT_GE(m.position_m[i], d.lift.position_min_m + d.lift.end_stop_margin_m - 1e-9) << "point " << i;
    EXPECT_LE(m.position_m[i], d.lift.position_max_m - d.lift.end_stop_margin_m + 1e-9) << "point " << i;
    EXPECT_LE(std::abs(m.velocity_mps[i]), d.lift.speed_max_mps + 1e-9) << "point " << i;
  }
}

// VCHA with the default LSTM; the height offset goes from 10 mm to 40 mm at
// 8 s: a 30 mm band change, planned.
MoveRun vcha_offset_run(uint64_t seed = 5) {
  return run_session(Strategy::Vcha, 0.4,
                     {{0.0, [](LiftSession& l) { l.set_height_offset(0.01); }},
                      {8.0, [](LiftSession& l) { l.set_height_offset(0.04); }}},
                     12.0, true, {}, seed);
}

TEST(LiftMoves, HeightOffsetChangeIsAPlannedPhaseChangeFollowedInsideTheEnvelope) {
  const MoveRun run = vcha_offset_run();
  ASSERT_EQ(run.count("phase_change"), 1u) << run.lift["plan_log"].dump(1);
  const nlohmann::json& p = *run.plan_of("phase_change");
  EXPECT_FALSE(p.contains("error"));
  EXPECT_EQ(p["pelvis_source"], "prediction");  // VCHA's own CoM prediction, not the truth
  EXPECT_NEAR(p["start_s"].get<double>(), 8.0, 0.011);
  EXPECT_NEAR(p["to_m"].get<double>() - p["from_m"].get<double>(), 0.03, 0.025);
  const lift_plan_t* m = run.message(p["id"].get<int>());
  ASSERT_NE(m, nullptr) << "no BWS_LIFT_PLAN for the phase change";
  EXPECT_NEAR(m->start_s, p["start_s"].get<double>(), 1e-9);
  expect_inside_limits(*m, run.device);
  const double t0 = p["start_s"], t1 = t0 + p["duration_s"].get<double>();
  EXPECT_LE(t1 - t0, 4.0 + 1e-9);
  // The harness force during the move: never slack, never below half the
  // support the patient had in the two seconds before.
  const double support = run.mean_force(t0 - 2.0, t0);
  const auto [lo, hi] = run.force_range(t0, t1);
  EXPECT_GT(support, 100.0);
  EXPECT_GE(lo, 0.5 * support) << "support " << support;
  EXPECT_LE(hi, run.device.harness.force_max_n);
  // No limit was clipped at the drive, and the session never left normal.
  EXPECT_EQ(run.lift["final_safety_state"], "normal");
  for (const auto& s : run.safety) EXPECT_EQ(s.state, safety_state_t::STATE_NORMAL) << s.text;
}

TEST(LiftMoves, SamePlansFromTheSameSeed) {
  const MoveRun a = vcha_offset_run(), b = vcha_offset_run();
  ASSERT_GE(a.plan_bytes.size(), 3u);  // pretension, phase change, rest
  EXPECT_EQ(a.plan_bytes, b.plan_bytes);
  // Seed 6 once started its phase change in a doomed state (docs/planning.md,
  // "Doomed starts"); it must plan like any other seed, and plan the same twice.
  const MoveRun c = vcha_offset_run(6), d = vcha_offset_run(6);
  ASSERT_EQ(c.plan_bytes.size(), a.plan_bytes.size()) << c.lift["plan_log"].dump(1);
  EXPECT_EQ(c.plan_bytes, d.plan_bytes);
  EXPECT_NE(c.plan_bytes[1], a.plan_bytes[1]);  // another session seed, another search
}

// The failure rate of the phase change of the first test over session seeds
// 1..50 (each seed: another walker, another gait phase and lift state at 8 s):
// every one planned, followed inside the limits, in one attempt, within 4 s.
TEST(LiftMoves, PhaseChangePlansForEverySessionSeed) {
  int failed = 0;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    const MoveRun run = vcha_offset_run(seed);
    SCOPED_TRACE("session seed " + std::to_string(seed));
    ASSERT_EQ(run.count("phase_change"), 1u) << run.lift["plan_log"].dump(1);
    const nlohmann::json& p = *run.plan_of("phase_change");
    if (p.contains("error")) {
      ++failed;
      ADD_FAILURE() << p["error"].get<std::string>();
      continue;
    }
    EXPECT_EQ(p["attempts"].get<unsigned>(), 1u);
    EXPECT_LE(p["iterations"].get<unsigned>(), 5000u);
    EXPECT_LE(p["duration_s"].get<double>(), 4.0 + 1e-9);
    const lift_plan_t* m = run.message(p["id"].get<int>());
    ASSERT_NE(m, nullptr);
    expect_inside_limits(*m, run.device);
  }
  EXPECT_EQ(failed, 0);
}

// Constant BWS without a model: the pelvis path comes from the lift's own
// tracking. r 0.2 -> 0.4 moves the band by 0.2·m·g/k (about 15 mm): planned;
// 0.4 -> 0.45 (4 mm) is a bumpless controller transition. Then the rest.
TEST(LiftMoves, SupportChangeAboveThresholdIsPlannedAndTheSessionEndsAtRest) {
  const MoveRun run = run_session(Strategy::ConstantBws, 0.2,
                              {{7.0, [](LiftSession& l) { l.set_support_ratio(0.4); }},
                               {9.0, [](LiftSession& l) { l.set_support_ratio(0.45); }}},
                              11.0, false);
  ASSERT_EQ(run.count("phase_change"), 1u) << run.lift["plan_log"].dump(1);
  const nlohmann::json& p = *run.plan_of("phase_change");
  EXPECT_EQ(p["pelvis_source"], "tracking");
  EXPECT_NEAR(p["start_s"].get<double>(), 7.0, 0.011);
  const double t0 = p["start_s"], t1 = t0 + p["duration_s"].get<double>();
  const auto [lo, hi] = run.force_range(t0, t1);
  const double support = run.mean_force(t0 - 2.0, t0);
  EXPECT_GE(lo, 0.5 * support) << "support " << support;
  (void)hi;

  ASSERT_EQ(run.count("to_rest"), 1u) << run.lift["plan_log"].dump(1);
  const nlohmann::json& rest = *run.plan_of("to_rest");
  EXPECT_FALSE(rest.contains("error"));
  const double r0 = rest["start_s"], r1 = r0 + rest["duration_s"].get<double>();
  EXPECT_GT(r0, 11.0);
  EXPECT_LT(std::abs(run.belt_speed_at(r0)), 0.011) << "the rest move started before the belt stopped";
  EXPECT_LE(r1, run.duration_s) << "the rest move must end within the rest time";
  const lift_plan_t* m = run.message(rest["id"].get<int>());
  ASSERT_NE(m, nullptr);
  expect_inside_limits(*m, run.device);
  // At rest, held: the last truth samples sit at the rest height (1 mm servo tolerance).
  const double goal = rest["to_m"];
  ASSERT_FALSE(run.truth.empty());
  EXPECT_GT(run.truth.back().t_s, r1);
  EXPECT_NEAR(run.truth.back().lift_m, goal, 1e-3);
  EXPECT_NEAR(m->position_m[m->count - 1], goal, 1e-9);
}

TEST(LiftMoves, ResumeAfterPausePlansARecoveryToTheBand) {
  const MoveRun run = run_session(Strategy::ConstantBws, 0.4, {}, 12.0, false, {"operator_pause@7", "operator_resume@9"});
  ASSERT_EQ(run.count("recovery_after_hold"), 1u) << run.lift["plan_log"].dump(1);
  const nlohmann::json& p = *run.plan_of("recovery_after_hold");
  EXPECT_FALSE(p.contains("error"));
  const double t0 = p["start_s"];
  EXPECT_GE(t0, 9.0);
  EXPECT_LE(t0, 9.011);  // at the first between-ticks service after the resume
  bool resumed = false;
  for (const auto& s : run.safety) resumed = resumed || (s.previous_state == safety_state_t::STATE_HOLD && s.state == safety_state_t::STATE_NORMAL);
  EXPECT_TRUE(resumed);
  const lift_plan_t* m = run.message(p["id"].get<int>());
  ASSERT_NE(m, nullptr);
  expect_inside_limits(*m, run.device);
  const double t1 = t0 + p["duration_s"].get<double>();
  const auto [lo, hi] = run.force_range(t0, t1);
  EXPECT_GT(lo, 0.0) << "slack during the recovery";
  (void)hi;
  EXPECT_EQ(run.lift["final_safety_state"], "normal");
}

TEST(LiftMoves, AnUnplannableBandChangeIsRefusedReportedAndTheLiftStays) {
  const MoveRun run = run_session(Strategy::Vcha, 0.4,
                              {{0.0, [](LiftSession& l) { l.set_height_offset(0.01); }},
                               {8.0, [](LiftSession& l) { l.set_height_offset(0.9); }}},
                              11.0, true);
  const nlohmann::json* p = run.plan_of("phase_change");
  ASSERT_NE(p, nullptr);
  ASSERT_TRUE(p->contains("error"));
  EXPECT_THAT((*p)["error"].get<std::string>(), HasSubstr("planning (phase_change): goal position"));
  EXPECT_EQ(run.message((*p)["id"].get<int>()), nullptr);  // nothing was followed
  bool reported = false;
  for (const auto& s : run.safety)
    reported = reported || (s.cause == safety_state_t::CAUSE_ENVELOPE &&
                            s.text.find("session request refused: height offset 0.9 m: planning (phase_change)") == 0);
  EXPECT_TRUE(reported);
  EXPECT_DOUBLE_EQ(run.height_offset, 0.01);  // the request was refused
  // The lift stayed on its band: within the gait's own excursion of before.
  double lo = 1e300, hi = -1e300;
  for (const auto& s : run.truth)
    if (s.t_s > 6.0 && s.t_s < 11.0) lo = std::min(lo, s.lift_m), hi = std::max(hi, s.lift_m);
  EXPECT_LT(hi - lo, 0.08);
}

// Why seed 6 failed, reduced to the planner: the pelvis (and the slack zone
// over it) rises at 0.2 m/s while the lift, 1 mm above the zone and its check
// margin, still moves down at 0.1 m/s. Even the highest path the lift can take
// crosses the zone edge; the planner says so (instead of "no solution within
// the iteration budget") and the same start moving up is planned.
TEST(LiftMoves, ADoomedStartIsRefusedWithItsReason) {
  const DeviceConfig c;
  const planning::LiftPlanner planner(c);
  planning::MoveRequest r;
  r.kind = planning::MoveKind::PhaseChange;
  r.pelvis = planning::PelvisPath({{0.0, 0.90}, {0.3, 0.96}, {3.0, 0.96}});
  r.max_stretch_m = 0.06;
  const double edge0 = 0.90 + c.harness.rest_length_m + c.harness.slack_margin_m + planner.check_margin_m(r.pelvis);
  r.start = {0.0, edge0 + 0.001, -0.1, 0.0};
  r.goal = {0.0, 0.96 + c.harness.rest_length_m + 0.03, 0.0, 0.0};
  const planning::LiftLimits limits{c.lift.speed_max_mps, c.lift.accel_max_mps2, c.lift.jerk_max_mps3};
  const planning::Clearance gap = planning::clearance_above(
      r.start, limits, [&](double t) { return edge0 - 0.90 + r.pelvis.height_at(t); });
  EXPECT_LT(gap.min_m, 0.0);
  try {
    planner.plan(r, 1);
    ADD_FAILURE() << "a doomed start was planned";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("planning (phase_change): start (z " + planning::format_number(r.start.z_m) +
                                    " m, v -0.1 m/s, a 0 m/s^2) cannot stay inside the zones: even at full upward "
                                    "jerk the lift is "));
    EXPECT_THAT(e.what(), HasSubstr("mm below the harness slack limit"));
  }
  r.start.v_mps = 0.2;  // the same start, moving up with the zone
  EXPECT_GT(planning::clearance_above(r.start, limits, [&](double t) { return edge0 - 0.90 + r.pelvis.height_at(t); }).min_m, 0.0);
  const planning::LiftPlan plan = planner.plan(r, 1);
  EXPECT_NEAR(plan.end_state().z_m, r.goal.z_m, 1e-9);
}

// The highest path keeps the limits and is above every other path within
// them (here: full jerk held for each of a few durations, then the highest
// path from where that left off).
TEST(LiftMoves, TheHighestPathIsAboveEveryOtherPath) {
  const planning::LiftLimits l{0.5, 8.0, 300.0};
  const planning::LiftState s{0.0, 1.0, -0.4, 3.0};
  for (double t = 0.0; t <= 0.5; t += 0.01) {
    const planning::LiftState up = planning::highest_path_at(s, l, t);
    EXPECT_LE(up.v_mps, l.v_max + 1e-12);
    EXPECT_LE(std::abs(up.a_mps2), l.a_max + 1e-12);
    const planning::LiftState down = planning::lowest_path_at(s, l, t);
    EXPECT_GE(down.v_mps, -l.v_max - 1e-12);
    EXPECT_LE(down.z_m, up.z_m);
    for (double hold : {0.005, 0.02, 0.05}) {  // a detour first: full downward jerk for `hold`
      if (hold > t) continue;
      const planning::LiftState d = planning::integrate_jerk(s, -300.0, hold);
      if (std::abs(d.a_mps2) > l.a_max || std::abs(d.v_mps) > l.v_max) continue;
      EXPECT_LE(planning::highest_path_at(d, l, t).z_m, up.z_m + 1e-7) << "t " << t << " hold " << hold;
    }
  }
  // From rest, a 0.5 s escape reaches the speed limit: 0.5 m/s.
  EXPECT_NEAR(planning::highest_path_at({0.0, 1.0, 0.0, 0.0}, l, 0.5).v_mps, 0.5, 1e-9);
}

}  // namespace
}  // namespace bws::test
