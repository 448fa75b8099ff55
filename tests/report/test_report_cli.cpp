// `bws report` as a user runs it: analysis files in both formats, a session
// folder, and the error shapes (usage -> 2, runtime -> 1, one line naming the file).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/compare.hpp"
#include "integration/cli_runner.hpp"
#include "report/fixture.hpp"
#include "support/temp_dir.hpp"

using namespace bws_cli;
using ::testing::HasSubstr;

TEST(ReportCli, UsageErrorsExitTwo) {
  const CliResult none = run("report");
  EXPECT_EQ(none.code, 2);
  EXPECT_THAT(none.err, HasSubstr("bws report"));
  const CliResult bad = run("report a b");
  EXPECT_EQ(bad.code, 2);
  const CliResult help = run("report --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_THAT(help.out, HasSubstr("--out FILE.html"));
}

TEST(ReportCli, MissingInputNamesIt) {
  const CliResult r = run("report /nonexistent/session-x");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws report: /nonexistent/session-x: no such session folder or analysis file\n");
}

TEST(ReportCli, WrongFormatAndBadJsonNameTheFile) {
  bws::test::TempDir tmp("bws-report-cli");
  const fs::path f = tmp.path() / "x.json";
  write(f, R"({"format": "bws-session/1"})");
  const CliResult r = run("report " + f.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(f.string() + ": \"format\" is 'bws-session/1', expected \"bws-analysis/1\""));
  write(f, "{\"format\": ");
  const CliResult j = run("report " + f.string());
  EXPECT_EQ(j.code, 1);
  EXPECT_THAT(j.err, HasSubstr(f.string() + ": not valid JSON"));
  const CliResult same = run("report " + f.string() + " --out " + f.string());
  EXPECT_EQ(same.code, 2);
  EXPECT_THAT(same.err, HasSubstr("would overwrite the analysis file"));
}

TEST(ReportCli, AnalysisAndComparisonFilesRenderNextToThemselves) {
  bws::test::TempDir tmp("bws-report-cli");
  const fs::path session = tmp.path() / "s";
  fs::create_directories(session);
  write(session / "manifest.json", R"({"software": {"name": "bws", "version": "1.2.3"}})");
  bws::test::write_log((session / "events.lcmlog").string());
  write(tmp.path() / "one.json", bws::analysis::to_json(bws::test::make_analysis(session.string())).dump());
  write(tmp.path() / "cmp.json", bws::analysis::to_json(bws::test::make_comparison()).dump());

  const CliResult a = run("report " + (tmp.path() / "one.json").string());
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out, (tmp.path() / "one.html").string() + "\n");
  const std::string html = slurp(tmp.path() / "one.html");
  EXPECT_THAT(html, HasSubstr("<title>bws report: run-test-seed1</title>"));
  EXPECT_THAT(html, HasSubstr("data-field=\"software\">bws 1.2.3</dd>"));
  EXPECT_THAT(html, HasSubstr("data-kind=\"lift\""));  // the log in the named session folder was read

  const fs::path out = tmp.path() / "sub.html";
  const CliResult c = run("report " + (tmp.path() / "cmp.json").string() + " --out " + out.string());
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(c.out, out.string() + "\n");
  EXPECT_THAT(slurp(out), HasSubstr("<title>bws comparison: strategy, speed</title>"));
}

TEST(ReportCli, SessionFolderIsAnalysedAndReportedInside) {
  bws::test::TempDir tmp("bws-report-cli");
  const CliResult sim = run("simulate --duration 20 --seed 4 --out " + tmp.path().string());
  ASSERT_EQ(sim.code, 0) << sim.err;
  fs::path session;
  for (const auto& e : fs::directory_iterator(tmp.path())) session = e.path();
  const CliResult r = run("report " + session.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, (session / "report.html").string() + "\n");
  const std::string html = slurp(session / "report.html");
  EXPECT_THAT(html, HasSubstr("data-kind=\"joint-hip\""));
  EXPECT_THAT(html, ::testing::Not(HasSubstr("NaN")));
  const CliResult again = run("report " + session.string() + " --out " + (tmp.path() / "again.html").string());
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(slurp(tmp.path() / "again.html"), html);  // deterministic
}
