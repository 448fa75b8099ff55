// The HTML builder: what a session and a comparison report contain, escaping,
// determinism, and the lift trajectory read back from a log.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "report/fixture.hpp"
#include "report/lift_trace.hpp"
#include "report/report.hpp"
#include "support/temp_dir.hpp"

using namespace bws;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

// A session folder with a manifest and the synthetic log.
void make_session(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "manifest.json") << R"({"format": "bws-session/1", "software": {"name": "bws", "version": "9.8.7"},
    "model": {"id": "test@sha256:0"}})";
  test::write_log((dir / "events.lcmlog").string());
}

}  // namespace

TEST(ReportLiftTrace, WindowsAreTenSecondsInTheMiddleOfVchaConditions) {
  const auto w = report::representative_windows(test::make_analysis());
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].condition, "vcha-0.8 <&>\"");
  EXPECT_DOUBLE_EQ(w[0].start_s, 45.0);
  EXPECT_DOUBLE_EQ(w[0].end_s, 55.0);
  auto a = test::make_analysis();
  a.conditions[1].end_s = 44.0;  // shorter than 10 s: the whole condition
  const auto v = report::representative_windows(a);
  EXPECT_DOUBLE_EQ(v[0].start_s, 40.0);
  EXPECT_DOUBLE_EQ(v[0].end_s, 44.0);
}

TEST(ReportLiftTrace, ReadsDecimatedRecordedValuesAndPlacesPredictionsAtCycleStart) {
  test::TempDir tmp("bws-report");
  const std::string log = (tmp.path() / "events.lcmlog").string();
  test::write_log(log);
  const auto r = report::read_lift_traces(log, {{"vcha", 45.0, 55.0}}, 50.0);
  EXPECT_TRUE(r.issues.empty());
  ASSERT_EQ(r.traces.size(), 1u);
  const auto& t = r.traces[0];
  // 200 Hz recorded, 50 Hz kept: every 4th sample, 45.00 .. 55.00 s.
  ASSERT_EQ(t.measured_t_s.size(), 501u);
  ASSERT_EQ(t.commanded_t_s.size(), 501u);
  EXPECT_NEAR(t.measured_t_s[1] - t.measured_t_s[0], 0.02, 1e-9);
  for (size_t i = 0; i < t.measured_t_s.size(); ++i) {
    EXPECT_NEAR(t.commanded_m[i], test::commanded_z(t.commanded_t_s[i]), 1e-12);
    EXPECT_NEAR(t.measured_m[i], test::commanded_z(t.measured_t_s[i]) - 0.005, 1e-12);
  }
  // Cycles end on whole seconds; the prediction is made 20 ms later but its
  // cycle starts at the end of the previous one, so points sit on whole seconds.
  EXPECT_EQ(t.predictions, 12);  // cycles starting 44 s (ending at 45 s) .. 55 s
  ASSERT_FALSE(t.predicted_t_s.empty());
  EXPECT_NEAR(t.predicted_t_s.front(), 45.0, 1e-9);
  for (size_t i = 0; i < t.predicted_t_s.size(); ++i) {
    const double phase = t.predicted_t_s[i] - std::floor(t.predicted_t_s[i] + 1e-9);
    EXPECT_NEAR(t.predicted_m[i], 1.7 * (0.53 + 0.01 * std::sin(2 * test::kPi * phase)), 1e-9) << t.predicted_t_s[i];
  }
  // Offset: mean command 1.35 minus mean prediction 1.7 * 0.53 (whole cycles: the sines average out).
  EXPECT_NEAR(t.offset_m, 1.35 - 1.7 * 0.53, 1e-3);
}

TEST(ReportLiftTrace, MissingLogIsAnErrorNamingIt) {
  try {
    report::read_lift_traces("/nonexistent/events.lcmlog", {{"vcha", 0, 1}});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/events.lcmlog"));
  }
}

TEST(ReportLiftTrace, DamagedLogIsReportedNotThrown) {
  test::TempDir tmp("bws-report");
  const auto log = tmp.path() / "events.lcmlog";
  test::write_log(log.string());
  std::filesystem::resize_file(log, std::filesystem::file_size(log) - 7);  // cut the last event short
  const auto r = report::read_lift_traces(log.string(), {{"vcha", 45.0, 55.0}});
  ASSERT_EQ(r.issues.size(), 1u);
  EXPECT_THAT(r.issues[0], HasSubstr("truncated event at byte offset"));
  EXPECT_EQ(r.traces[0].measured_t_s.size(), 501u);  // the window is far from the cut
}

TEST(SessionReport, HeaderFiguresAndTables) {
  test::TempDir tmp("bws-report");
  make_session(tmp.path() / "s");
  const auto a = test::make_analysis((tmp.path() / "s").string());
  const auto ctx = report::read_session_context(a);
  EXPECT_EQ(ctx.software, "bws 9.8.7");
  EXPECT_EQ(ctx.model, "test@sha256:0");
  ASSERT_EQ(ctx.lift.traces.size(), 1u);
  const std::string html = report::render_session(a, ctx);

  EXPECT_THAT(html, HasSubstr("<title>bws report: run-test-seed1</title>"));
  EXPECT_THAT(html, HasSubstr("data-field=\"subject\">SIM-HEMI-01</dd>"));
  EXPECT_THAT(html, HasSubstr("data-field=\"body height\">1.70 m</dd>"));
  EXPECT_THAT(html, HasSubstr("data-field=\"paretic side\">right</dd>"));
  EXPECT_THAT(html, HasSubstr("data-field=\"software\">bws 9.8.7</dd>"));
  EXPECT_THAT(html, HasSubstr("data-field=\"protocol\">protocols/vcha_study.lua</dd>"));
  EXPECT_THAT(html, HasSubstr("data-field=\"outcome\">completed</dd>"));
  // Per condition: hip, knee, CoM, phases; the VCHA one also the lift; plus two overview figures.
  EXPECT_EQ(count(html, "data-kind=\"joint-hip\""), 2);
  EXPECT_EQ(count(html, "data-kind=\"joint-knee\""), 2);
  EXPECT_EQ(count(html, "data-kind=\"com-height\""), 2);
  EXPECT_EQ(count(html, "data-kind=\"phases\""), 2);
  EXPECT_EQ(count(html, "data-kind=\"lift\""), 1);
  EXPECT_EQ(count(html, "data-kind=\"com-overview\""), 1);
  EXPECT_EQ(count(html, "data-kind=\"phases-overview\""), 1);
  EXPECT_EQ(count(html, "<svg "), 11);
  // Metrics: the paretic side is side[0] (right), rounded to 0.1 deg; full value in data-mean.
  EXPECT_THAT(html, HasSubstr("data-condition=\"constant-0.8\" data-metric=\"hip_rom_deg\" data-side=\"paretic\" "
                              "data-mean=\"30.600000000\" data-sd=\"2.125000000\" data-n=\"20\">30.6 \u00b1 2.1 (n=20)</td>"));
  EXPECT_THAT(html, HasSubstr("data-metric=\"hip_rom_deg\" data-side=\"non-paretic\" data-mean=\"38.250000000\""));
  EXPECT_THAT(html, HasSubstr("data-metric=\"com_peak_difference_norm\" data-side=\"both\" data-mean=\"0.002500000\" "
                              "data-sd=\"0.000500000\" data-n=\"20\">0.0025 \u00b1 0.0005 (n=20)</td>"));
  EXPECT_THAT(html, HasSubstr("data-metric=\"estimation_max_error_mm\" data-side=\"both\" data-mean=\"7.500000000\" "
                              "data-sd=\"\" data-n=\"\">7.50</td>"));
  EXPECT_THAT(html, HasSubstr("data-metric=\"predictions\" data-side=\"both\" data-mean=\"19.000000000\" "
                              "data-sd=\"\" data-n=\"\">19</td>"));
  // Safety events and issues, escaped.
  EXPECT_THAT(html, HasSubstr("<td>IMU shank_l stale for 120 ms &lt;check&gt;</td>"));
  EXPECT_THAT(html, HasSubstr("<td>all IMUs fresh &amp; ok</td>"));
  EXPECT_THAT(html, HasSubstr("<li>example issue: 3 events skipped</li>"));
  EXPECT_THAT(html, HasSubstr("<h2>vcha-0.8 &lt;&amp;&gt;&quot;</h2>"));
  EXPECT_THAT(html, Not(HasSubstr("vcha-0.8 <&>")));
  EXPECT_THAT(html, Not(HasSubstr("NaN")));
  EXPECT_THAT(html, Not(HasSubstr("nan")));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("http://")));   // no external resources
  EXPECT_THAT(html, Not(HasSubstr("src=")));
  // Deterministic: the same inputs, read again, give the same bytes.
  EXPECT_EQ(html, report::render_session(a, report::read_session_context(a)));
}

TEST(SessionReport, WithoutSessionFolderSaysWhatIsMissing) {
  const auto a = test::make_analysis("/nonexistent/session");
  const auto ctx = report::read_session_context(a);
  ASSERT_EQ(ctx.notes.size(), 2u);
  EXPECT_THAT(ctx.notes[0], HasSubstr("/nonexistent/session/manifest.json: not found"));
  EXPECT_THAT(ctx.notes[1], HasSubstr("/nonexistent/session/events.lcmlog: not found: lift trajectory not shown"));
  const std::string html = report::render_session(a, ctx);
  EXPECT_EQ(count(html, "data-kind=\"lift\""), 0);
  EXPECT_THAT(html, HasSubstr("data-field=\"software\">unknown</dd>"));
  EXPECT_THAT(html, HasSubstr("events.lcmlog: not found: lift trajectory not shown</li>"));
}

TEST(SessionReport, NoPareticSideNamesSidesRightAndLeft) {
  auto a = test::make_analysis();
  a.paretic_side = "none";
  a.conditions[0].side[0].cycles = 0;
  a.conditions[0].side[0].hip_flexion_deg = analysis::Curve{};
  for (auto& v : a.conditions[0].side[0].hip_flexion_deg.mean) v = analysis::kNaN;
  for (auto& v : a.conditions[0].side[0].hip_flexion_deg.sd) v = analysis::kNaN;
  const std::string html = report::render_session(a, report::SessionContext{});
  EXPECT_THAT(html, HasSubstr("data-metric=\"cycles\" data-side=\"right\""));
  EXPECT_THAT(html, HasSubstr(">right (n=0)</text>"));  // legend says there were no cycles
  EXPECT_THAT(html, Not(HasSubstr("paretic (")));
  EXPECT_THAT(html, Not(HasSubstr("nan")));
}

TEST(ComparisonReport, AnovaTablesAndBarsPerMetricAndStratum) {
  const std::string html = report::render_comparison(test::make_comparison());
  EXPECT_THAT(html, HasSubstr("<title>bws comparison: strategy, speed</title>"));
  EXPECT_EQ(count(html, "data-kind=\"anova-bars\""), 4);
  EXPECT_EQ(count(html, "<table class=\"anova\""), 4);
  EXPECT_THAT(html, HasSubstr("<h2>Stratum: speed=0.8</h2>"));
  EXPECT_THAT(html, HasSubstr("F(1, 4) = 8.12, p = 0.046; replicates: subjects"));
  EXPECT_THAT(html, HasSubstr("F(1, 4) = n/a, p = n/a; replicates: cycles"));
  EXPECT_THAT(html, HasSubstr("data-metric=\"hip_rom_deg.paretic\" data-side=\"vcha\" data-mean=\"35.750000000\""));
  EXPECT_THAT(html, HasSubstr("36.0 (n=1)"));  // no SD with one replicate
  EXPECT_THAT(html, Not(HasSubstr("nan")));
  EXPECT_EQ(html, report::render_comparison(test::make_comparison()));
}

TEST(SessionReport, LongIssueListsAreCut) {
  auto a = test::make_analysis();
  a.issues.clear();
  for (int i = 0; i < 25; ++i) a.issues.push_back("issue " + std::to_string(i));
  const std::string html = report::render_session(a, report::SessionContext{});
  EXPECT_THAT(html, HasSubstr("<li>issue 19</li>"));
  EXPECT_THAT(html, Not(HasSubstr("<li>issue 20</li>")));
  EXPECT_THAT(html, HasSubstr("<li>\u2026 and 5 more (25 in all)</li>"));
}
