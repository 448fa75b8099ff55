// `bws analyze` through the real binary: the per-condition table, the
// comparison table, output files, folder expansion and exit codes.
#include <gmock/gmock.h>

#include <nlohmann/json.hpp>

#include "session_fixture.hpp"

using namespace bws_analysis_test;
using bws_cli::run;
using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(AnalyzeCli, OneSessionPrintsTheConditionTableAndWritesTheAnalysis) {
  ASSERT_FALSE(session().empty());
  const fs::path out = scratch_dir("analyze_one");
  const auto r = run("analyze " + session().string() + " --out " + (out / "a.json").string() + " --csv " +
                     (out / "a.csv").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("session run-"));
  EXPECT_THAT(r.out, HasSubstr("\ncondition     strategy  speed_mps  hip_rom_deg_R  hip_rom_deg_L"));
  EXPECT_THAT(r.out, HasSubstr("\nconstant-0.8  constant  0.80 "));
  EXPECT_THAT(r.out, HasSubstr("\nvcha-0.8      vcha      0.80 "));
  const auto j = nlohmann::json::parse(bws_cli::slurp(out / "a.json"));
  EXPECT_EQ(j["format"], "bws-analysis/1");
  EXPECT_EQ(j["conditions"].size(), 2u);
  EXPECT_THAT(bws_cli::slurp(out / "a.csv"),
              StartsWith("session_id,subject,condition,strategy,speed_mps,support_ratio,beta,side,metric,mean,sd,n\n"));
}

TEST(AnalyzeCli, SeveralSessionsOrAFolderOfThemGiveTheAnovaTable) {
  ASSERT_FALSE(session().empty());
  const fs::path out = scratch_dir("analyze_many");
  ASSERT_FALSE(second_session().empty());
  // The folder holding a session expands to it.
  const auto r = run("analyze " + session().parent_path().string() + " " + second_session().string() +
                     " --by strategy,speed --no-curves --out " + (out / "c.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("2 sessions, factor strategy, by strategy,speed\n"));
  EXPECT_THAT(r.out, HasSubstr("stratum    metric"));
  EXPECT_THAT(r.out, HasSubstr("replicates  groups: mean±SD (n)"));
  EXPECT_THAT(r.out, HasSubstr("speed=0.8  hip_rom_deg.paretic"));
  EXPECT_THAT(r.out, HasSubstr("F(1,"));
  const auto j = nlohmann::json::parse(bws_cli::slurp(out / "c.json"));
  EXPECT_EQ(j["format"], "bws-comparison/1");
  EXPECT_EQ(j["sessions"].size(), 2u);
  EXPECT_EQ(j["strata"][0]["tests"][0]["replicates"], "cycles");  // one subject
}

// One session given twice, or with a copy of itself, is not two sessions:
// its cycles would count twice and every p value would shrink.
TEST(AnalyzeCli, ASessionGivenTwiceIsRefused) {
  ASSERT_FALSE(session().empty());
  auto r = run("analyze " + session().parent_path().string() + " " + session().string());
  EXPECT_EQ(r.code, 1);
  const std::string id = session().filename().string();
  EXPECT_THAT(r.err, HasSubstr("compare: session " + id + " is given twice ("));
  EXPECT_THAT(r.err, HasSubstr("): a copy of a session is not more data"));
  const fs::path copies = scratch_dir("analyze_copies");
  fs::copy(session(), copies / "a", fs::copy_options::recursive);
  fs::copy(session(), copies / "b", fs::copy_options::recursive);
  r = run("analyze " + copies.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("compare: session " + id + " is given twice ("));
}

TEST(AnalyzeCli, UsageAndInputErrorsHaveTheirExitCodes) {
  ASSERT_FALSE(session().empty());
  auto r = run("analyze");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("bws analyze: missing SESSION..."));
  r = run("analyze " + session().string() + " --by colour");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--by: unknown key 'colour' (strategy, speed, support_ratio, subject)"));
  r = run("analyze /nonexistent/session");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "bws analyze: /nonexistent/session: no such session folder\n");
  const fs::path empty = scratch_dir("analyze_empty");
  r = run("analyze " + empty.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("no session folders inside (no manifest.json)"));
  r = run("analyze --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("--by K1,K2"));
}
