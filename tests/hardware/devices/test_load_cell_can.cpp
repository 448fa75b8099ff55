// Load cell over CAN: bit-exact frame, the node wrapping a LoadCell, the
// master-side LoadCell with stale detection and malformed-frame counting.
#include "bws/harness_force_t.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/devices/load_cell_can.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace bws::devices {
namespace {

// A test-local cell: returns what the test set, fresh once per set.
class ScriptedCell final : public LoadCell {
 public:
  std::string name() const override { return "scripted"; }
  Lifecycle lifecycle() const override { return Lifecycle::Active; }
  void configure() override {}
  void activate() override {}
  void deactivate() override {}
  ForceReading read() override {
    ForceReading r = next;
    r.fresh = pending;
    pending = false;
    return r;
  }
  void set(double n, int32_t counts, int32_t status = 0) {
    next.force_n = n;
    next.raw_counts = counts;
    next.status = status;
    pending = true;
  }
  ForceReading next;
  bool pending = false;
};

TEST(LoadCellCan, EncodesTheDocumentedBytes) {
  ForceReading r;
  r.force_n = -12.345;
  r.raw_counts = -2;
  r.status = bws::harness_force_t::STATUS_UNDER_RANGE;
  const can::Frame f = encode_force(3, r, 9);
  EXPECT_EQ(f.id, 0x183u);
  ASSERT_EQ(f.len, 8);
  const uint8_t expect[8] = {0xC7, 0xCF, 0xFF, 0xFF, 0xFE, 0xFF, 0xFF, 0x92};  // -12345 mN, -2, seq 9 | status 2
  for (int i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], expect[i]) << i;
  ForceReading back;
  uint8_t seq = 0;
  ASSERT_TRUE(decode_force(3, f, back, seq));
  EXPECT_DOUBLE_EQ(back.force_n, -12.345);
  EXPECT_EQ(back.raw_counts, -2);
  EXPECT_EQ(back.status, 2);
  EXPECT_EQ(seq, 9);
}

TEST(LoadCellCan, NanForceIsFlaggedAndRawCountsSaturate) {
  ForceReading r;
  r.force_n = NAN;
  r.raw_counts = 50'000'000;
  const can::Frame f = encode_force(3, r, 0);
  ForceReading back;
  uint8_t seq;
  ASSERT_TRUE(decode_force(3, f, back, seq));
  EXPECT_EQ(back.status & bws::harness_force_t::STATUS_NAN, bws::harness_force_t::STATUS_NAN);
  EXPECT_EQ(back.force_n, 0.0);
  EXPECT_EQ(back.raw_counts, (1 << 23) - 1);
}

TEST(LoadCellCan, MasterReadsNodeFlagsStaleAndCountsMalformed) {
  SimClock clock;
  can::VirtualBus::Hub hub{&clock};
  auto node_port = hub.connect("cell");
  auto master_port = hub.connect("engine");
  ScriptedCell cell;
  LoadCellCanNode node(*node_port, 3, cell);
  CanLoadCell master(*master_port, 3, clock, 0.02);
  master.configure();
  master.activate();

  cell.set(412.5, 8250);
  EXPECT_TRUE(node.tick());
  clock.advance(1'000'000);
  ForceReading r = master.read();
  EXPECT_TRUE(r.fresh);
  EXPECT_DOUBLE_EQ(r.force_n, 412.5);
  EXPECT_EQ(r.raw_counts, 8250);
  EXPECT_EQ(r.status, 0);
  EXPECT_FALSE(node.tick()) << "nothing fresh, nothing sent";
  clock.advance(10'000'000);
  r = master.read();
  EXPECT_FALSE(r.fresh);
  EXPECT_EQ(r.status, 0) << "10 ms old: not stale yet";
  clock.advance(15'000'000);
  r = master.read();
  EXPECT_EQ(r.status & bws::harness_force_t::STATUS_STALE, bws::harness_force_t::STATUS_STALE);
  EXPECT_DOUBLE_EQ(r.force_n, 412.5) << "last value kept, flagged";

  can::Frame bad;
  bad.id = 0x183;
  bad.len = 4;
  node_port->send(bad);
  for (int k = 0; k < 3; ++k) {  // two readings lost in between
    cell.set(400.0 + k, 0);
    if (k == 1) cell.read(); else node.tick();
  }
  r = master.read();
  EXPECT_TRUE(r.fresh);
  EXPECT_DOUBLE_EQ(r.force_n, 402.0);
  EXPECT_EQ(master.stats().wrong_length, 1u);
  EXPECT_EQ(master.stats().frames, 3u);
  EXPECT_EQ(master.stats().sequence_gaps, 0u) << "the node's counter only counts what it sent";
}

TEST(LoadCellCan, RejectsBadConstruction) {
  SimClock clock;
  can::VirtualBus::Hub hub{&clock};
  auto port = hub.connect("engine");
  try {
    CanLoadCell bad(*port, 3, clock, 0.0, "harness");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("harness: stale time 0.000000 s must be > 0"));
  }
}

}  // namespace
}  // namespace bws::devices
