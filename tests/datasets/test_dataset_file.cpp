// .bwsds files: bit-identical round trip, hash, and each refusal with its message.
#include "core/error.hpp"
#include "core/rng.hpp"
#include "estimation/dataset.hpp"

#include "error_text.hpp"

#include <gtest/gtest.h>
#include <sodium.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

namespace bws::estimation {
namespace {

using bws::datasets::test::message;

Dataset synthetic(int n) {
  Rng r(42);
  Dataset d;
  d.header_json = R"({"generator":"test","seed":42})";
  for (int i = 0; i < n; ++i) {
    CyclePair p;
    p.subject = i % 3;
    p.profile = static_cast<SubjectProfile>(i % 4);
    p.side = static_cast<uint8_t>(i % 2);
    p.cycle = 10 + i;
    p.speed_mps = static_cast<float>(r.uniform(0.4, 1.8));
    p.height_m = static_cast<float>(r.uniform(1.5, 1.9));
    p.leg_ratio = static_cast<float>(r.uniform(0.5, 0.56));
    p.duration_s = static_cast<float>(r.uniform(0.9, 1.4));
    p.next_duration_s = static_cast<float>(r.uniform(0.9, 1.4));
    for (int j = 0; j < kCyclePoints; ++j) {
      p.hip_flexion_deg[j] = static_cast<float>(r.normal(10, 12));
      p.knee_flexion_deg[j] = static_cast<float>(r.normal(25, 20));
      p.com_next[j] = static_cast<float>(r.normal(0.53, 0.01));
    }
    d.pairs.push_back(p);
  }
  return d;
}

std::string tmp(const std::string& name) { return ::testing::TempDir() + "bws_ds_" + name; }

std::vector<unsigned char> bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void put(const std::string& path, const std::vector<unsigned char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}
// Re-seals a patched file so that only the check under test fires.
void reseal(std::vector<unsigned char>& b) {
  ASSERT_EQ(sodium_init() < 0, false);
  crypto_hash_sha256(b.data() + b.size() - 32, b.data(), b.size() - 32);
}
size_t header_bytes(const std::vector<unsigned char>& b) {
  return b[10] | (b[11] << 8) | (b[12] << 16) | (static_cast<size_t>(b[13]) << 24);
}
TEST(DatasetFile, RoundTripIsBitIdentical) {
  const Dataset d = synthetic(7);
  const std::string a = tmp("rt_a.bwsds"), b = tmp("rt_b.bwsds");
  save_dataset(a, d);
  const Dataset back = load_dataset(a);
  ASSERT_EQ(back.pairs.size(), d.pairs.size());
  EXPECT_EQ(back.header_json, d.header_json);  // already canonical JSON
  for (size_t i = 0; i < d.pairs.size(); ++i) {
    const CyclePair &x = d.pairs[i], &y = back.pairs[i];
    EXPECT_EQ(x.subject, y.subject);
    EXPECT_EQ(x.profile, y.profile);
    EXPECT_EQ(x.side, y.side);
    EXPECT_EQ(x.cycle, y.cycle);
    for (auto [u, v] : {std::pair{x.speed_mps, y.speed_mps}, {x.height_m, y.height_m}, {x.leg_ratio, y.leg_ratio},
                        {x.duration_s, y.duration_s}, {x.next_duration_s, y.next_duration_s}})
      EXPECT_EQ(std::memcmp(&u, &v, 4), 0);
    EXPECT_EQ(std::memcmp(x.hip_flexion_deg.data(), y.hip_flexion_deg.data(), 400), 0);
    EXPECT_EQ(std::memcmp(x.knee_flexion_deg.data(), y.knee_flexion_deg.data(), 400), 0);
    EXPECT_EQ(std::memcmp(x.com_next.data(), y.com_next.data(), 400), 0);
  }
  save_dataset(b, back);
  EXPECT_EQ(bytes(a), bytes(b));
  const std::string h = dataset_hash(a);
  EXPECT_EQ(h.size(), 64u);
  EXPECT_EQ(h, dataset_hash(b));
  // Layout: magic, version, header length, header, count, records, hash.
  const auto raw = bytes(a);
  EXPECT_EQ(raw.size(), 6 + 4 + 4 + d.header_json.size() + 8 + 7 * kRecordBytes + 32);
  EXPECT_EQ(std::memcmp(raw.data(), "BWSDS\n", 6), 0);
  EXPECT_EQ(kRecordBytes, 1232u);
}

TEST(DatasetFile, HashFollowsContent) {
  const std::string a = tmp("hash.bwsds");
  save_dataset(a, synthetic(2));
  const std::string h1 = dataset_hash(a);
  Dataset d = synthetic(2);
  d.pairs[1].com_next[50] += 1e-6f;
  save_dataset(a, d);
  EXPECT_NE(dataset_hash(a), h1);
}

TEST(DatasetFile, Refusals) {
  const std::string p = tmp("bad.bwsds");
  EXPECT_EQ(message([&] { load_dataset(tmp("nope.bwsds")); }),
            tmp("nope.bwsds") + ": cannot open dataset file (missing or unreadable)");
  save_dataset(p, synthetic(3));
  const auto good = bytes(p);
  const size_t n = good.size();

  auto b = good;
  b.resize(n - 10);
  put(p, b);
  EXPECT_EQ(message([&] { load_dataset(p); }), p + ": truncated dataset file: expected " + std::to_string(n) +
                                                   " bytes, found " + std::to_string(n - 10));

  b = good;
  b[6 + 8 + header_bytes(good) + 8 + kRecordBytes + 100] ^= 0x01;  // one bit of record 1
  put(p, b);
  EXPECT_EQ(message([&] { load_dataset(p); }),
            p + ": checksum mismatch (SHA-256 of the content differs from the stored one: file altered or corrupted)");

  b = good;
  b[6] = 2;
  put(p, b);
  EXPECT_EQ(message([&] { load_dataset(p); }), p + ": unsupported dataset version 2 (this build reads version 1)");

  b = good;
  b[0] = 'X';
  put(p, b);
  EXPECT_EQ(message([&] { load_dataset(p); }), p + ": not a bws dataset (bad magic; expected \"BWSDS\\n\")");

  b = good;
  b.push_back(0);
  put(p, b);
  EXPECT_EQ(message([&] { load_dataset(p); }), p + ": 1 unexpected bytes after the checksum (expected " +
                                                   std::to_string(n) + " bytes, found " + std::to_string(n + 1) + ")");

  // NaN in record 2, com_next[5]: offset = record start + 12 (ints) + 5 floats + 200 floats + 5.
  b = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&b[6 + 8 + header_bytes(good) + 8 + 2 * kRecordBytes + 12 + (5 + 200 + 5) * 4], &nan, 4);
  reseal(b);
  put(p, b);
  EXPECT_EQ(message([&] { load_dataset(p); }), p + ": record 2: field com_next[5] is nan");
}

TEST(DatasetFile, ValidateNamesPairAndField) {
  EXPECT_EQ(message([] { validate(Dataset{}, "train"); }), "train: empty dataset (no cycle pairs)");
  EXPECT_EQ(message([] { save_dataset(tmp("empty.bwsds"), Dataset{}); }),
            tmp("empty.bwsds") + ": empty dataset (no cycle pairs)");
  Dataset d = synthetic(3);
  d.pairs[2].hip_flexion_deg[4] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(message([&] { validate(d, "train"); }), "train: pair 2 (subject 2, cycle 12): hip_flexion_deg[4] is inf");
  d = synthetic(3);
  d.pairs[1].speed_mps = 5.0f;
  EXPECT_EQ(message([&] { validate(d, "train"); }),
            "train: pair 1 (subject 1, cycle 11): speed_mps = 5 m/s is outside 0.1..3 m/s");
  d = synthetic(3);
  d.pairs[0].duration_s = 0.0f;
  EXPECT_EQ(message([&] { validate(d, "train"); }),
            "train: pair 0 (subject 0, cycle 10): duration_s = 0 s is not positive");
}

TEST(DatasetFile, CsvExportHasOneRowPerPair) {
  const Dataset d = synthetic(4);
  const std::string p = tmp("export.csv");
  write_dataset_csv(p, d);
  std::ifstream in(p);
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("subject,profile,side,cycle,speed_mps,height_m,leg_ratio,duration_s,next_duration_s,"
                         "hip_flexion_deg_0,",
                         0),
            0u);
  int rows = 0, cells = 0;
  while (std::getline(in, row)) {
    if (rows == 1) {
      cells = static_cast<int>(std::count(row.begin(), row.end(), ',')) + 1;
      EXPECT_EQ(row.rfind("1,hemiplegic_III,l,11,", 0), 0u);
    }
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  EXPECT_EQ(cells, 9 + 300);
}

TEST(DatasetFile, SubjectOverlap) {
  const Dataset d = synthetic(9);  // subjects 0, 1, 2
  const Dataset a = select_subjects(d, {0, 1}), b = select_subjects(d, {2});
  EXPECT_EQ(a.pairs.size(), 6u);
  EXPECT_EQ(dataset_subjects(b), std::vector<int32_t>{2});
  EXPECT_TRUE(shared_subjects(a, b).empty());
  EXPECT_NO_THROW(require_disjoint_subjects(a, b, "split"));
  const Dataset c = select_subjects(d, {1, 2});
  EXPECT_EQ(shared_subjects(a, c), std::vector<int32_t>{1});
  EXPECT_EQ(message([&] { require_disjoint_subjects(a, c, "fold 3"); }), "fold 3: subject 1 appears in both sets");
  EXPECT_EQ(message([&] { require_disjoint_subjects(d, c, "x"); }), "x: subjects 1, 2 appear in both sets");
}

}  // namespace
}  // namespace bws::estimation
