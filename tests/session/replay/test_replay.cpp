// bws replay (engine/session/replay): the engine driven from a recorded log.
// Each test records a short simulated session first, then replays it.
#include "core/error.hpp"
#include "estimation/model_file.hpp"
#include "hardware/sim/sim_rig.hpp"
#include "session/capture/log_export.hpp"
#include "session/capture/log_reader.hpp"
#include "session/capture/session_check.hpp"
#include "session/replay/replay.hpp"
#include "session/simulation/simulate.hpp"
#include "support/schedule_driver.hpp"
#include "support/temp_dir.hpp"
#include "core/sha256.hpp"

#include <gmock/gmock.h>
#include <lcm/lcm-cpp.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bws {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using test::TempDir;

constexpr std::time_t kStartUtc = 1700000000;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A 12 s hemiplegic session with the lift in VCHA and the shipped model.
std::string record(const fs::path& out, session::Strategy strategy = session::Strategy::Vcha, double duration_s = 12.0,
                   const std::string& model = BWS_DEFAULT_MODEL) {
  session::SimulateOptions o;
  o.walker.profile = subject::Profile::Hemiplegic;
  o.walker.paretic_side = Side::Right;
  o.walker.speed_mps = 1.0;
  o.duration_s = duration_s;
  o.seed = 5;
  o.out_dir = out.string();
  o.model_path = model;
  session::LiftSessionOptions lift;
  lift.strategy = strategy;
  lift.support_ratio = 0.3;
  lift.make_plant = sim::make_sim_rig;
  o.lift = lift;
  SimClock clock;
  return session::run_simulation(o, clock, kStartUtc).session_dir;
}

replay::ReplayRequest request_for(const std::string& session_dir, const fs::path& out) {
  replay::ReplayRequest r;
  r.log_path = session_dir + "/events.lcmlog";
  r.manifest = replay::manifest_next_to(r.log_path, &r.manifest_path);
  r.sim_plant = sim::make_sim_rig;
  r.out_dir = out.string();
  return r;
}

bool same_csv(const std::string& a, const std::string& b, const char* channel) {
  return slurp(fs::path(a) / "csv" / (std::string(channel) + ".csv")) ==
         slurp(fs::path(b) / "csv" / (std::string(channel) + ".csv"));
}

template <class Msg>
std::vector<Msg> read_channel(const std::string& session_dir) {
  capture::LogReader reader(session_dir + "/events.lcmlog");
  std::vector<Msg> out;
  capture::RawEvent ev;
  Msg m;
  while (reader.next(ev))
    if (ev.channel_index == channel_of<Msg>::index && reader.decode(ev, m)) out.push_back(m);
  return out;
}

const char* kRecomputed[] = {"BWS_JOINTS", "BWS_GAIT_EVENT", "BWS_GAIT_CYCLE", "BWS_COM_PREDICTION"};

TEST(Replay, ResimulatingReproducesTheRecordedSessionBitForBit) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec");
  replay::ReplayRequest r = request_for(recorded, tmp.path() / "out");
  r.resimulate = true;
  const replay::ReplayResult res = replay::run_replay(r);
  EXPECT_EQ(res.summary.outcome, "completed");
  EXPECT_EQ(res.source.gap_samples, 0);
  // Every channel the session writes, byte for byte in its CSV form (the log
  // itself differs only in the manifest-free channel order... it does not:
  // same events, same order): same inputs, same engine, same outputs.
  for (const char* ch : {"BWS_IMU", "BWS_JOINTS", "BWS_GAIT_EVENT", "BWS_GAIT_CYCLE", "BWS_COM_PREDICTION",
                         "BWS_LIFT_CMD", "BWS_LIFT_STATE", "BWS_FORCE", "BWS_TREADMILL", "BWS_SAFETY", "BWS_REQUEST",
                         "BWS_LIFT_PLAN", "BWS_TRUTH", "BWS_FOOT", "BWS_PROTOCOL"})
    EXPECT_TRUE(same_csv(recorded, res.summary.session_dir, ch)) << ch;
  EXPECT_EQ(slurp(fs::path(recorded) / "events.lcmlog"), slurp(fs::path(res.summary.session_dir) / "events.lcmlog"));
  const auto m = nlohmann::json::parse(slurp(fs::path(res.summary.session_dir) / "manifest.json"));
  EXPECT_EQ(m["kind"], "replay");
  EXPECT_EQ(m["replay"]["source_log_sha256"], file_sha256_hex(recorded + "/events.lcmlog"));
  EXPECT_EQ(m["replay"]["resimulate"], true);
  EXPECT_EQ(m["replay_stats"]["samples"], 1200);
}

TEST(Replay, OnTheRecordedPlantTheSensingIsIdenticalAndTheLiftAnswersTheRecordedForces) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec", session::Strategy::ConstantBws);
  const replay::ReplayResult res = replay::run_replay(request_for(recorded, tmp.path() / "out"));
  ASSERT_TRUE(res.lift);
  for (const char* ch : kRecomputed) EXPECT_TRUE(same_csv(recorded, res.summary.session_dir, ch)) << ch;
  // The recorded devices report what they reported...
  EXPECT_TRUE(same_csv(recorded, res.summary.session_dir, "BWS_FORCE"));
  // ... and the controller's commands are recomputed open loop (the recording
  // does not answer them): same modes and targets, positions close.
  const auto a = read_channel<lift_command_t>(recorded), b = read_channel<lift_command_t>(res.summary.session_dir);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].mode, b[i].mode) << i;
    EXPECT_EQ(a[i].force_n, b[i].force_n) << i;
    worst = std::max(worst, std::abs(a[i].position_m - b[i].position_m));
  }
  EXPECT_LT(worst, 0.03);  // [m] open-loop admittance drift over 12 s; measured 0.0–0.02
  std::printf("[ figure ] recorded-plant replay: lift command position differs by at most %.4f m\n", worst);
}

TEST(Replay, TheSameLogReplaysToTheSameBytes) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec");
  const std::string a = replay::run_replay(request_for(recorded, tmp.path() / "a")).summary.session_dir;
  const std::string b = replay::run_replay(request_for(recorded, tmp.path() / "b")).summary.session_dir;
  EXPECT_EQ(slurp(fs::path(a) / "events.lcmlog"), slurp(fs::path(b) / "events.lcmlog"));
}

// A session started with designed gains (a gains file) and retuned live at
// 6 s (bws.lift.set_gains from a protocol or the console): both are on
// BWS_GAINS, and the replay runs with them. Resimulated, it is the recorded
// session again, byte for byte; before BWS_GAINS it ran on the defaults.
TEST(Replay, TheRecordedGainsAreAppliedFromTheStartAndAtEveryChange) {
  TempDir tmp("bws-replay-gains");
  // Started as the classic constant BWS (no prediction feed-forward), retuned
  // with it.
  motion::ControllerGains start = motion::admittance_for(8000.0, 45.0, 0.9);
  start.prediction_feedforward = 0.0;
  test::ScheduleDriver driver({{6.0, [](session::LiftSession& l) {
                                  motion::ControllerGains g =
                                      motion::admittance_for(8000.0, 62.5, 0.7, l.loop().controller().gains());
                                  g.prediction_feedforward = 1.0;
                                  l.set_gains(g);
                                }}},
                              11.0);
  session::SimulateOptions o;
  o.walker.profile = subject::Profile::Hemiplegic;
  o.walker.paretic_side = Side::Right;
  o.walker.speed_mps = 1.0;
  o.duration_s = 30.0;
  o.rest_s = 1.0;
  o.seed = 5;
  o.out_dir = (tmp.path() / "rec").string();
  o.model_path = BWS_DEFAULT_MODEL;
  o.driver = &driver;
  session::LiftSessionOptions lift = test::sim_rig_lift(session::Strategy::ConstantBws, 0.3);
  lift.gains = start;
  o.lift = lift;
  SimClock clock;
  const std::string recorded = session::run_simulation(o, clock, kStartUtc).session_dir;

  const auto gains = read_channel<controller_gains_t>(recorded);
  ASSERT_EQ(gains.size(), 2u);
  EXPECT_EQ(gains[0].utime, 0);
  EXPECT_EQ(gains[0].harness_stiffness_npm, 8000.0);
  EXPECT_DOUBLE_EQ(gains[0].admittance_mass_kg, 8000.0 / (45.0 * 45.0));
  EXPECT_NEAR(static_cast<double>(gains[1].utime) * 1e-6, 6.0, 0.011);
  EXPECT_DOUBLE_EQ(gains[1].admittance_mass_kg, 8000.0 / (62.5 * 62.5));
  EXPECT_EQ(gains[0].prediction_feedforward, 0.0);
  EXPECT_EQ(gains[1].prediction_feedforward, 1.0);

  replay::ReplayRequest r = request_for(recorded, tmp.path() / "out");
  r.resimulate = true;
  const replay::ReplayResult res = replay::run_replay(r);
  EXPECT_EQ(res.summary.outcome, "completed");
  for (const auto& f : fs::directory_iterator(fs::path(recorded) / "csv"))
    EXPECT_TRUE(same_csv(recorded, res.summary.session_dir, f.path().stem().c_str())) << f.path().filename();
  EXPECT_TRUE(slurp(fs::path(recorded) / "events.lcmlog") == slurp(fs::path(res.summary.session_dir) / "events.lcmlog"));
}

// A log whose starting gains the controller would refuse (hand-edited or
// damaged): refused before anything runs, naming the log, channel and gain.
TEST(Replay, RefusesRecordedGainsTheControllerWouldRefuse) {
  TempDir tmp("bws-replay-badgains");
  const std::string recorded = record(tmp.path() / "rec", session::Strategy::ConstantBws, 6.0);
  const fs::path bad = tmp.path() / "bad";
  fs::create_directories(bad);
  {
    lcm::LogFile in(recorded + "/events.lcmlog", "r");
    lcm::LogFile out((bad / "events.lcmlog").string(), "w");
    ASSERT_TRUE(in.good() && out.good());
    int edited = 0;
    while (const lcm::LogEvent* ev = in.readNextEvent()) {
      lcm::LogEvent copy = *ev;
      std::vector<uint8_t> buf;
      if (ev->channel == "BWS_GAINS") {
        controller_gains_t g{};
        ASSERT_GT(g.decode(ev->data, 0, ev->datalen), 0);
        g.admittance_mass_kg = -1.0;
        buf.resize(static_cast<size_t>(g.getEncodedSize()));
        g.encode(buf.data(), 0, static_cast<int>(buf.size()));
        copy.data = buf.data();
        copy.datalen = static_cast<int32_t>(buf.size());
        ++edited;
      }
      ASSERT_EQ(out.writeEvent(&copy), 0);
    }
    ASSERT_EQ(edited, 1);
  }
  fs::copy_file(fs::path(recorded) / "manifest.json", bad / "manifest.json");
  try {
    replay::run_replay(request_for(bad.string(), tmp.path() / "out"));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr((bad / "events.lcmlog").string() +
                                    ": the session's starting gains (BWS_GAINS) are refused: "));
    EXPECT_THAT(e.what(), HasSubstr("admittance_mass_kg"));
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "out")) << "refused before a session folder was made";
}

// --no-csv: the same log, no csv/ folder, a manifest that says so, and the
// CSV files `bws export` makes from it are the ones the replay would have written.
TEST(Replay, WithoutCsvTheLogIsTheSameAndExportWritesTheSameFiles) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec");
  const std::string with = replay::run_replay(request_for(recorded, tmp.path() / "a")).summary.session_dir;
  replay::ReplayRequest r = request_for(recorded, tmp.path() / "b");
  r.write_csv = false;
  const std::string without = replay::run_replay(r).summary.session_dir;
  EXPECT_EQ(slurp(fs::path(with) / "events.lcmlog"), slurp(fs::path(without) / "events.lcmlog"));
  EXPECT_FALSE(fs::exists(fs::path(without) / "csv"));
  const auto m = nlohmann::json::parse(slurp(fs::path(without) / "manifest.json"));
  EXPECT_TRUE(m["files"]["csv"].is_null());
  EXPECT_FALSE(m["channels"]["BWS_IMU"].contains("csv"));
  EXPECT_EQ(m["channels"]["BWS_IMU"]["events"], 6000);  // 5 sensors x 100 Hz x 12 s
  const fs::path exported = tmp.path() / "exported";
  capture::export_csv(without + "/events.lcmlog", exported.string());
  int files = 0;
  for (const auto& f : fs::directory_iterator(fs::path(with) / "csv")) {
    EXPECT_EQ(slurp(f.path()), slurp(exported / f.path().filename())) << f.path().filename();
    ++files;
  }
  EXPECT_GE(files, 14);
}

TEST(Replay, ADamagedLogIsReplayedAroundTheDamageOnTheRecordedClock) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec", session::Strategy::ConstantBws);
  // Overwrite 64 KiB in the middle of the log with garbage.
  const fs::path bad = tmp.path() / "bad";
  fs::create_directories(bad);
  std::string bytes = slurp(fs::path(recorded) / "events.lcmlog");
  const size_t at = bytes.size() / 2;
  for (size_t i = 0; i < 65536; ++i) bytes[at + i] = static_cast<char>(0x5a ^ (i * 7));
  std::ofstream(bad / "events.lcmlog", std::ios::binary) << bytes;
  fs::copy_file(fs::path(recorded) / "manifest.json", bad / "manifest.json");

  const replay::ReplayResult res = replay::run_replay(request_for(bad.string(), tmp.path() / "out"));
  ASSERT_FALSE(res.issues.empty());
  EXPECT_THAT(res.issues[0], HasSubstr("corrupt data at byte offset"));
  EXPECT_THAT(res.issues[0], HasSubstr("resynchronised at byte offset"));
  EXPECT_GT(res.source.gap_samples, 5);   // the samples inside the damage
  EXPECT_EQ(res.source.samples, 1200);    // the clock did not slip
  const auto m = nlohmann::json::parse(slurp(fs::path(res.summary.session_dir) / "manifest.json"));
  EXPECT_THAT(m["replay_stats"]["source_issues"][0].get<std::string>(), HasSubstr("corrupt data at byte offset"));
}

// One BWS_IMU message whose payload utime was damaged (a bit error in the
// clock, not in the framing: the event still decodes) would carry the replay
// to that time, the recorded clock then sitting ~31 years ahead.
TEST(Replay, AMessageWhoseClockIsDamagedIsDroppedAndNamedAndTheReplayEndsWithTheRecording) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec", session::Strategy::ConstantBws);
  std::string bytes = slurp(fs::path(recorded) / "events.lcmlog");
  int64_t damaged_offset = -1, damaged_eventnum = -1, damaged_timestamp = -1;
  {
    capture::LogReader reader(fs::path(recorded) / "events.lcmlog");
    capture::RawEvent ev;
    int imu = 0;
    while (reader.next(ev))
      if (ev.channel_index == channel_of<imu_sample_t>::index && ++imu == 2000) {
        damaged_offset = ev.offset;
        damaged_eventnum = ev.eventnum;
        damaged_timestamp = ev.timestamp;
        // Payload: the 8-byte type fingerprint, then utime (big-endian int64).
        const size_t utime_at = static_cast<size_t>(ev.offset) + capture::LogReader::kHeaderSize + ev.channel.size() + 8;
        const uint64_t bogus = 1'000'000'000'000'000ull;
        for (int b = 0; b < 8; ++b) bytes[utime_at + static_cast<size_t>(b)] = static_cast<char>(bogus >> (56 - 8 * b));
        break;
      }
  }
  ASSERT_GE(damaged_offset, 0);
  const fs::path bad = tmp.path() / "bad";
  fs::create_directories(bad);
  std::ofstream(bad / "events.lcmlog", std::ios::binary) << bytes;
  fs::copy_file(fs::path(recorded) / "manifest.json", bad / "manifest.json");
  const std::string where = "BWS_IMU event " + std::to_string(damaged_eventnum) + " at byte offset " +
                            std::to_string(damaged_offset) + ": utime 1000000000000000 us, log timestamp " +
                            std::to_string(damaged_timestamp) + " us";

  // `bws sessions verify` says which event, where.
  const capture::VerifyResult v = capture::verify_session(bad.string());
  ASSERT_FALSE(v.ok());
  EXPECT_THAT(v.failures[0], HasSubstr("1 event(s) whose message utime is not their log timestamp (first: " + where));

  const replay::ReplayResult res = replay::run_replay(request_for(bad.string(), tmp.path() / "out"));
  ASSERT_EQ(res.issues.size(), 1u);
  EXPECT_THAT(res.issues[0], HasSubstr("1 messages whose utime was out of step with their log timestamp were dropped "
                                       "as damaged (first: " + where + ")"));
  EXPECT_EQ(res.summary.outcome, "completed");
  EXPECT_NEAR(res.summary.duration_s, 12.0, 0.05) << "the replay ends with the recording";
  EXPECT_EQ(res.source.samples, 1200);
}

TEST(Replay, ALogWithoutAManifestNeedsTheSubject) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec", session::Strategy::ConstantBws, 6.0);
  const fs::path bare = tmp.path() / "bare.lcmlog";
  fs::copy_file(fs::path(recorded) / "events.lcmlog", bare);
  replay::ReplayRequest r;
  r.log_path = bare.string();
  r.out_dir = (tmp.path() / "out").string();
  try {
    replay::run_replay(r);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bare.lcmlog: no manifest next to the log gives the subject's body; pass --subject"));
  }
  // The subject the recording was made with (the lift's recorded positions
  // fit that body's pelvis).
  const auto p = nlohmann::json::parse(slurp(fs::path(recorded) / "manifest.json"))["parameters"];
  SubjectFile s;
  s.pseudonym = "T-01";
  s.height_m = p["height_m"];
  s.leg_length_m = p["leg_ratio"].get<double>() * s.height_m;
  s.mass_kg = p["mass_kg"];
  s.paretic_side = Side::Right;
  s.lovett = 3;
  r.subject = s;
  const replay::ReplayResult res = replay::run_replay(r);
  EXPECT_TRUE(res.lift);  // the lift streams are in the log
  EXPECT_GE(res.summary.cycles[0], 1);
  const auto m = nlohmann::json::parse(slurp(fs::path(res.summary.session_dir) / "manifest.json"));
  EXPECT_EQ(m["subject"]["pseudonym"], "T-01");
}

TEST(Replay, RefusesWhatItCannotReplayFaithfully) {
  TempDir tmp("bws-replay");
  const fs::path model = tmp.path() / "model.bwsm";
  fs::copy_file(BWS_DEFAULT_MODEL, model);
  const std::string recorded = record(tmp.path() / "rec", session::Strategy::Vcha, 6.0, model.string());
  {  // the model file changed since the recording
    std::fstream f(model, std::ios::in | std::ios::out | std::ios::binary | std::ios::ate);
    f << "tampered";
  }
  try {
    replay::run_replay(request_for(recorded, tmp.path() / "out"));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("model.bwsm has changed since (sha256 "));
    EXPECT_THAT(e.what(), HasSubstr("pass --model to replay with it on purpose"));
  }
  // A manifest that is not a session manifest.
  const fs::path other = tmp.path() / "other";
  fs::create_directories(other);
  fs::copy_file(fs::path(recorded) / "events.lcmlog", other / "events.lcmlog");
  std::ofstream(other / "manifest.json") << R"({"format": "bws-analysis/1"})";
  try {
    replay::run_replay(request_for(other.string(), tmp.path() / "out"));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("manifest.json: not a bws session manifest (format \"bws-analysis/1\""));
  }
}

// A live session's stream was 30 ms late (parameters.sensing_latency_s): its
// replay places the predicted cycles as the live session did, and says so in
// its own manifest; a latency that is no time span is refused, named.
TEST(Replay, TheRecordedSensingLatencyIsReplayedAndABadOneNamed) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec", session::Strategy::Vcha, 8.0);
  replay::ReplayRequest plain = request_for(recorded, tmp.path() / "plain");
  const replay::ReplayResult on_time = replay::run_replay(plain);
  replay::ReplayRequest late = request_for(recorded, tmp.path() / "late");
  late.manifest["parameters"]["sensing_latency_s"] = 0.03;
  const replay::ReplayResult res = replay::run_replay(late);
  const auto m = nlohmann::json::parse(slurp(fs::path(res.summary.session_dir) / "manifest.json"));
  EXPECT_DOUBLE_EQ(m["parameters"]["sensing_latency_s"].get<double>(), 0.03);
  // Same cycles, same predicted heights; only where the lift places them moved.
  EXPECT_TRUE(same_csv(on_time.summary.session_dir, res.summary.session_dir, "BWS_GAIT_CYCLE"));
  EXPECT_TRUE(same_csv(on_time.summary.session_dir, res.summary.session_dir, "BWS_COM_PREDICTION"));
  EXPECT_FALSE(same_csv(on_time.summary.session_dir, res.summary.session_dir, "BWS_LIFT_CMD"));
  for (const nlohmann::json& bad : {nlohmann::json(-0.01), nlohmann::json(2.0), nlohmann::json("30 ms")}) {
    replay::ReplayRequest r = request_for(recorded, tmp.path() / "bad");
    r.manifest["parameters"]["sensing_latency_s"] = bad;
    try {
      replay::run_replay(r);
      FAIL() << "expected an error for " << bad.dump();
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("manifest.json: parameters.sensing_latency_s must be"));
      EXPECT_THAT(e.what(), HasSubstr(bad.dump()));
    }
  }
}

TEST(Replay, ABodyOutsideTheWalkersModelReplaysAndOneOutsideASubjectFilesIsNamed) {
  // A live session takes any valid subject (leg length / height 0.41 is
  // outside the walker's 0.44 .. 0.60, inside a subject file's limits); its
  // replay does not need the walker's body model, since the samples come
  // from the log.
  // Recorded without the lift: a recorded lift stood over a 0.53 body's
  // pelvis, which the planner rightly refuses for a 0.41 one.
  TempDir tmp("bws-replay");
  session::SimulateOptions o;
  o.duration_s = 8.0;
  o.seed = 5;
  o.out_dir = (tmp.path() / "rec").string();
  SimClock clock;
  const std::string recorded = session::run_simulation(o, clock, kStartUtc).session_dir;
  replay::ReplayRequest shorter_legs = request_for(recorded, tmp.path() / "ratio");
  shorter_legs.manifest["parameters"]["leg_ratio"] = 0.41;
  const replay::ReplayResult res = replay::run_replay(shorter_legs);
  const auto m = nlohmann::json::parse(slurp(fs::path(res.summary.session_dir) / "manifest.json"));
  EXPECT_NEAR(m["subject"]["leg_length_m"].get<double>(), 0.41 * m["subject"]["height_m"].get<double>(), 1e-9);
  EXPECT_GT(res.summary.cycles[0] + res.summary.cycles[1], 4);
  replay::ReplayRequest tall = request_for(recorded, tmp.path() / "tall");
  tall.manifest["parameters"]["height_m"] = 2.5;
  try {
    replay::run_replay(tall);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("manifest.json: the recorded subject: height_m (2.5) must lie within [1.2, 2.2]"));
  }
}

TEST(Replay, ResimulatingNeedsThePelvisPath) {
  TempDir tmp("bws-replay");
  const std::string recorded = record(tmp.path() / "rec", session::Strategy::ConstantBws);
  // The same log without BWS_TRUTH, as a real session's would be.
  const fs::path real = tmp.path() / "real";
  fs::create_directories(real);
  {
    capture::LogReader reader(recorded + "/events.lcmlog");
    lcm::LogFile out((real / "events.lcmlog").string(), "w");
    capture::RawEvent ev;
    while (reader.next(ev)) {
      if (ev.channel == "BWS_TRUTH") continue;
      lcm::LogEvent e{};
      e.eventnum = ev.eventnum;
      e.timestamp = ev.timestamp;
      e.channel = std::string(ev.channel);
      e.datalen = ev.size;
      e.data = const_cast<uint8_t*>(ev.data);
      out.writeEvent(&e);
    }
  }
  fs::copy_file(fs::path(recorded) / "manifest.json", real / "manifest.json");
  replay::ReplayRequest r = request_for(real.string(), tmp.path() / "out");
  r.resimulate = true;
  try {
    replay::run_replay(r);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("--resimulate needs the recorded pelvis path (BWS_TRUTH), and this log has none"));
  }
  // Without --resimulate it replays, with nothing to score against.
  r.resimulate = false;
  const replay::ReplayResult res = replay::run_replay(r);
  EXPECT_GT(res.summary.cycles[1], 3);
  EXPECT_TRUE(std::isnan(res.summary.hip_flexion_rmse_deg));
}

}  // namespace
}  // namespace bws
