// Refusal of implausible predictions, each with a message naming the field and index.
#include "motion/prediction_check.hpp"

#include "core/error.hpp"
#include "prediction_fixture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace bws::motion {
namespace {

using ::testing::HasSubstr;

std::string refusal(const com_prediction_t& p) {
  try {
    check_prediction(p, PredictionBand{});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PredictionCheck, AcceptsAPlausiblePrediction) {
  EXPECT_NO_THROW(check_prediction(test::make_prediction(3, 1.1), PredictionBand{}));
}

TEST(PredictionCheck, RefusesNonFiniteHeightNamingTheIndex) {
  auto p = test::make_prediction(12, 1.1);
  p.height_norm[37] = std::numeric_limits<double>::quiet_NaN();
  const std::string m = refusal(p);
  EXPECT_THAT(m, HasSubstr("cycle 12"));
  EXPECT_THAT(m, HasSubstr("height_norm[37]"));
  EXPECT_THAT(m, HasSubstr("not finite"));
  p.height_norm[37] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(refusal(p), HasSubstr("height_norm[37] = inf"));
}

TEST(PredictionCheck, RefusesImplausibleHeight) {
  auto p = test::make_prediction(4, 1.1);
  p.height_norm[80] = 0.9;  // CoM at 90 % of body height
  const std::string m = refusal(p);
  EXPECT_THAT(m, HasSubstr("height_norm[80] = 0.9"));
  EXPECT_THAT(m, HasSubstr("plausible band [0.35, 0.75]"));
}

TEST(PredictionCheck, RefusesBadTimeSteps) {
  auto p = test::make_prediction(5, 1.1);
  p.dt_s[5] = 0.0;
  EXPECT_THAT(refusal(p), HasSubstr("dt_s[5] = 0 is not positive"));
  p = test::make_prediction(5, 1.1);
  p.dt_s[98] = -0.01;
  EXPECT_THAT(refusal(p), HasSubstr("dt_s[98]"));
  p = test::make_prediction(5, 1.1);
  p.dt_s[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(refusal(p), HasSubstr("dt_s[0] = nan is not finite"));
  // Steps that do not add up to the duration (e.g. scaled to another cycle).
  p = test::make_prediction(5, 1.1);
  p.duration_s = 2.0;
  EXPECT_THAT(refusal(p), HasSubstr("dt_s sum"));
  // Steps that leave no closing step to point 0 of the next cycle.
  p = test::make_prediction(5, 1.0);
  for (double& d : p.dt_s) d = 1.0 / 99.0;
  EXPECT_THAT(refusal(p), HasSubstr("dt_s sum = 1 s does not match 0.99 * duration_s = 0.99 s"));
}

TEST(PredictionCheck, RefusesWrongCountsAndScalars) {
  const auto p = test::make_prediction(6, 1.1);
  std::vector<double> h(p.height_norm, p.height_norm + 100), dt(p.dt_s, p.dt_s + 99);
  try {
    check_prediction(h.data(), 99, dt.data(), 99, 1.1, 1.75, 6, PredictionBand{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("height_norm has 99 points, expected 100"));
  }
  try {
    check_prediction(h.data(), 100, dt.data(), 98, 1.1, 1.75, 6, PredictionBand{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("dt_s has 98 steps, expected 99"));
  }
  auto q = p;
  q.duration_s = 0.0;
  EXPECT_THAT(refusal(q), HasSubstr("duration_s = 0"));
  q = p;
  q.body_height_m = 17.5;  // cm typed as dm
  EXPECT_THAT(refusal(q), HasSubstr("body_height_m = 17.5 is outside"));
}

}  // namespace
}  // namespace bws::motion
