#include "core/error.hpp"
#include "kinematics/mounting_file.hpp"

#include <gtest/gtest.h>

using namespace bws;

namespace {

std::string error_of(const std::string& text) {
  try {
    kinematics::parse_mounting_json(text, "m.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

const char* kPaper =
    R"({"pelvis":"+x,+z,-y","thigh_r":"+z,-y,+x","shank_r":"+z,-y,+x","thigh_l":"+z,+y,-x","shank_l":"+z,+y,-x"})";

}  // namespace

TEST(MountingFile, RoundTripsThePaperDefault) {
  const MountingConfig m = kinematics::parse_mounting_json(kPaper, "m.json");
  const MountingConfig d = MountingConfig::paper_default();
  for (int k = 0; k < kNumSegments; ++k) EXPECT_NEAR(m.sensor[k].q_sb.angularDistance(d.sensor[k].q_sb), 0.0, 1e-12);
  const MountingConfig back = kinematics::parse_mounting_json(kinematics::mounting_json(m), "again");
  for (int k = 0; k < kNumSegments; ++k) EXPECT_NEAR(back.sensor[k].q_sb.angularDistance(d.sensor[k].q_sb), 0.0, 1e-12);
}

TEST(MountingFile, ErrorsNameTheFileAndTheSensor) {
  EXPECT_EQ(error_of(R"({"pelvis":"+x,+z,-y"})"), "m.json: sensor 'thigh_r' is missing");
  EXPECT_EQ(error_of(R"([1,2])"), "m.json: expected a JSON object naming the five sensors");
  std::string bad = kPaper;
  bad.replace(bad.find("+z,-y,+x"), 8, "+z,-y,-x");
  EXPECT_EQ(error_of(bad), "m.json: sensor 'thigh_r': mounting '+z,-y,-x': axes form a left-handed frame");
  std::string extra = kPaper;
  extra.insert(1, R"("foot_r":"+x,+y,+z",)");
  EXPECT_EQ(error_of(extra),
            "m.json: unknown sensor 'foot_r' (expected pelvis, thigh_r, shank_r, thigh_l, shank_l)");
  EXPECT_EQ(error_of(R"({"pelvis": 3})").substr(0, 28), "m.json: sensor 'pelvis' must");
  EXPECT_EQ(error_of("{\"pelvis\": ").substr(0, 35), "m.json: not valid JSON at byte 12 (");
}
