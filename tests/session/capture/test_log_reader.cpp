// LogReader on logs built byte by byte: intact logs (also lcm::LogFile's),
// truncation at every kind of cut, overwritten regions, absurd and corrupt
// lengths, garbage tails, unknown channels, undecodable payloads.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "bws/pattern.hpp"
#include "core/error.hpp"
#include "session/capture/log_reader.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using bws::capture::LogReader;
using bws::capture::RawEvent;
using ::testing::HasSubstr;

namespace {

void be32(std::string& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out += static_cast<char>((v >> s) & 0xFF);
}
void be64(std::string& out, uint64_t v) {
  be32(out, static_cast<uint32_t>(v >> 32));
  be32(out, static_cast<uint32_t>(v));
}

void put_event(std::string& out, int64_t num, int64_t ts, const std::string& channel, const std::string& data) {
  be32(out, 0xEDA1DA01u);
  be64(out, static_cast<uint64_t>(num));
  be64(out, static_cast<uint64_t>(ts));
  be32(out, static_cast<uint32_t>(channel.size()));
  be32(out, static_cast<uint32_t>(data.size()));
  out += channel;
  out += data;
}

template <class Msg>
std::string encode(const Msg& m) {
  std::string s(static_cast<size_t>(m.getEncodedSize()), '\0');
  m.encode(s.data(), 0, static_cast<int>(s.size()));
  return s;
}

// A log of n events alternating BWS_JOINTS / BWS_FORCE (pattern-filled), with
// the byte offset of each event.
struct Log {
  std::string bytes;
  std::vector<size_t> offsets;
  std::vector<std::string> payloads;
};
Log make_log(int n) {
  Log l;
  for (int k = 0; k < n; ++k) {
    std::string payload;
    if (k % 2 == 0) {
      bws::joint_angles_t j{};
      bws::msgs_pattern::fill(j, k);
      payload = encode(j);
    } else {
      bws::harness_force_t f{};
      bws::msgs_pattern::fill(f, k);
      payload = encode(f);
    }
    l.offsets.push_back(l.bytes.size());
    l.payloads.push_back(payload);
    put_event(l.bytes, k, 1000 * k, k % 2 == 0 ? "BWS_JOINTS" : "BWS_FORCE", payload);
  }
  return l;
}

std::string write(const bws::test::TempDir& d, const std::string& bytes, const std::string& name = "x.lcmlog") {
  const std::string p = (d.path() / name).string();
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::vector<RawEvent> read_all(LogReader& r) {
  std::vector<RawEvent> v;
  RawEvent ev;
  while (r.next(ev)) v.push_back(ev);
  return v;
}

}  // namespace

TEST(LogReader, ReadsEveryEventOfAnIntactLogWithPayloadsAndCounts) {
  bws::test::TempDir d;
  const Log l = make_log(20);
  LogReader r(write(d, l.bytes));
  const auto ev = read_all(r);
  ASSERT_EQ(ev.size(), 20u);
  for (size_t k = 0; k < ev.size(); ++k) {
    EXPECT_EQ(ev[k].offset, static_cast<int64_t>(l.offsets[k]));
    EXPECT_EQ(ev[k].eventnum, static_cast<int64_t>(k));
    EXPECT_EQ(ev[k].timestamp, 1000 * static_cast<int64_t>(k));
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(ev[k].data), static_cast<size_t>(ev[k].size)), l.payloads[k]);
  }
  EXPECT_TRUE(r.issues().empty());
  EXPECT_EQ(r.count(bws::channel_of<bws::joint_angles_t>::index), 10);
  EXPECT_EQ(r.count(bws::channel_of<bws::harness_force_t>::index), 10);
  EXPECT_EQ(r.events(), 20);
  EXPECT_EQ(r.first_timestamp(), 0);
  EXPECT_EQ(r.last_timestamp(), 19000);
  bws::joint_angles_t j;
  EXPECT_TRUE(r.decode(ev[2], j));
  bws::joint_angles_t expected{};
  bws::msgs_pattern::fill(expected, 2);
  EXPECT_EQ(j.utime, expected.utime);
  EXPECT_EQ(j.hip_deg[1][2], expected.hip_deg[1][2]);
}

TEST(LogReader, ReadsWhatLcmLogFileWrites) {
  bws::test::TempDir d;
  const std::string p = (d.path() / "lcm.lcmlog").string();
  {
    lcm::LogFile f(p, "w");
    ASSERT_TRUE(f.good());
    for (int k = 0; k < 5; ++k) {
      bws::harness_force_t m{};
      bws::msgs_pattern::fill(m, k);
      const std::string payload = encode(m);
      lcm::LogEvent e{};
      e.timestamp = 7 + k;
      e.channel = "BWS_FORCE";
      e.datalen = static_cast<int32_t>(payload.size());
      e.data = const_cast<char*>(payload.data());
      ASSERT_EQ(f.writeEvent(&e), 0);
    }
  }
  LogReader r(p);
  const auto ev = read_all(r);
  ASSERT_EQ(ev.size(), 5u);
  EXPECT_EQ(ev[4].timestamp, 11);
  EXPECT_EQ(ev[4].eventnum, 4);
  EXPECT_TRUE(r.issues().empty());
}

TEST(LogReader, TruncatedLastEventIsReportedAndEveryCompleteEventDelivered) {
  bws::test::TempDir d;
  const Log l = make_log(10);
  const size_t last = l.offsets[9];
  // Cuts inside the sync word, the header, the channel name and the payload.
  for (size_t cut : {last + 2, last + 13, last + 27, last + 30, l.bytes.size() - 1}) {
    LogReader r(write(d, l.bytes.substr(0, cut)));
    EXPECT_EQ(read_all(r).size(), 9u) << cut;
    ASSERT_EQ(r.issues().size(), 1u) << cut;
    EXPECT_EQ(r.issues()[0].offset, static_cast<int64_t>(last));
    EXPECT_EQ(r.issues()[0].text, r.path() + ": truncated event at byte offset " + std::to_string(last) + " (event 9)");
  }
}

TEST(LogReader, OverwrittenRegionIsSkippedToTheNextEventAndReported) {
  bws::test::TempDir d;
  const Log l = make_log(40);
  std::string bytes = l.bytes;
  const size_t g = l.offsets[20];
  bytes.replace(g, 100, std::string(100, '\x5A'));
  size_t resync = 0;
  size_t lost = 0;
  for (size_t k = 0; k < l.offsets.size(); ++k) {
    if (l.offsets[k] >= g && l.offsets[k] < g + 100) ++lost;
    if (resync == 0 && l.offsets[k] >= g + 100) resync = l.offsets[k];
  }
  ASSERT_GT(lost, 0u);
  LogReader r(write(d, bytes));
  const auto ev = read_all(r);
  EXPECT_EQ(ev.size(), 40u - lost);
  ASSERT_EQ(r.issues().size(), 1u);
  EXPECT_EQ(r.issues()[0].text, r.path() + ": corrupt data at byte offset " + std::to_string(g) +
                                    ", resynchronised at byte offset " + std::to_string(resync) + " (" +
                                    std::to_string(resync - g) + " bytes skipped)");
  EXPECT_EQ(r.bytes_skipped(), static_cast<int64_t>(resync - g));
  EXPECT_EQ(ev.back().eventnum, 39);
  EXPECT_EQ(ev[20].offset, static_cast<int64_t>(resync));
}

TEST(LogReader, AbsurdDataLengthIsCorruptNotTruncated) {
  bws::test::TempDir d;
  const Log l = make_log(6);
  std::string bytes = l.bytes;
  const size_t at = l.offsets[2];
  // data length field of event 2 -> 0x7FFFFFFF (> 64 MiB)
  bytes.replace(at + 24, 4, std::string("\x7F\xFF\xFF\xFF", 4));
  LogReader r(write(d, bytes));
  const auto ev = read_all(r);
  EXPECT_EQ(ev.size(), 5u);
  ASSERT_EQ(r.issues().size(), 1u);
  EXPECT_THAT(r.issues()[0].text, HasSubstr("corrupt data at byte offset " + std::to_string(at) +
                                            ", resynchronised at byte offset " + std::to_string(l.offsets[3])));
}

TEST(LogReader, LengthBeyondEofWithEventsAfterItIsCorruptToo) {
  bws::test::TempDir d;
  const Log l = make_log(6);
  std::string bytes = l.bytes;
  const size_t at = l.offsets[1];
  bytes.replace(at + 24, 4, std::string("\x00\x10\x00\x00", 4));  // 1 MiB: sane, but past EOF
  LogReader r(write(d, bytes));
  EXPECT_EQ(read_all(r).size(), 5u);
  ASSERT_EQ(r.issues().size(), 1u);
  EXPECT_THAT(r.issues()[0].text, HasSubstr("resynchronised at byte offset " + std::to_string(l.offsets[2])));
}

TEST(LogReader, PlausibleButWrongLengthThatSwallowsEventsIsResynchronised) {
  bws::test::TempDir d;
  const Log l = make_log(8);
  std::string bytes = l.bytes;
  const size_t at = l.offsets[3];
  // Event 3's data length grows by exactly events 4 and 5 minus a few bytes:
  // inside the file, sane, but it ends mid-event and swallows two sync words.
  const uint32_t len = static_cast<uint32_t>(l.offsets[6] - l.offsets[3] - 28 - 10 - 3);
  std::string f;
  be32(f, len);
  bytes.replace(at + 24, 4, f);
  LogReader r(write(d, bytes));
  const auto ev = read_all(r);
  EXPECT_EQ(ev.size(), 7u);  // only event 3 lost
  ASSERT_EQ(r.issues().size(), 1u);
  EXPECT_THAT(r.issues()[0].text, HasSubstr("corrupt data at byte offset " + std::to_string(at) +
                                            ", resynchronised at byte offset " + std::to_string(l.offsets[4])));
}

TEST(LogReader, GarbageTailIsReportedToTheEndOfTheFile) {
  bws::test::TempDir d;
  const Log l = make_log(4);
  LogReader r(write(d, l.bytes + std::string(50, '\x11')));
  EXPECT_EQ(read_all(r).size(), 4u);
  ASSERT_EQ(r.issues().size(), 1u);
  EXPECT_EQ(r.issues()[0].text, r.path() + ": corrupt data at byte offset " + std::to_string(l.bytes.size()) +
                                    ", no event after it (50 bytes skipped to the end of the file)");
}

TEST(LogReader, UnknownChannelsAreDeliveredAndCountedNotIssues) {
  bws::test::TempDir d;
  Log l = make_log(4);
  for (int k = 0; k < 12; ++k) put_event(l.bytes, 4 + k, 9000, "FOO", "opaque");
  put_event(l.bytes, 16, 9001, "BAR_1", "x");
  LogReader r(write(d, l.bytes));
  const auto ev = read_all(r);
  ASSERT_EQ(ev.size(), 17u);
  EXPECT_EQ(ev[4].channel_index, -1);
  EXPECT_EQ(ev[4].channel, "FOO");
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(ev[4].data), 6), "opaque");
  EXPECT_TRUE(r.issues().empty());
  EXPECT_EQ(r.notes(), (std::vector<std::string>{"unknown channel 'BAR_1' (1 event)", "unknown channel 'FOO' (12 events)"}));
}

TEST(LogReader, PayloadThatDoesNotDecodeIsAnIssueNamingChannelEventAndOffset) {
  bws::test::TempDir d;
  Log l = make_log(2);
  const size_t at = l.bytes.size();
  bws::harness_force_t f{};
  put_event(l.bytes, 2, 5000, "BWS_JOINTS", encode(f));  // wrong type on the channel
  LogReader r(write(d, l.bytes));
  const auto ev = read_all(r);
  ASSERT_EQ(ev.size(), 3u);
  bws::capture::AllMessages msgs;
  int visited = 0;
  EXPECT_TRUE(r.visit(ev[0], msgs, [&](const auto&) { ++visited; }));
  EXPECT_FALSE(r.visit(ev[2], msgs, [&](const auto&) { ++visited; }));
  EXPECT_EQ(visited, 1);
  ASSERT_EQ(r.issues().size(), 1u);
  EXPECT_EQ(r.issues()[0].offset, static_cast<int64_t>(at));
  EXPECT_EQ(r.issues()[0].text, r.path() + ": cannot decode BWS_JOINTS event 2 at byte offset " + std::to_string(at) +
                                    " as joint_angles_t (fingerprint or length mismatch)");
}

TEST(LogReader, EmptyFileHasNoEventsAndMissingFileIsAnError) {
  bws::test::TempDir d;
  LogReader r(write(d, ""));
  EXPECT_TRUE(read_all(r).empty());
  EXPECT_TRUE(r.issues().empty());
  const std::string missing = (d.path() / "nope.lcmlog").string();
  try {
    LogReader m(missing);
    FAIL() << "no error";
  } catch (const bws::Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot open LCM log " + missing + ": No such file or directory");
  }
}
