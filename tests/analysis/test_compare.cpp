// compare_sessions: the one-way ANOVA against a hand-computed textbook
// example, the replicates rule (subjects, else cycles), exact pooling, the
// grouping keys, and the comparison file.
#include <gmock/gmock.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <tuple>

#include "analysis/compare.hpp"
#include "core/error.hpp"

using namespace bws::analysis;
using ::testing::HasSubstr;

namespace {

// Three groups of six (a classic one-way ANOVA exercise), worked by hand:
//   means 5, 9, 10; grand mean 8
//   SS_between = 6 (3^2 + 1^2 + 2^2) = 84, df 2, MS 42
//   SS_within  = 16 + 24 + 28 = 68,        df 15, MS 4.5333
//   F = 42 / 4.5333 = 9.26471; for df1 = 2 the tail is closed-form:
//   p = (1 + 2F/15)^(-15/2) = 2.235294^(-7.5) = e^(-6.03278) = 0.0023988
const std::vector<std::vector<double>> kGroups = {{6, 8, 4, 5, 3, 4}, {8, 12, 9, 11, 6, 8}, {13, 9, 11, 8, 7, 12}};
const char* const kLevels[] = {"blend", "constant", "vcha"};
const double kF = 42.0 / (68.0 / 15.0);
const double kP = std::pow(1.0 + 2.0 * kF / 15.0, -7.5);

MeanSd stats(const std::vector<double>& v) {
  MeanSd m;
  m.n = static_cast<int>(v.size());
  double s = 0, ss = 0;
  for (double x : v) s += x;
  m.mean = s / m.n;
  for (double x : v) ss += (x - m.mean) * (x - m.mean);
  m.sd = m.n > 1 ? std::sqrt(ss / (m.n - 1)) : NAN;
  return m;
}

Condition condition(const std::string& strategy, double speed, const MeanSd& hip_rom) {
  Condition c;
  c.name = strategy;
  c.strategy = strategy;
  c.speed_mps = speed;
  c.side[0].hip_rom_deg = hip_rom;  // paretic = right
  return c;
}

SessionAnalysis session(const std::string& subject, std::vector<Condition> conditions) {
  SessionAnalysis s;
  s.session_id = "run-" + subject;
  s.subject = subject;
  s.paretic_side = "right";
  s.conditions = std::move(conditions);
  return s;
}

const AnovaResult& find(const Comparison& c, const std::string& metric, size_t stratum = 0) {
  for (const auto& t : c.strata.at(stratum).tests)
    if (t.metric == metric) return t;
  throw std::runtime_error("no test " + metric);
}

}  // namespace

TEST(Compare, HandComputedAnovaWithSubjectsAsReplicates) {
  EXPECT_NEAR(kP, 0.0023988, 1e-7);  // the closed form itself, against the value worked by hand
  std::vector<SessionAnalysis> sessions;
  // Each value is one subject's mean in one condition (one cycle each here).
  for (size_t g = 0; g < 3; ++g)
    for (size_t i = 0; i < 6; ++i)
      sessions.push_back(session("S" + std::to_string(g) + std::to_string(i),
                                 {condition(kLevels[g], 0.8, MeanSd{kGroups[g][i], NAN, 1})}));
  const Comparison c = compare_sessions(sessions, {"strategy", "speed"});
  ASSERT_EQ(c.strata.size(), 1u);
  EXPECT_EQ(c.strata[0].label, "speed=0.8");
  const AnovaResult& t = find(c, "hip_rom_deg.paretic");
  EXPECT_EQ(t.replicates, "subjects");
  EXPECT_EQ(t.unit, "deg");
  ASSERT_EQ(t.groups.size(), 3u);
  EXPECT_EQ(t.groups[1].level, "constant");
  EXPECT_NEAR(t.groups[1].value.mean, 9.0, 1e-12);
  EXPECT_NEAR(t.groups[1].value.sd, std::sqrt(24.0 / 5), 1e-12);
  EXPECT_EQ(t.groups[1].value.n, 6);
  EXPECT_EQ(t.groups[1].subjects, 6);
  EXPECT_EQ(t.df_between, 2);
  EXPECT_EQ(t.df_within, 15);
  EXPECT_NEAR(t.f, 9.264705882352942, 1e-9);
  EXPECT_NEAR(t.p, kP, 1e-9);
  // Metrics no condition has (n = 0) are not tested.
  EXPECT_THROW(find(c, "knee_rom_deg.paretic"), std::runtime_error);
}

TEST(Compare, OneSubjectPerGroupUsesCyclesAndPoolsConditionsExactly) {
  // One subject per strategy: replicates are cycles. Group "blend" comes from
  // two conditions (cycles {6,8,4} and {5,3,4}) that must pool to the group.
  const auto& a = kGroups[0];
  const std::vector<SessionAnalysis> sessions = {
      session("A", {condition("blend", 1.0, stats({a[0], a[1], a[2]})), condition("blend", 1.0, stats({a[3], a[4], a[5]}))}),
      session("B", {condition("constant", 1.0, stats(kGroups[1]))}),
      session("C", {condition("vcha", 1.04, stats(kGroups[2]))}),  // 1.04 m/s rounds to the 1.0 stratum
  };
  const Comparison c = compare_sessions(sessions, {"strategy", "speed"});
  ASSERT_EQ(c.strata.size(), 1u);
  EXPECT_EQ(c.strata[0].label, "speed=1.0");
  const AnovaResult& t = find(c, "hip_rom_deg.paretic");
  EXPECT_EQ(t.replicates, "cycles");
  EXPECT_NEAR(t.groups[0].value.mean, 5.0, 1e-12);
  EXPECT_NEAR(t.groups[0].value.sd, std::sqrt(16.0 / 5), 1e-12);
  EXPECT_EQ(t.groups[0].value.n, 6);
  EXPECT_EQ(t.groups[0].subjects, 1);
  EXPECT_NEAR(t.f, 9.264705882352942, 1e-9);
  EXPECT_NEAR(t.p, kP, 1e-9);
}

TEST(Compare, TwoGroupsMatchTheTTestAndOneGroupHasNoP) {
  // Two groups: F = t^2 of the pooled two-sample t-test. {1,2,3} vs {4,5,6}:
  // t = 3 / sqrt(1 * (2/3)) = 3.6742, F = 13.5, df (1, 4); p = 0.021312 (t-table).
  const std::vector<SessionAnalysis> sessions = {session("A", {condition("constant", 0.8, stats({1, 2, 3}))}),
                                                 session("B", {condition("vcha", 0.8, stats({4, 5, 6}))}),
                                                 session("C", {condition("vcha", 1.2, stats({4, 5, 6}))})};
  const Comparison c = compare_sessions(sessions, {"strategy", "speed"});
  ASSERT_EQ(c.strata.size(), 2u);
  const AnovaResult& t = find(c, "hip_rom_deg.paretic", 0);
  EXPECT_NEAR(t.f, 13.5, 1e-12);
  EXPECT_EQ(t.df_between, 1);
  EXPECT_EQ(t.df_within, 4);
  EXPECT_NEAR(t.p, 0.021312, 1e-5);
  const AnovaResult& one = find(c, "hip_rom_deg.paretic", 1);
  EXPECT_EQ(c.strata[1].label, "speed=1.2");
  EXPECT_EQ(one.groups.size(), 1u);
  EXPECT_TRUE(std::isnan(one.f));
  EXPECT_TRUE(std::isnan(one.p));
}

TEST(Compare, PareticSideSelectsTheLegAndSubjectKeyStratifies) {
  Condition c1 = condition("constant", 0.8, stats({1, 2}));
  c1.side[1].hip_rom_deg = stats({10, 12});
  SessionAnalysis left = session("L", {c1});
  left.paretic_side = "left";
  const Comparison c = compare_sessions({left}, {"strategy", "subject"});
  EXPECT_EQ(c.strata[0].label, "subject=L");
  EXPECT_NEAR(find(c, "hip_rom_deg.paretic").groups[0].value.mean, 11.0, 1e-12);
  EXPECT_NEAR(find(c, "hip_rom_deg.non_paretic").groups[0].value.mean, 1.5, 1e-12);
}

TEST(Compare, BadKeysAndNoSessionsAreErrors) {
  const std::vector<SessionAnalysis> one = {session("A", {condition("constant", 0.8, stats({1, 2}))})};
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const bws::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message([&] { compare_sessions(one, {"colour"}); }),
              HasSubstr("unknown grouping key 'colour' (strategy, speed, support_ratio, subject)"));
  EXPECT_THAT(message([&] { compare_sessions(one, {"speed", "speed"}); }), HasSubstr("grouping key 'speed' given twice"));
  EXPECT_THAT(message([&] { compare_sessions({}, {"strategy"}); }), HasSubstr("no sessions to compare"));
}

TEST(Compare, ComparisonFileRoundTripsAndNamesBadKeys) {
  std::vector<SessionAnalysis> sessions;
  for (size_t g = 0; g < 3; ++g)
    for (size_t i = 0; i < 2; ++i)
      sessions.push_back(session("S" + std::to_string(g) + std::to_string(i),
                                 {condition(kLevels[g], 0.8, MeanSd{kGroups[g][i], NAN, 1})}));
  const nlohmann::json j = to_json(compare_sessions(sessions, {"strategy"}));
  EXPECT_EQ(j["format"], "bws-comparison/1");
  EXPECT_EQ(to_json(comparison_from_json(nlohmann::json::parse(j.dump()), "c.json")), j);
  nlohmann::json bad = j;
  bad["strata"][0]["tests"][0]["groups"][1]["value"]["n"] = -3;
  try {
    comparison_from_json(bad, "c.json");
    ADD_FAILURE() << "no error";
  } catch (const bws::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.json: key strata[0].tests[0].groups[1].value.n: expected a count (integer >= 0), got"));
  }
  for (const auto& [key, value, text] : {std::tuple{"p", 1.5, "key strata[0].tests[0].p: expected a p value in 0..1 or null, got number 1.5"},
                                         std::tuple{"f", -3.0, "key strata[0].tests[0].f: expected an F statistic (>= 0) or null, got number -3"}}) {
    bad = j;
    bad["strata"][0]["tests"][0][key] = value;
    try {
      comparison_from_json(bad, "c.json");
      ADD_FAILURE() << "no error for " << key;
    } catch (const bws::Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(text));
    }
  }
}
