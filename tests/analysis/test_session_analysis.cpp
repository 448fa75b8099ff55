// analyze_session on a real two-condition session: classification from the
// recorded data, each metric against the same quantity recomputed here from
// the session's csv/ files by a separate (simpler) implementation, the JSON
// file format, damaged logs and bad manifests.
#include <gmock/gmock.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analysis/session_analysis.hpp"
#include "core/error.hpp"
#include "session_fixture.hpp"

using namespace bws::analysis;
using namespace bws_analysis_test;
using ::testing::HasSubstr;

namespace {

struct Seg {
  std::string name;
  double start, end;
};

std::vector<Seg> segments() {
  const auto m = nlohmann::json::parse(bws_cli::slurp(session() / "manifest.json"));
  std::vector<Seg> out;
  for (const auto& s : m["segments"]) out.push_back({s["name"], s["start_s"], s["end_s"]});
  return out;
}

const SessionAnalysis& analysis() {
  static const SessionAnalysis a = analyze_session(session().string());
  return a;
}

// Sorted event times of one side and kind from BWS_GAIT_EVENT.csv.
std::vector<double> events(int side, int kind) {
  const Table t = read_csv(session() / "csv/BWS_GAIT_EVENT.csv");
  std::vector<double> v;
  for (const auto& r : t.rows)
    if (r[t.col("side")] == side && r[t.col("kind")] == kind) v.push_back(r[t.col("t_s")]);
  std::sort(v.begin(), v.end());
  return v;
}

// Stance % of each heel-strike-to-heel-strike stride inside [a, b].
std::vector<double> stance_pct(const std::vector<double>& hs, const std::vector<double>& to, double a, double b) {
  std::vector<double> out;
  for (size_t k = 0; k + 1 < hs.size(); ++k) {
    if (hs[k] < a || hs[k + 1] > b) continue;
    for (double t : to)
      if (t > hs[k] && t < hs[k + 1]) {
        out.push_back(100.0 * (t - hs[k]) / (hs[k + 1] - hs[k]));
        break;
      }
  }
  return out;
}

struct CycleRow {
  double start, end;
};
std::vector<CycleRow> cycles(int side, const Seg& s) {
  const Table t = read_csv(session() / "csv/BWS_GAIT_CYCLE.csv");
  std::vector<CycleRow> out;
  for (const auto& r : t.rows)
    if (r[t.col("side")] == side && r[t.col("start_s")] >= s.start && r[t.col("end_s")] <= s.end)
      out.push_back({r[t.col("start_s")], r[t.col("end_s")]});
  return out;
}

constexpr double kExact = 1e-9;  // same numbers (CSV doubles round-trip bit-exact), different code

}  // namespace

TEST(SessionAnalysis, ConditionsAreTheSegmentsClassifiedFromTheRecordedData) {
  ASSERT_FALSE(session().empty());
  const SessionAnalysis& a = analysis();
  EXPECT_EQ(a.subject, "SIM-HEMI-01");
  EXPECT_EQ(a.paretic_side, "right");
  EXPECT_EQ(a.lovett, "III");
  EXPECT_DOUBLE_EQ(a.body_height_m, 1.70);
  EXPECT_EQ(a.outcome, "completed");
  EXPECT_TRUE(a.issues.empty()) << a.issues.front();
  ASSERT_EQ(a.conditions.size(), 2u);
  EXPECT_EQ(a.conditions[0].name, "constant-0.8");
  EXPECT_EQ(a.conditions[0].phase, "constant");
  EXPECT_EQ(a.conditions[0].strategy, "constant");
  EXPECT_NEAR(a.conditions[0].support_ratio, 0.4, 1e-12);  // Lovett III: 40 % of body weight
  EXPECT_NEAR(a.conditions[0].beta, 0.0, 1e-12);
  EXPECT_EQ(a.conditions[1].name, "vcha-0.8");
  EXPECT_EQ(a.conditions[1].strategy, "vcha");
  EXPECT_NEAR(a.conditions[1].beta, 1.0, 1e-12);  // the blend ramp ends before the capture
  for (const auto& c : a.conditions) {
    EXPECT_NEAR(c.speed_mps, 0.8, 0.005) << c.name;
    // 10 captured cycles of the paretic leg; the other leg has 9 to 11 inside.
    EXPECT_GE(c.side[0].cycles, 9) << c.name;
    EXPECT_GE(c.side[1].cycles, 9) << c.name;
  }
}

TEST(SessionAnalysis, RangeOfMotionAndKinematicStanceMatchTheCsvRows) {
  ASSERT_FALSE(session().empty());
  const Table j = read_csv(session() / "csv/BWS_JOINTS.csv");
  const auto segs = segments();
  for (size_t c = 0; c < segs.size(); ++c)
    for (int side = 0; side < 2; ++side) {
      std::vector<double> hip, knee;
      for (const auto& cy : cycles(side, segs[c])) {
        double hlo = 1e9, hhi = -1e9, klo = 1e9, khi = -1e9;
        for (const auto& r : j.rows) {
          const double t = r[j.col("utime_us")] * 1e-6;
          if (t < cy.start || t > cy.end || r[j.col("valid_" + std::to_string(side))] != 1) continue;
          const double h = r[j.col("hip_deg_" + std::to_string(side) + "_0")];
          const double k = r[j.col("knee_deg_" + std::to_string(side) + "_0")];
          hlo = std::min(hlo, h), hhi = std::max(hhi, h), klo = std::min(klo, k), khi = std::max(khi, k);
        }
        hip.push_back(hhi - hlo);
        knee.push_back(khi - klo);
      }
      const SideMetrics& m = analysis().conditions[c].side[static_cast<size_t>(side)];
      EXPECT_EQ(m.hip_rom_deg.n, static_cast<int>(hip.size()));
      EXPECT_NEAR(m.hip_rom_deg.mean, mean(hip), kExact) << segs[c].name << " side " << side;
      EXPECT_NEAR(m.knee_rom_deg.mean, mean(knee), kExact) << segs[c].name << " side " << side;
      const auto st = stance_pct(events(side, 0), events(side, 1), segs[c].start, segs[c].end);
      ASSERT_GE(st.size(), 8u);
      EXPECT_EQ(m.stance_pct_kinematics.n, static_cast<int>(st.size()));
      EXPECT_NEAR(m.stance_pct_kinematics.mean, mean(st), kExact);
      EXPECT_NEAR(m.swing_pct_kinematics.mean, 100.0 - mean(st), kExact);
      EXPECT_GT(m.hip_rom_deg.mean, 15.0);
    }
  // The hemiplegic walker's paretic (right) leg has the shorter stance.
  for (const auto& c : analysis().conditions)
    EXPECT_LT(c.side[0].stance_pct_insole.mean, c.side[1].stance_pct_insole.mean - 5.0) << c.name;
}

TEST(SessionAnalysis, InsoleStanceMatchesTheFootCsvAndIsCloseToTheKinematicOne) {
  ASSERT_FALSE(session().empty());
  const Table f = read_csv(session() / "csv/BWS_FOOT.csv");
  const auto segs = segments();
  for (size_t c = 0; c < segs.size(); ++c)
    for (int side = 0; side < 2; ++side) {
      std::vector<double> hs, to;
      const size_t col = f.col("stance_" + std::to_string(side));
      for (size_t i = 1; i < f.rows.size(); ++i) {
        const double t = f.rows[i][f.col("utime_us")] * 1e-6;
        if (f.rows[i][col] == 1 && f.rows[i - 1][col] == 0) hs.push_back(t);
        if (f.rows[i][col] == 0 && f.rows[i - 1][col] == 1) to.push_back(t);
      }
      const auto st = stance_pct(hs, to, segs[c].start, segs[c].end);
      const SideMetrics& m = analysis().conditions[c].side[static_cast<size_t>(side)];
      EXPECT_EQ(m.stance_pct_insole.n, static_cast<int>(st.size()));
      EXPECT_NEAR(m.stance_pct_insole.mean, mean(st), kExact);
      // Two sensors of the same gait: within 6 percentage points (the IMU
      // detector places events within a few samples of the insoles').
      EXPECT_NEAR(m.stance_pct_insole.mean, m.stance_pct_kinematics.mean, 6.0) << segs[c].name << " side " << side;
      // The sub-phases partition the stance.
      ASSERT_GT(m.loading_response_pct.n, 0);
      EXPECT_NEAR(m.loading_response_pct.mean + m.single_support_pct.mean + m.pre_swing_pct.mean,
                  m.stance_pct_insole.mean, 0.5);
      EXPECT_GT(m.loading_response_pct.mean, 2.0);
      EXPECT_GT(m.pre_swing_pct.mean, 2.0);
      // Knee: flexes little in mid-stance, fast in pre-swing (towards swing).
      EXPECT_TRUE(std::isfinite(m.knee_velocity_midstance_degps.mean));
      EXPECT_GT(m.knee_velocity_preswing_degps.mean, m.knee_velocity_midstance_degps.mean) << segs[c].name;
    }
}

TEST(SessionAnalysis, ComPeaksAndEstimationErrorMatchTheTruthCsv) {
  ASSERT_FALSE(session().empty());
  const Table tr = read_csv(session() / "csv/BWS_TRUTH.csv");
  const Table pr = read_csv(session() / "csv/BWS_COM_PREDICTION.csv");
  const Table cy = read_csv(session() / "csv/BWS_GAIT_CYCLE.csv");
  const auto segs = segments();
  const double H = 1.70;
  for (size_t c = 0; c < segs.size(); ++c) {
    // Peaks over the raw 100 Hz samples of each half of the non-paretic (left) cycle.
    std::vector<double> diff, range;
    for (const auto& k : cycles(1, segs[c])) {
      const double mid = 0.5 * (k.start + k.end);
      double p1 = -1, p2 = -1, lo = 1e9, hi = -1e9;
      for (const auto& r : tr.rows) {
        const double t = r[tr.col("utime_us")] * 1e-6, h = r[tr.col("com_height_m")];
        if (t < k.start || t > k.end) continue;
        (t < mid ? p1 : p2) = std::max(t < mid ? p1 : p2, h);
        lo = std::min(lo, h), hi = std::max(hi, h);
      }
      diff.push_back((p1 - p2) / H);
      range.push_back((hi - lo) * 1e3);
    }
    const Condition& a = analysis().conditions[c];
    EXPECT_EQ(a.com_peak_difference_norm.n, static_cast<int>(diff.size()));
    // Resampling to 100 points moves a peak by < 0.1 mm at this cadence.
    EXPECT_NEAR(a.com_peak_difference_norm.mean, mean(diff), 1e-4) << segs[c].name;
    EXPECT_NEAR(a.com_range_mm.mean, mean(range), kExact);
    EXPECT_GT(a.com_range_mm.mean, 5.0);
    EXPECT_EQ(a.com_height_norm.n, a.com_peak_difference_norm.n);

    // Estimation: each prediction of a cycle inside the segment against the truth.
    std::vector<double> rmse;
    for (const auto& p : pr.rows) {
      const double side = p[pr.col("side")], idx = p[pr.col("cycle_index")], dur = p[pr.col("duration_s")];
      double a0 = NAN, b0 = NAN;
      for (const auto& r : cy.rows)
        if (r[cy.col("side")] == side && r[cy.col("index")] == idx) a0 = r[cy.col("start_s")], b0 = r[cy.col("end_s")];
      if (!(a0 >= segs[c].start && b0 <= segs[c].end)) continue;
      double ss = 0;
      int n = 0;
      for (const auto& r : tr.rows) {
        const double t = r[tr.col("utime_us")] * 1e-6;
        if (t < a0 || t > std::min(a0 + dur, b0)) continue;
        const double u = (t - a0) / dur * 100;  // the engine's dt_s are uniform: duration / 100
        double v = p[pr.col("height_norm_99")];
        if (u < 99) {
          const int i = static_cast<int>(u);
          v = (1 - (u - i)) * p[pr.col("height_norm_" + std::to_string(i))] + (u - i) * p[pr.col("height_norm_" + std::to_string(i + 1))];
        }
        const double e = (v * p[pr.col("body_height_m")] - r[tr.col("com_height_m")]) * 1e3;
        ss += e * e, ++n;
      }
      rmse.push_back(std::sqrt(ss / n));
    }
    EXPECT_EQ(a.predictions, static_cast<int>(rmse.size()));
    EXPECT_GE(a.predictions, 8);
    EXPECT_NEAR(a.estimation_rmse_mm.mean, mean(rmse), 1e-6) << segs[c].name;
    EXPECT_GT(a.estimation_max_error_mm, a.estimation_rmse_mm.mean);
  }
}

TEST(SessionAnalysis, JsonRoundTripKeepsEveryValue) {
  ASSERT_FALSE(session().empty());
  const nlohmann::json j = to_json(analysis());
  EXPECT_EQ(j["format"], "bws-analysis/1");
  EXPECT_EQ(j["conditions"][0]["side"][0]["hip_flexion_deg"]["mean"].size(), 100u);
  const SessionAnalysis back = session_from_json(nlohmann::json::parse(j.dump()), "a.json");
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(back.conditions[1].side[1].knee_rom_deg.mean, analysis().conditions[1].side[1].knee_rom_deg.mean);
  // Without curves the arrays are empty and n = 0; NaN (no value) is null.
  const nlohmann::json small = to_json(analyze_session(session().string(), AnalysisOptions{false}));
  EXPECT_TRUE(small["conditions"][0]["com_height_norm"]["mean"].empty());
  EXPECT_EQ(small["conditions"][0]["com_height_norm"]["n"], 0);
  EXPECT_EQ(to_json(session_from_json(small, "small.json")), small);
}

TEST(SessionAnalysis, MalformedAnalysisFileErrorsNameTheKey) {
  ASSERT_FALSE(session().empty());
  nlohmann::json j = to_json(analysis());
  auto expect_error = [](const nlohmann::json& bad, const std::string& text) {
    try {
      session_from_json(bad, "bad.json");
      ADD_FAILURE() << "no error for " << text;
    } catch (const bws::Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(text));
    }
  };
  nlohmann::json a = j;
  a["conditions"][0]["side"][1]["hip_rom_deg"].erase("mean");
  expect_error(a, "bad.json: key conditions[0].side[1].hip_rom_deg.mean: missing");
  a = j;
  a["conditions"][1]["speed_mps"] = "fast";
  expect_error(a, "bad.json: key conditions[1].speed_mps: expected a number or null, got string \"fast\"");
  a = j;
  a["format"] = "bws-analysis/2";
  expect_error(a, "bad.json: key format: expected \"bws-analysis/1\", got \"bws-analysis/2\"");
  a = j;
  a["conditions"][0]["side"][0]["knee_flexion_deg"]["sd"] = nlohmann::json::array({1, 2});
  expect_error(a, "key conditions[0].side[0].knee_flexion_deg.sd: expected 0 or 100 values, got 2");
  // Values no analysis writes, which a report would draw: a negative SD (a
  // band upside down), a body of 0 m, a blend outside 0..1.
  a = j;
  a["conditions"][0]["side"][1]["hip_rom_deg"]["sd"] = -1;
  expect_error(a, "bad.json: key conditions[0].side[1].hip_rom_deg.sd: expected a standard deviation (>= 0) or null, got number -1");
  a = j;
  a["conditions"][0]["com_height_norm"]["sd"][7] = -0.5;
  expect_error(a, "bad.json: key conditions[0].com_height_norm.sd[7]: expected a standard deviation (>= 0) or null, got number -0.5");
  a = j;
  a["body_height_m"] = 0;
  expect_error(a, "bad.json: key body_height_m: expected a positive height or null, got number 0");
  a = j;
  a["conditions"][1]["beta"] = 1.5;
  expect_error(a, "bad.json: key conditions[1].beta: expected a blend in 0..1 or null, got number 1.5");
  a = j;
  a["conditions"][1]["start_s"] = -2;
  expect_error(a, "bad.json: key conditions[1].start_s: expected a time (>= 0 s) or null, got number -2");
  // null (no value) stays allowed everywhere a number is.
  a = j;
  a["mass_kg"] = nullptr;
  a["conditions"][0]["side"][1]["hip_rom_deg"]["sd"] = nullptr;
  EXPECT_NO_THROW(session_from_json(a, "ok.json"));
}

namespace {

fs::path copy_session(const std::string& name) {
  const fs::path dir = scratch_dir(name);
  fs::copy_file(session() / "manifest.json", dir / "manifest.json");
  fs::copy_file(session() / "events.lcmlog", dir / "events.lcmlog");
  return dir;
}

}  // namespace

TEST(SessionAnalysis, ADamagedLogStillAnalysesAndTheIssueNamesTheByteOffset) {
  ASSERT_FALSE(session().empty());
  const fs::path dir = copy_session("analysis_damaged");
  const auto size = static_cast<long>(fs::file_size(dir / "events.lcmlog"));
  const long at = size / 3;
  {
    std::fstream f(dir / "events.lcmlog", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(at);
    const std::string junk(200, '\xff');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const SessionAnalysis a = analyze_session(dir.string());
  ASSERT_FALSE(a.issues.empty());
  const std::string& issue = a.issues.front();
  EXPECT_THAT(issue, HasSubstr((dir / "events.lcmlog").string() + ": corrupt data at byte offset "));
  const long offset = std::stol(issue.substr(issue.find("byte offset ") + 12));
  EXPECT_LE(offset, at + 200);
  EXPECT_GE(offset, at - 64 * 1024);  // the record the junk landed in (records are < 64 KiB)
  ASSERT_EQ(a.conditions.size(), 2u);
  EXPECT_GE(a.conditions[0].side[0].cycles + a.conditions[1].side[0].cycles, 17);

  // A log cut short (a crash mid-write): the analysis covers what was written.
  fs::resize_file(dir / "events.lcmlog", static_cast<uintmax_t>(size * 7 / 10 + 5));
  const SessionAnalysis cut = analyze_session(dir.string());
  bool truncated = false;
  for (const auto& i : cut.issues) truncated = truncated || i.find("truncated event at byte offset") != std::string::npos;
  EXPECT_TRUE(truncated) << cut.issues.size();
  ASSERT_EQ(cut.conditions.size(), 2u);
  EXPECT_GE(cut.conditions[0].side[0].cycles, 9);
  EXPECT_LT(cut.conditions[1].side[0].cycles, analysis().conditions[1].side[0].cycles);
}

TEST(SessionAnalysis, MissingOrBadManifestIsAnErrorNamingThePathAndKey) {
  ASSERT_FALSE(session().empty());
  const fs::path dir = copy_session("analysis_manifest");
  const std::string manifest = bws_cli::slurp(dir / "manifest.json");
  fs::remove(dir / "manifest.json");
  try {
    analyze_session(dir.string());
    ADD_FAILURE() << "no error";
  } catch (const bws::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir / "manifest.json").string() + ": cannot open the session manifest"));
  }
  nlohmann::json m = nlohmann::json::parse(manifest);
  m["segments"][1]["end_s"] = "late";
  std::ofstream(dir / "manifest.json") << m.dump();
  try {
    analyze_session(dir.string());
    ADD_FAILURE() << "no error";
  } catch (const bws::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("manifest.json: key segments[1].end_s: expected a number, got string \"late\""));
  }
  EXPECT_THROW(analyze_session((dir / "nowhere").string()), bws::Error);
}

TEST(SessionAnalysis, AnUndecodableChannelIsOneIssueLineWithTheCount) {
  ASSERT_FALSE(session().empty());
  const fs::path dir = copy_session("analysis_undecodable");
  // Flip the first fingerprint byte of every BWS_TRUTH event (as a changed
  // message type would), walking the LCM records: sync, eventnum, timestamp,
  // channel length, data length (big-endian), channel, data.
  std::string log = bws_cli::slurp(dir / "events.lcmlog");
  auto be32 = [&](size_t at) {
    return static_cast<size_t>(static_cast<uint8_t>(log[at])) << 24 | static_cast<size_t>(static_cast<uint8_t>(log[at + 1])) << 16 |
           static_cast<size_t>(static_cast<uint8_t>(log[at + 2])) << 8 | static_cast<size_t>(static_cast<uint8_t>(log[at + 3]));
  };
  int flipped = 0;
  for (size_t at = 0; at + 28 <= log.size();) {
    const size_t channel = be32(at + 20), data = be32(at + 24);
    if (log.compare(at + 28, channel, "BWS_TRUTH") == 0 && channel == 9) {
      log[at + 28 + channel] = static_cast<char>(log[at + 28 + channel] ^ 0x5a);
      ++flipped;
    }
    at += 28 + channel + data;
  }
  ASSERT_GT(flipped, 1000);
  std::ofstream(dir / "events.lcmlog", std::ios::binary | std::ios::trunc) << log;
  const SessionAnalysis a = analyze_session(dir.string());
  int lines = 0;
  for (const auto& i : a.issues)
    if (i.find("cannot decode BWS_TRUTH") != std::string::npos) {
      ++lines;
      EXPECT_THAT(i, HasSubstr("(the first of " + std::to_string(flipped) + " undecodable BWS_TRUTH events)"));
    }
  EXPECT_EQ(lines, 1);
  ASSERT_EQ(a.conditions.size(), 2u);
  EXPECT_EQ(a.conditions[0].com_range_mm.n, 0);               // no truth: no CoM, no estimation error
  EXPECT_GT(a.conditions[0].side[0].hip_rom_deg.n, 8);       // the rest is unaffected
}
