// Message types, channel table and the generated CSV writers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bws/channels.hpp"
#include "bws/harness_force_t.hpp"
#include "bws/csv.hpp"
#include "bws/pattern.hpp"
#include "bws/texts.hpp"
#include "core/rng.hpp"
#include "msgs/csv_format.hpp"

namespace {

std::string fmt_double(double v) {
  std::string s;
  bws::csv::put_double(s, v);
  return s;
}

std::string quoted(const std::string& v) {
  std::string s;
  bws::csv::put_string(s, v);
  return s;
}

// Cells in one CSV line, honouring RFC 4180 quotes.
int count_cells(const std::string& line) {
  int cells = 1;
  bool in_quotes = false;
  for (char c : line) {
    if (c == '"') in_quotes = !in_quotes;
    if (c == ',' && !in_quotes) ++cells;
  }
  return cells;
}

// LCM 1.3.1 decodes doubles through an int64_t* (a strict-aliasing
// violation): built with GCC -O3 and strict aliasing, this read force_n back
// as 0. engine/msgs builds everything that uses the types with
// -fno-strict-aliasing; this test fails without it.
TEST(LcmTypes, DoublesSurviveAnEncodeDecodeRoundTrip) {
  bws::harness_force_t f{};
  f.utime = 1;
  f.force_n = 321.5;
  f.raw_counts = -7;
  std::vector<uint8_t> buf(static_cast<size_t>(f.getEncodedSize()));
  ASSERT_EQ(f.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  bws::harness_force_t g{};
  ASSERT_EQ(g.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(g.utime, 1);
  EXPECT_EQ(g.force_n, 321.5);
  EXPECT_EQ(g.raw_counts, -7);
}

TEST(CsvFormat, DoublesAreShortestRoundTrip) {
  EXPECT_EQ(fmt_double(0.1), "0.1");
  EXPECT_EQ(fmt_double(1.5), "1.5");
  EXPECT_EQ(fmt_double(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(fmt_double(-0.0), "-0");
  EXPECT_EQ(fmt_double(1e-300), "1e-300");
  EXPECT_EQ(fmt_double(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(fmt_double(std::numeric_limits<double>::quiet_NaN()), "nan");
  std::string f;
  bws::csv::put_float(f, 0.1f);
  EXPECT_EQ(f, "0.1");  // shortest for the float, not the widened double 0.100000001490116
}

TEST(CsvFormat, RandomDoublesParseBackToTheSameBits) {
  bws::Rng rng(20240131);
  for (int i = 0; i < 20000; ++i) {
    const double v = rng.normal(0.0, 1.0) * std::pow(10.0, rng.uniform(-30.0, 30.0));
    const std::string s = fmt_double(v);
    const double back = std::strtod(s.c_str(), nullptr);
    ASSERT_EQ(std::memcmp(&v, &back, sizeof v), 0) << s;
  }
}

TEST(CsvFormat, IntegersBooleansAndQuoting) {
  std::string s;
  bws::csv::put_int(s, std::numeric_limits<int64_t>::min());
  s += ',';
  bws::csv::put_int(s, int8_t{-7});  // int8 as a number, never as a character
  s += ',';
  bws::csv::put_bool(s, 1);
  bws::csv::put_bool(s, 0);
  EXPECT_EQ(s, "-9223372036854775808,-7,10");
  EXPECT_EQ(quoted("plain text"), "plain text");
  EXPECT_EQ(quoted("a,b"), "\"a,b\"");
  EXPECT_EQ(quoted("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(quoted("two\nlines"), "\"two\nlines\"");
}

// The generated rows reserve kMax*Chars per cell up front (csv_format.hpp):
// the widest values of each kind must fit those bounds exactly.
TEST(CsvFormat, TheWidestCellsFitTheirReservedWidths) {
  const double widest_double[] = {-2.2250738585072014e-308, -1.7976931348623157e+308};
  for (double v : widest_double) EXPECT_EQ(fmt_double(v).size(), bws::csv::kMaxDoubleChars) << fmt_double(v);
  std::string f;
  bws::csv::put_float(f, -1.00000075e-36f);  // the widest of all 2^32 floats (searched)
  EXPECT_EQ(f.size(), bws::csv::kMaxFloatChars) << f;
  std::string i;
  bws::csv::put_int(i, std::numeric_limits<int64_t>::min());
  EXPECT_EQ(i.size(), bws::csv::kMaxIntChars);
}

// A row with every cell at its widest, after text already in the buffer:
// nothing is cut, and the earlier text is kept.
TEST(Csv, ARowOfTheWidestValuesIsWhole) {
  bws::imu_sample_t m{};
  m.utime = m.device_time_us = m.receive_time_us = std::numeric_limits<int64_t>::min();
  m.sequence = std::numeric_limits<int32_t>::min();
  m.sensor_id = -128;
  for (double& q : m.q_ws) q = -2.2250738585072014e-308;
  for (double& g : m.gyro_radps) g = -1.7976931348623157e+308;
  for (double& a : m.accel_mps2) a = std::numeric_limits<double>::quiet_NaN();
  m.status = std::numeric_limits<int32_t>::min();
  std::string out = "previous line\n";
  bws::csv::Csv<bws::imu_sample_t>::row(out, m);
  EXPECT_EQ(out,
            "previous line\n-9223372036854775808,-9223372036854775808,-9223372036854775808,-2147483648,-128,"
            "-2.2250738585072014e-308,-2.2250738585072014e-308,-2.2250738585072014e-308,-2.2250738585072014e-308,"
            "-1.7976931348623157e+308,-1.7976931348623157e+308,-1.7976931348623157e+308,nan,nan,nan,-2147483648\n");
}

// Text cells grow the row by what they need, quoted where RFC 4180 says.
TEST(Csv, ARowWithTextCellsQuotesAndKeepsLongText) {
  bws::protocol_event_t e{};
  e.utime = 12;
  e.phase_index = -1;
  e.phase = "warm-up, \"slow\"";
  e.kind = 5;
  e.text = std::string(5000, 'x');
  std::string out;
  bws::csv::Csv<bws::protocol_event_t>::row(out, e);
  EXPECT_EQ(out, "12,-1,\"warm-up, \"\"slow\"\"\",5," + std::string(5000, 'x') + "\n");
}

TEST(Csv, HeaderTakesFieldNamesWithUnits) {
  std::string h;
  bws::csv::Csv<bws::gait_event_t>::header(h);
  EXPECT_EQ(h, "utime_us,side,kind,t_s,cycle_index\n");
  h.clear();
  bws::csv::Csv<bws::joint_angles_t>::header(h);
  EXPECT_EQ(h.rfind("utime_us,hip_deg_0_0,hip_deg_0_1,hip_deg_0_2,hip_deg_1_0,", 0), 0u) << h;
  EXPECT_NE(h.find(",knee_deg_1_2,valid_0,valid_1\n"), std::string::npos) << h;
  EXPECT_EQ(bws::csv::Csv<bws::joint_angles_t>::kColumns, 1 + 6 + 6 + 2);
  EXPECT_EQ(bws::csv::Csv<bws::com_prediction_t>::kColumns, 6 + 100 + 99);
}

TEST(Csv, RowOfKnownValues) {
  bws::gait_event_t e{};
  e.utime = 1500000;
  e.side = bws::gait_event_t::SIDE_LEFT;
  e.kind = bws::gait_event_t::KIND_TOE_OFF;
  e.t_s = 1.49;
  e.cycle_index = 3;
  std::string r;
  bws::csv::Csv<bws::gait_event_t>::row(r, e);
  EXPECT_EQ(r, "1500000,1,1,1.49,3\n");

  bws::protocol_event_t p{};
  p.utime = 7;
  p.phase_index = 0;
  p.phase = "warm-up";
  p.kind = bws::protocol_event_t::KIND_MARK;
  p.text = "speed 0.8, r=0.3";
  r.clear();
  bws::csv::Csv<bws::protocol_event_t>::row(r, p);
  EXPECT_EQ(r, "7,0,warm-up,2,\"speed 0.8, r=0.3\"\n");
}

// For every channel's type: the pattern survives encode/decode unchanged, and
// its CSV row has exactly as many cells as the header, and is reproducible.
template <class Msg>
void check_type(const char* channel) {
  SCOPED_TRACE(channel);
  EXPECT_STREQ(bws::channel_of_v<Msg>, channel);
  for (int64_t k = 0; k < 3; ++k) {
    Msg a{};
    bws::msgs_pattern::fill(a, k);
    std::vector<uint8_t> buf(static_cast<size_t>(a.getEncodedSize()));
    ASSERT_EQ(a.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
    Msg b{};
    ASSERT_EQ(b.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
    std::vector<uint8_t> again(buf.size());
    b.encode(again.data(), 0, static_cast<int>(again.size()));
    EXPECT_EQ(buf, again);

    std::string header, row, row2;
    bws::csv::Csv<Msg>::header(header);
    bws::csv::Csv<Msg>::row(row, a);
    bws::csv::Csv<Msg>::row(row2, b);
    EXPECT_EQ(row, row2);
    EXPECT_EQ(count_cells(header), bws::csv::Csv<Msg>::kColumns);
    EXPECT_EQ(count_cells(row), bws::csv::Csv<Msg>::kColumns) << row;
    EXPECT_EQ(row.rfind(std::to_string(1000 * k + 1) + ",", 0), 0u);  // utime first
  }
}

TEST(Messages, EveryTypeRoundTripsAndHasACsvRow) {
#define BWS_CHECK(CH, T) check_type<bws::T>(#CH);
  BWS_FOR_EACH_CHANNEL(BWS_CHECK)
#undef BWS_CHECK
}

TEST(Channels, TheDesignedSetOneTypeEach) {
  const std::set<std::string> expected = {
      "BWS_IMU",       "BWS_JOINTS",     "BWS_GAIT_EVENT", "BWS_GAIT_CYCLE", "BWS_COM_PREDICTION",
      "BWS_LIFT_CMD",  "BWS_LIFT_STATE", "BWS_LIFT_PLAN",  "BWS_TREADMILL",  "BWS_FORCE",
      "BWS_FOOT",      "BWS_PROTOCOL",   "BWS_SAFETY",     "BWS_TRUTH",      "BWS_LOOP",
      "BWS_REQUEST",   "BWS_CONSOLE",    "BWS_GAINS"};
  std::set<std::string> got, types;
  for (const auto& c : bws::channels::kAll) {
    got.insert(std::string(c.channel));
    types.insert(std::string(c.type_name));
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(types.size(), expected.size());
  EXPECT_STREQ(bws::channel_of_v<bws::imu_sample_t>, "BWS_IMU");
  EXPECT_STREQ(bws::channel_of_v<bws::lift_command_t>, "BWS_LIFT_CMD");
  EXPECT_STREQ(bws::channel_of_v<bws::truth_t>, "BWS_TRUTH");
}

TEST(Channels, EveryLcmFileIsInTheTable) {
  const char* src = std::getenv("BWS_SOURCE_DIR");
  if (src == nullptr) GTEST_SKIP() << "BWS_SOURCE_DIR not set";
  std::set<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(src) + "/engine/msgs")) {
    if (e.path().extension() == ".lcm") files.insert(e.path().stem().string());
  }
  std::set<std::string> types;
  for (const auto& c : bws::channels::kAll) types.insert(std::string(c.type_name));
  EXPECT_EQ(files, types);
}

TEST(Messages, ImuStatusFlagsAreDistinctBits) {
  const int32_t flags[] = {bws::imu_sample_t::STATUS_DROPPED, bws::imu_sample_t::STATUS_DUPLICATE,
                           bws::imu_sample_t::STATUS_NON_UNIT, bws::imu_sample_t::STATUS_NAN,
                           bws::imu_sample_t::STATUS_STALE};
  int32_t all = 0;
  for (int32_t f : flags) {
    EXPECT_EQ(f & (f - 1), 0) << f;  // one bit
    EXPECT_EQ(all & f, 0) << f;      // not reused
    all |= f;
  }
}

TEST(Texts, LcmEncodesAStringOnlyUpToItsFirstNul) {
  // The reason texts::encodable exists: lcm-gen's C++ sizes the field by
  // size() but writes it up to the NUL, so the bytes do not decode.
  bws::protocol_event_t m{};
  m.phase = "run";
  m.text = std::string("before") + '\0' + "after";
  std::vector<uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_LT(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
}

TEST(Texts, AMessageWhoseTextsHoldANulEncodesWithTheNulsEscaped) {
  bws::protocol_event_t m{};
  m.utime = 7;
  m.phase = std::string("a") + '\0';
  m.text = std::string("x") + '\0' + '\0' + "y";
  std::optional<bws::protocol_event_t> copy;
  const bws::protocol_event_t& e = bws::texts::encodable(m, copy);
  ASSERT_TRUE(copy.has_value());
  std::vector<uint8_t> bytes(static_cast<std::size_t>(e.getEncodedSize()));
  ASSERT_EQ(e.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  bws::protocol_event_t back{};
  ASSERT_EQ(back.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  EXPECT_EQ(back.utime, 7);
  EXPECT_EQ(back.phase, "a\\x00");
  EXPECT_EQ(back.text, "x\\x00\\x00y");
  EXPECT_EQ(m.text.size(), 4u);  // the given message is left as it was

  // Without a NUL (and for types without strings) the message itself is used.
  bws::protocol_event_t plain{};
  plain.text = "fine";
  std::optional<bws::protocol_event_t> none;
  EXPECT_EQ(&bws::texts::encodable(plain, none), &plain);
  EXPECT_FALSE(none.has_value());
  bws::harness_force_t f{};
  std::optional<bws::harness_force_t> no_copy;
  EXPECT_EQ(&bws::texts::encodable(f, no_copy), &f);
}

}  // namespace
