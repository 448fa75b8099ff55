// export_csv / export_mot on hand-built logs: rows equal the generated CSV
// writers, samples not valid on both sides are left out of the .mot, unknown
// channels and damage are reported, not exported.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <fstream>
#include <sstream>
#include <string>

#include "bws/csv.hpp"
#include "bws/pattern.hpp"
#include "core/error.hpp"
#include "msgs/csv_format.hpp"
#include "session/capture/log_export.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

void be(std::string& out, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}

template <class Msg>
void put(std::string& log, int64_t num, const char* channel, const Msg& m) {
  std::string payload(static_cast<size_t>(m.getEncodedSize()), '\0');
  m.encode(payload.data(), 0, static_cast<int>(payload.size()));
  be(log, 0xEDA1DA01u, 4);
  be(log, static_cast<uint64_t>(num), 8);
  be(log, static_cast<uint64_t>(m.utime), 8);
  be(log, std::string(channel).size(), 4);
  be(log, payload.size(), 4);
  log += channel;
  log += payload;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bws::joint_angles_t joints(int k, bool valid_r, bool valid_l) {
  bws::joint_angles_t j{};
  bws::msgs_pattern::fill(j, k);
  j.utime = 1000000 + 10000 * k + 7;  // 1.010007 s, ...: the microseconds must survive
  j.valid[0] = valid_r;
  j.valid[1] = valid_l;
  return j;
}

}  // namespace

TEST(LogExport, CsvRowsAreTheGeneratedWritersAndUnknownChannelsAreNotes) {
  bws::test::TempDir d;
  std::string log, want_j, want_f;
  bws::csv::Csv<bws::joint_angles_t>::header(want_j);
  bws::csv::Csv<bws::harness_force_t>::header(want_f);
  for (int k = 0; k < 4; ++k) {
    const auto j = joints(k, true, k != 2);
    put(log, 2 * k, "BWS_JOINTS", j);
    bws::csv::Csv<bws::joint_angles_t>::row(want_j, j);
    bws::harness_force_t f{};
    bws::msgs_pattern::fill(f, k);
    put(log, 2 * k + 1, "BWS_FORCE", f);
    bws::csv::Csv<bws::harness_force_t>::row(want_f, f);
  }
  bws::harness_force_t stray{};
  put(log, 8, "OTHER", stray);
  std::ofstream(d.path() / "x.lcmlog", std::ios::binary) << log;
  const auto r = bws::capture::export_csv((d.path() / "x.lcmlog").string(), (d.path() / "out").string());
  EXPECT_TRUE(r.issues.empty());
  EXPECT_EQ(r.notes, std::vector<std::string>{"unknown channel 'OTHER' (1 event)"});
  EXPECT_EQ(r.rows, 8);
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_EQ(slurp(d.path() / "out" / "BWS_JOINTS.csv"), want_j);
  EXPECT_EQ(slurp(d.path() / "out" / "BWS_FORCE.csv"), want_f);
  EXPECT_FALSE(fs::exists(d.path() / "out" / "OTHER.csv"));
}

TEST(LogExport, MotLeavesOutSamplesNotValidOnBothSides) {
  bws::test::TempDir d;
  std::string log;
  put(log, 0, "BWS_JOINTS", joints(0, true, true));
  put(log, 1, "BWS_JOINTS", joints(1, false, true));
  put(log, 2, "BWS_JOINTS", joints(2, true, false));
  put(log, 3, "BWS_JOINTS", joints(3, true, true));
  std::ofstream(d.path() / "x.lcmlog", std::ios::binary) << log;
  const fs::path out = d.path() / "sub" / "j.mot";
  const auto r = bws::capture::export_mot((d.path() / "x.lcmlog").string(), out.string(), "S01");
  EXPECT_EQ(r.rows, 2);
  EXPECT_EQ(r.skipped_rows, 2);
  const std::string text = slurp(out);
  std::string want = "S01\nversion=1\nnRows=2\nnColumns=13\ninDegrees=yes\nendheader\ntime";
  for (const auto& c : bws::capture::mot_columns()) want += "\t" + c;
  want += "\n";
  for (int k : {0, 3}) {
    const auto j = joints(k, true, true);
    want += k == 0 ? "1.000007" : "1.030007";
    for (int side = 0; side < 2; ++side) {
      for (int a = 0; a < 3; ++a) {
        std::string cell;
        bws::csv::put_double(cell, j.hip_deg[side][a]);
        want += "\t" + cell;
      }
      for (int a = 0; a < 3; ++a) {
        std::string cell;
        bws::csv::put_double(cell, j.knee_deg[side][a]);
        want += "\t" + cell;
      }
    }
    want += "\n";
  }
  EXPECT_EQ(text, want);
}

TEST(LogExport, DamageIsReturnedAndWhatWasReadIsStillWritten) {
  bws::test::TempDir d;
  std::string log;
  put(log, 0, "BWS_JOINTS", joints(0, true, true));
  put(log, 1, "BWS_JOINTS", joints(1, true, true));
  log.resize(log.size() - 5);
  std::ofstream(d.path() / "x.lcmlog", std::ios::binary) << log;
  const auto r = bws::capture::export_csv((d.path() / "x.lcmlog").string(), (d.path() / "out").string());
  ASSERT_EQ(r.issues.size(), 1u);
  EXPECT_THAT(r.issues[0], HasSubstr("truncated event at byte offset "));
  EXPECT_EQ(r.rows, 1);
  try {
    bws::capture::export_mot((d.path() / "x.lcmlog").string(), (d.path() / "x.lcmlog" / "j.mot").string(), "S");
    FAIL() << "no error";
  } catch (const bws::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(d.path().string() + "/x.lcmlog"));
  }
}
