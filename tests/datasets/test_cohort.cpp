// Cohort generator: determinism (same seed -> same bytes, whatever the thread
// count), composition, and the pairs' consistency with the subjects drawn.
#include "core/error.hpp"
#include "datasets/cohort.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>

namespace bws::datasets {
namespace {

CohortOptions tiny() {
  CohortOptions o;
  o.healthy = 1;
  o.lovett_iii = 0;
  o.lovett_iv = 1;
  o.first_subject_id = 20;
  o.speeds = {0.8, 1.4};
  o.cycles_per_speed = 4;
  o.seed = 5;
  return o;
}

std::vector<char> file_bytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Cohort, SameSeedSameBytes) {
  CohortOptions o = tiny();
  int calls = 0, last = 0;
  const auto a = make_cohort(o, [&](int done, int total) {
    ++calls;
    last = done;
    EXPECT_EQ(total, 4);
  });
  EXPECT_EQ(calls, 4);
  EXPECT_EQ(last, 4);
  o.threads = 1;
  const auto b = make_cohort(o);
  const std::string pa = ::testing::TempDir() + "bws_cohort_a.bwsds", pb = ::testing::TempDir() + "bws_cohort_b.bwsds";
  estimation::save_dataset(pa, a);
  estimation::save_dataset(pb, b);
  EXPECT_EQ(file_bytes(pa), file_bytes(pb));
  o.seed = 6;
  const auto c = make_cohort(o);
  estimation::save_dataset(pb, c);
  EXPECT_NE(file_bytes(pa), file_bytes(pb));
}

TEST(Cohort, CompositionAndPairs) {
  const CohortOptions o = tiny();
  const auto subjects = draw_subjects(o);
  ASSERT_EQ(subjects.size(), 2u);
  EXPECT_EQ(subjects[0].id, 20);
  EXPECT_EQ(subjects[0].profile, estimation::SubjectProfile::Healthy);
  EXPECT_EQ(subjects[1].profile, estimation::SubjectProfile::HemiplegicIV);
  EXPECT_NE(subjects[1].source_side, subjects[1].paretic_side);
  const auto d = make_cohort(o);
  ASSERT_EQ(d.pairs.size(), 2u * 2u * 4u);
  for (size_t i = 0; i < d.pairs.size(); ++i) {
    const auto& p = d.pairs[i];
    const auto& s = subjects[i / 8];
    EXPECT_EQ(p.subject, s.id);
    EXPECT_EQ(p.profile, s.profile);
    EXPECT_EQ(p.side, static_cast<uint8_t>(index(s.source_side)));
    EXPECT_FLOAT_EQ(p.speed_mps, static_cast<float>(o.speeds[(i / 4) % 2]));
    EXPECT_FLOAT_EQ(p.height_m, static_cast<float>(s.body.height_m));
    if (i % 4) {
      EXPECT_EQ(p.cycle, d.pairs[i - 1].cycle + 1);  // consecutive pairs
    }
    // CoM above the belt stays within leg length -10 cm .. +2 cm (it can
    // exceed standing hip height a little: heel rocker, pelvis list).
    for (float c : p.com_next) {
      EXPECT_LE(c * s.body.height_m, s.body.leg_ratio * s.body.height_m + 0.02);
      EXPECT_GE(c * s.body.height_m, s.body.leg_ratio * s.body.height_m - 0.10);
    }
  }
  const auto h = nlohmann::json::parse(d.header_json);
  EXPECT_EQ(h["subjects"].size(), 2u);
  EXPECT_EQ(h["options"]["seed"], 5);
  EXPECT_NO_THROW(estimation::validate(d, "cohort"));
}

TEST(Cohort, BadOptions) {
  CohortOptions o = tiny();
  o.speeds = {2.5};
  try {
    make_cohort(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cohort options: speed 2.500000 m/s is outside the walker's 0.4 .. 1.8 m/s");
  }
}

}  // namespace
}  // namespace bws::datasets
