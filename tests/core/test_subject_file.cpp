// Subject file loader: the example file loads, and every refusal names the
// file, the key and the value.
#include "core/error.hpp"
#include "core/subject_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>

using namespace bws;
using ::testing::HasSubstr;
using nlohmann::json;

namespace {

const char* kValid = R"({
  "format": "bws-subject-1",
  "pseudonym": "SIM-HEMI-01",
  "height_m": 1.70,
  "leg_length_m": 0.90,
  "mass_kg": 70,
  "paretic_side": "right",
  "lovett": "III"
})";

std::string parse_error_text(const std::string& text) {
  try {
    parse_subject_file(text, "subj.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The valid subject with one edit applied; returns the error message ("" if it parsed).
std::string parse_error(const std::function<void(json&)>& edit) {
  json j = json::parse(kValid);
  edit(j);
  return parse_error_text(j.dump(2));
}

}  // namespace

TEST(SubjectFile, ExampleFileLoads) {
  const char* src = std::getenv("BWS_SOURCE_DIR");
  const std::string path = std::string(src ? src : ".") + "/protocols/subjects/sim-hemi-01.json";
  const SubjectFile s = load_subject_file(path);
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.pseudonym, "SIM-HEMI-01");
  EXPECT_NEAR(s.height_m, 1.70, 1e-12);
  EXPECT_NEAR(s.leg_length_m, 0.90, 1e-12);
  EXPECT_NEAR(s.mass_kg, 70.0, 1e-12);
  ASSERT_TRUE(s.paretic_side.has_value());
  EXPECT_EQ(*s.paretic_side, Side::Right);
  EXPECT_EQ(s.lovett, 3);
  EXPECT_STREQ(lovett_roman(s.lovett), "III");
}

TEST(SubjectFile, HealthySubjectNeedsNoLovett) {
  SubjectFile s = parse_subject_file(
      R"({"format":"bws-subject-1","pseudonym":"h_01","height_m":1.2,"leg_length_m":0.4,"mass_kg":30,"paretic_side":"none"})",
      "h.json");
  EXPECT_FALSE(s.paretic_side.has_value());
  EXPECT_EQ(s.lovett, 0);
  s = parse_subject_file(
      R"({"format":"bws-subject-1","pseudonym":"h_02","height_m":2.2,"leg_length_m":1.3,"mass_kg":200,"paretic_side":"none","lovett":null})",
      "h.json");
  EXPECT_FALSE(s.paretic_side.has_value());
  s = parse_subject_file(
      R"({"format":"bws-subject-1","pseudonym":"L","height_m":1.5,"leg_length_m":0.8,"mass_kg":50,"paretic_side":"left","lovett":"V"})",
      "l.json");
  EXPECT_EQ(*s.paretic_side, Side::Left);
  EXPECT_EQ(s.lovett, 5);
}

TEST(SubjectFile, NamesOfPeopleAreRefused) {
  EXPECT_EQ(parse_error([](json& j) { j["pseudonym"] = "John Smith"; }),
            "subj.json: pseudonym must match ^[A-Za-z0-9_-]{1,32}$ (no names of people), got \"John Smith\"");
  EXPECT_THAT(parse_error([](json& j) { j["pseudonym"] = ""; }), HasSubstr("pseudonym must match"));
  EXPECT_THAT(parse_error([](json& j) { j["pseudonym"] = std::string(33, 'a'); }), HasSubstr("(no names of people)"));
  EXPECT_THAT(parse_error([](json& j) { j["pseudonym"] = "Müller"; }), HasSubstr("pseudonym must match"));
  EXPECT_EQ(parse_error([](json& j) { j["pseudonym"] = std::string(32, 'a'); }), "");
  // A NUL (JSON \u0000) no longer ends the message; a long value is quoted cut short.
  EXPECT_EQ(parse_error([](json& j) { j["pseudonym"] = std::string("S\0X", 3); }),
            "subj.json: pseudonym must match ^[A-Za-z0-9_-]{1,32}$ (no names of people), got \"S\\x00X\"");
  EXPECT_THAT(parse_error([](json& j) { j["pseudonym"] = std::string(5000, 'a'); }),
              HasSubstr("got \"" + std::string(40, 'a') + "... (5000 bytes)\""));
}

TEST(SubjectFile, RangesNameKeyAndValue) {
  EXPECT_EQ(parse_error([](json& j) { j["height_m"] = 2.5; }), "subj.json: height_m (2.5) must lie within [1.2, 2.2]");
  EXPECT_EQ(parse_error([](json& j) { j["height_m"] = 1.19; }), "subj.json: height_m (1.19) must lie within [1.2, 2.2]");
  EXPECT_EQ(parse_error([](json& j) { j["leg_length_m"] = 0.3; }),
            "subj.json: leg_length_m (0.3) must lie within [0.4, 1.3]");
  EXPECT_EQ(parse_error([](json& j) {
              j["height_m"] = 1.25;
              j["leg_length_m"] = 1.3;
            }),
            "subj.json: leg_length_m (1.3) must be below height_m (1.25)");
  EXPECT_EQ(parse_error([](json& j) { j["mass_kg"] = 250; }), "subj.json: mass_kg (250) must lie within [30, 200]");
  EXPECT_EQ(parse_error([](json& j) { j["mass_kg"] = 29.9; }), "subj.json: mass_kg (29.9) must lie within [30, 200]");
  EXPECT_EQ(parse_error([](json& j) { j["height_m"] = "1.7"; }), "subj.json: height_m must be a number, got string \"1.7\"");
}

TEST(SubjectFile, SideAndLovett) {
  EXPECT_EQ(parse_error([](json& j) { j["paretic_side"] = "Right"; }),
            "subj.json: paretic_side must be \"right\", \"left\" or \"none\", got \"Right\"");
  EXPECT_EQ(parse_error([](json& j) { j.erase("lovett"); }),
            "subj.json: lovett is required when paretic_side is \"right\" (\"I\" .. \"V\")");
  EXPECT_EQ(parse_error([](json& j) { j["lovett"] = nullptr; }),
            "subj.json: lovett is required when paretic_side is \"right\" (\"I\" .. \"V\")");
  EXPECT_EQ(parse_error([](json& j) { j["lovett"] = "VI"; }),
            "subj.json: lovett must be one of \"I\", \"II\", \"III\", \"IV\", \"V\", got string \"VI\"");
  EXPECT_EQ(parse_error([](json& j) { j["lovett"] = 3; }),
            "subj.json: lovett must be one of \"I\", \"II\", \"III\", \"IV\", \"V\", got number 3");
  EXPECT_EQ(parse_error([](json& j) { j["paretic_side"] = "none"; }),
            "subj.json: lovett must be absent or null when paretic_side is \"none\", got string \"III\"");
}

TEST(SubjectFile, KeysAreStrict) {
  EXPECT_EQ(parse_error([](json& j) { j["hieght_m"] = 1.7; }),
            "subj.json: unknown key hieght_m (allowed: format, pseudonym, height_m, leg_length_m, mass_kg, "
            "paretic_side, lovett)");
  EXPECT_EQ(parse_error([](json& j) { j.erase("mass_kg"); }), "subj.json: missing key mass_kg");
  EXPECT_EQ(parse_error([](json& j) { j["format"] = "bws-subject-2"; }),
            "subj.json: format must be \"bws-subject-1\", got \"bws-subject-2\"");
  EXPECT_EQ(parse_error_text(R"({"format":"bws-subject-1","mass_kg":70,"mass_kg":71})"), "subj.json: duplicate key mass_kg");
  EXPECT_EQ(parse_error_text("[1, 2]"), "subj.json: a subject file is a JSON object, got array [1,2]");
}

// 100 000 nested brackets (200 kB) overflowed the stack when the value was
// printed for the message, and as many nested objects took 32 s.
TEST(SubjectFile, DeepNestingIsRefusedAtOnce) {
  EXPECT_EQ(parse_error_text(std::string(100000, '[') + std::string(100000, ']')),
            "subj.json: JSON nested deeper than 64 levels (at byte 64)");
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"a\":";
  objects += "1" + std::string(100000, '}');
  EXPECT_EQ(parse_error_text(objects), "subj.json: JSON nested deeper than 64 levels (at byte 320)");
  // Brackets inside strings are text, not depth.
  EXPECT_EQ(parse_error_text(R"({"format":"bws-subject-1","pseudonym":")" + std::string(200, '[') + R"("})"),
            "subj.json: missing key height_m");
}

TEST(SubjectFile, MalformedJsonNamesLineAndColumn) {
  const std::string text = "{\n  \"format\": \"bws-subject-1\",\n  \"height_m\": 1.7,,\n}";
  const std::string e = parse_error_text(text);
  EXPECT_THAT(e, HasSubstr("subj.json: JSON parse error at byte"));
  EXPECT_THAT(e, HasSubstr("line 3, column 19"));
}

TEST(SubjectFile, MissingFileIsNamed) {
  try {
    load_subject_file("/nonexistent/subject.json");
    FAIL() << "loaded a missing file";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/subject.json: cannot open subject file");
  }
}
