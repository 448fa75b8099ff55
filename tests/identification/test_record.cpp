// Bad input to identification: clear bws::Error messages naming the record, array and value.
#include "core/error.hpp"
#include "identification/gains.hpp"
#include "identification/identify.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace bws::identification {
namespace {

using ::testing::HasSubstr;

ResponseRecord flat_record(size_t n) {
  ResponseRecord r;
  r.name = "bench";
  for (size_t i = 0; i < n; ++i) {
    r.t_s.push_back(static_cast<double>(i) * 1e-3);
    r.commanded_position_m.push_back(1.45);
    r.commanded_velocity_mps.push_back(0.0);
    r.measured_position_m.push_back(1.45);
    r.measured_force_n.push_back(300.0);
  }
  return r;
}

std::string error_of(const ResponseRecord& r) {
  try {
    validate(r);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ResponseRecord, AValidRecordPasses) { EXPECT_NO_THROW(validate(flat_record(1000))); }

TEST(ResponseRecord, TooShort) {
  EXPECT_THAT(error_of(flat_record(100)),
              HasSubstr("identification record 'bench': too short: 100 samples, need at least 500"));
  ResponseRecord coarse = flat_record(600);
  for (size_t i = 0; i < coarse.t_s.size(); ++i) coarse.t_s[i] = static_cast<double>(i) * 1e-4;  // 60 ms
  EXPECT_THAT(error_of(coarse), HasSubstr("too short: 0.0599 s, need at least 0.5 s"));
}

TEST(ResponseRecord, NanSample) {
  ResponseRecord r = flat_record(1000);
  r.measured_force_n[417] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(error_of(r), HasSubstr("identification record 'bench': measured_force_n[417] (nan) is not finite"));
  ResponseRecord p = flat_record(1000);
  p.pelvis_height_m.assign(1000, 0.95);
  p.pelvis_height_m[3] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(error_of(p), HasSubstr("pelvis_height_m[3] (inf) is not finite"));
}

TEST(ResponseRecord, NonMonotonicTime) {
  ResponseRecord r = flat_record(1000);
  r.t_s[500] = r.t_s[499];
  EXPECT_THAT(error_of(r), HasSubstr("time is not increasing: t_s[500] (0.499) after t_s[499] (0.499)"));
}

TEST(ResponseRecord, NonUniformSampling) {
  ResponseRecord r = flat_record(1000);
  r.t_s[500] += 0.0004;
  EXPECT_THAT(error_of(r), HasSubstr("sampling is not uniform: t_s[500] - t_s[499] = 0.0014 s"));
}

TEST(ResponseRecord, ArraysOfDifferentLengths) {
  ResponseRecord r = flat_record(1000);
  r.commanded_velocity_mps.pop_back();
  EXPECT_THAT(error_of(r), HasSubstr("commanded_velocity_mps has 999 samples, t_s has 1000"));
  ResponseRecord p = flat_record(1000);
  p.pelvis_height_m.assign(10, 0.95);
  EXPECT_THAT(error_of(p), HasSubstr("pelvis_height_m has 10 samples, t_s has 1000"));
}

TEST(Identify, RefusesNoRecordsAndASlackHarness) {
  try {
    identify({});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("identification: no records"));
  }
  ResponseRecord slack = flat_record(1000);
  slack.measured_force_n.assign(1000, 5.0);
  try {
    identify_harness({slack}, IdentificationOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("only 0 taut harness samples (force >= 20 N), need at least 500"));
  }
  ResponseRecord bad = flat_record(1000);
  bad.t_s[10] = -1.0;
  EXPECT_THROW(identify({bad}), Error);
}

// A record that does not move (constant signals) identified "k 1000 N/m,
// rms residual 0" with exit 0; a sampling step of 1e300 s made Ceres fail
// and the gains came from the starting values.
TEST(Identify, RefusesRecordsThatDoNotExciteThePlantAndAbsurdSampling) {
  try {
    identify({flat_record(1000)});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("identification: the records do not excite the plant (commanded position spans 0 "
                                    "mm, need 1; measured force spans 0 N, need 1): record a step or a sine sweep"));
  }
  ResponseRecord slow = flat_record(1000);
  for (size_t i = 0; i < slow.t_s.size(); ++i) slow.t_s[i] = static_cast<double>(i) * 1e300;
  EXPECT_THAT(error_of(slow), HasSubstr("identification record 'bench': sampling step 1e+300 s is outside 0.0001 .. 0.1 s"));
}

TEST(Identify, RefusesBadOptions) {
  IdentificationOptions o;
  o.delay_scan_step_s = 0.0;
  try {
    identify({flat_record(1000)}, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("identification options: delay_scan_step_s (0) must be in (0, delay_scan_max_s]"));
  }
  o = IdentificationOptions{};
  o.substeps = 0;
  try {
    identify_lift({flat_record(1000)}, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("substeps (0) must be in [1, 100]"));
  }
}

TEST(DesignGains, RefusesBadTargetsAndModels) {
  IdentifiedPlant m;
  m.harness.stiffness_n_per_m = 8000;
  m.lift.bandwidth_hz = 15;
  GainTargets t;
  t.force_bandwidth_hz = -1.0;
  try {
    design_gains(m, t);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("design_gains: targets.force_bandwidth_hz (-1) must be positive and finite"));
  }
  t = GainTargets{};
  t.damping = 0.95;
  EXPECT_THROW(design_gains(m, t), Error);
  m.harness.stiffness_n_per_m = 0.0;
  try {
    design_gains(m, GainTargets{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("harness.stiffness_n_per_m (0)"));
  }
}

}  // namespace
}  // namespace bws::identification
