// DriveHost (the `bws sim-drive` process body), driven in-process over a
// VirtualBus: the session handshake, lock-step answers, and bad input that
// is counted and named, never fatal.
#include "hardware/can/virtual_bus.hpp"
#include "hardware/simcan/drive_host.hpp"
#include "hardware/simcan/sim_frames.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

namespace bws::simcan {
namespace {

using ::testing::HasSubstr;

struct HostRig {
  can::VirtualBus::Hub hub;
  std::unique_ptr<can::VirtualBus> engine = hub.connect("engine");
  std::unique_ptr<can::VirtualBus> outside = hub.connect("drive");
  DriveHost host{*outside, DeviceConfig{}};

  std::vector<can::Frame> answers() {
    std::vector<can::Frame> out;
    can::Frame f;
    while (engine->receive(f)) out.push_back(f);
    return out;
  }
  void open_session(uint32_t token) {
    engine->send(encode(Body{70000, 900000}));
    engine->send(encode_seed(4));
    engine->send(encode(Start{1350000, token}));
    host.poll();
  }
};

TEST(DriveHost, StartBuildsAPlantAndAnswersReadyWithTheTokenAndTruth) {
  HostRig r;
  r.open_session(99);
  EXPECT_TRUE(r.host.in_session());
  EXPECT_EQ(r.host.sessions_started(), 1);
  const auto a = r.answers();
  ASSERT_EQ(a.size(), 2u);
  Ready ready;
  ASSERT_TRUE(decode(a[0], ready));
  EXPECT_EQ(ready.token, 99u);
  EXPECT_EQ(ready.faults, DriveSide::fault_names().size());
  Truth t;
  ASSERT_TRUE(decode(a[1], t));
  EXPECT_EQ(t.pelvis_um, 900000);  // standing, at rest
  // The same START again (a retransmission) keeps the plant.
  r.engine->send(encode(Start{1350000, 99}));
  r.host.poll();
  EXPECT_EQ(r.host.sessions_started(), 1);
  EXPECT_EQ(r.host.errors(), 0u);
}

TEST(DriveHost, StepAdvancesThePlantAndEndsWithTheAckOfThatStep) {
  HostRig r;
  r.open_session(1);
  r.answers();
  for (uint16_t seq = 1; seq <= 10; ++seq) r.engine->send(encode(StepRequest{1000, 1000, seq}));
  r.host.poll();
  EXPECT_EQ(r.host.steps(), 10u);
  const auto a = r.answers();
  ASSERT_FALSE(a.empty());
  Ack ack;
  ASSERT_TRUE(decode(a.back(), ack));
  EXPECT_EQ(ack.sequence, 10);
  EXPECT_EQ(ack.lift_um, 1350000);  // brake on: the lift has not moved
  EXPECT_NEAR(r.host.drive_side()->plant().t_s(), 0.010, 1e-9);
  // A zero plant advance only lets the nodes answer.
  r.engine->send(encode(StepRequest{1000, 0, 11}));
  r.host.poll();
  EXPECT_EQ(r.host.steps(), 10u);
}

TEST(DriveHost, EndClosesTheSessionAndFramesAfterItAreRefused) {
  HostRig r;
  r.open_session(5);
  r.engine->send(encode_end(6));  // not ours: ignored
  r.host.poll();
  EXPECT_TRUE(r.host.in_session());
  r.engine->send(encode_end(5));
  r.host.poll();
  EXPECT_FALSE(r.host.in_session());
  EXPECT_EQ(r.host.sessions_ended(), 1);
  r.engine->send(encode(StepRequest{1000, 1000, 1}));
  r.host.poll();
  EXPECT_EQ(r.host.errors(), 1u);
  EXPECT_THAT(r.host.last_error(), HasSubstr("simulation frame 0x7F1 with 8 bytes arrived with no session open"));
}

TEST(DriveHost, GarbageIsCountedAndNamedNeverFatal) {
  HostRig r;
  can::Frame sync;
  sync.id = 0x080;
  r.engine->send(sync);  // CAN traffic with no session: the nodes are powered off
  r.host.poll();
  EXPECT_EQ(r.host.dropped_can_frames(), 1u);
  EXPECT_EQ(r.host.errors(), 0u);
  can::Frame short_body = encode(Body{70000, 900000});
  short_body.len = 3;
  r.engine->send(short_body);
  r.host.poll();
  EXPECT_THAT(r.host.last_error(), HasSubstr("simulation frame 0x7F5 with 3 bytes is not a BODY frame"));
  r.engine->send(encode(Start{1350000, 1}));
  r.host.poll();
  EXPECT_THAT(r.host.last_error(), HasSubstr("START before BODY"));
  EXPECT_FALSE(r.host.in_session());

  r.open_session(2);
  r.engine->send(encode_fault(200));
  r.host.poll();
  EXPECT_THAT(r.host.last_error(), HasSubstr("FAULT index 200 is beyond the 10 drive-side faults"));
  r.engine->send(encode(StepRequest{0, 5000, 1}));  // 5 ms: more than the plant takes in one step
  r.host.poll();
  EXPECT_THAT(r.host.last_error(), HasSubstr("STEP plant advance 5000 us exceeds 1000 us"));
  r.engine->send(encode(PelvisSample{20000, 900000}));
  r.engine->send(encode(PelvisSample{10000, 900000}));  // back in time
  r.host.poll();
  EXPECT_EQ(r.host.errors(), 5u);
  can::Frame ack_from_engine = encode(Ack{0, 0});  // a drive-to-engine frame sent the wrong way
  r.engine->send(ack_from_engine);
  r.host.poll();
  EXPECT_THAT(r.host.last_error(), HasSubstr("0x7F3 with 6 bytes is not one the drive process takes"));
  EXPECT_TRUE(r.host.in_session());  // still serving
  r.engine->send(encode(StepRequest{1000, 1000, 9}));
  r.host.poll();
  EXPECT_EQ(r.host.steps(), 1u);
}

TEST(DriveHost, FaultFrameReachesTheNode) {
  HostRig r;
  r.open_session(3);
  r.engine->send(encode_fault(1));  // lift_heartbeat_lost
  r.host.poll();
  EXPECT_EQ(DriveSide::fault_names()[1], "lift_heartbeat_lost");
  EXPECT_EQ(r.host.errors(), 0u);
}

}  // namespace
}  // namespace bws::simcan
