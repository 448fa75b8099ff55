// SDO failures: server aborts decoded to text, client-side toggle and size
// errors against a misbehaving fake server, and the timeout on simulated time.
#include "sdo_fixture.hpp"

#include "hardware/canopen/sdo_protocol.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

namespace bws::canopen {
namespace {

using ::testing::HasSubstr;
using testing::SdoBench;

std::string abort_message(const std::function<void()>& transfer, uint32_t* code = nullptr) {
  try {
    transfer();
  } catch (const SdoAbortError& e) {
    if (code) *code = e.code();
    return e.what();
  }
  return "no abort";
}

TEST(SdoAbort, TextTableCoversTheCommonCodes) {
  EXPECT_STREQ(sdo_abort_text(0x05030000), "toggle bit not alternated");
  EXPECT_STREQ(sdo_abort_text(0x05040000), "SDO protocol timed out");
  EXPECT_STREQ(sdo_abort_text(0x06020000), "object does not exist in the object dictionary");
  EXPECT_STREQ(sdo_abort_text(0x06010002), "attempt to write a read only object");
  EXPECT_STREQ(sdo_abort_text(0x06070010),
               "data type does not match, length of service parameter does not match");
  EXPECT_STREQ(sdo_abort_text(0x06090011), "sub-index does not exist");
  EXPECT_STREQ(sdo_abort_text(0x12345678), "unknown abort code");
  EXPECT_EQ(describe_sdo_abort(0x08000022),
            "0x08000022 data cannot be transferred or stored to the application because of the present device state");
}

TEST(SdoAbort, ServerAbortsArriveAsErrorsNamingNodeObjectAndText) {
  SdoBench b;
  uint32_t code = 0;
  EXPECT_EQ(abort_message([&] { b.client.upload(0x6042, 0); }, &code),
            "SDO upload 0x6042:00 from node 1 aborted: 0x06020000 object does not exist in the object dictionary");
  EXPECT_EQ(code, 0x06020000u);
  EXPECT_EQ(abort_message([&] { b.client.upload(0x2000, 9); }, &code),
            "SDO upload 0x2000:09 from node 1 aborted: 0x06090011 sub-index does not exist");
  EXPECT_EQ(abort_message([&] { b.client.download_integer(0x6041, 0, 1, 2); }, &code),
            "SDO download 0x6041:00 to node 1 aborted: 0x06010002 attempt to write a read only object");
  EXPECT_EQ(abort_message([&] { b.client.download_integer(0x6040, 0, 1, 4); }, &code),
            "SDO download 0x6040:00 to node 1 aborted: 0x06070010 data type does not match, length of service "
            "parameter does not match");
  EXPECT_EQ(abort_message([&] { b.client.upload(0x2000, 2); }, &code),
            "SDO upload 0x2000:02 from node 1 aborted: 0x06010001 attempt to read a write only object");
  // Segmented download into a read-only string: refused when the data is complete.
  EXPECT_THAT(abort_message([&] { b.client.download(0x1008, 0, std::vector<uint8_t>(20, 'x')); }),
              HasSubstr("0x06010002"));
  // After every abort the server is idle again and serves the next transfer.
  EXPECT_EQ(b.client.upload_unsigned(0x6041, 0), 0x0237u);
}

// A node that answers upload segments itself, with a fault injected.
struct FakeSegmentServer {
  can::Bus& bus;
  int segments_sent = 0;
  bool break_toggle_at_second = false;
  bool lie_about_size = false;
  void step() {
    can::Frame f;
    while (bus.receive(f)) {
      if (f.id != 0x601) continue;
      const uint8_t cs = sdo::command_specifier(f.data[0]);
      if (cs == sdo::kCcsInitiateUpload) {
        can::Frame r = sdo::make_frame(0x581, (sdo::kScsInitiateUpload << 5) | 0x01, sdo::index_of(f), sdo::sub_of(f));
        sdo::put_u32(r.data + 4, lie_about_size ? 10 : 14);
        bus.send(r);
      } else if (cs == sdo::kCcsUploadSegment) {
        bool toggle = sdo::toggle_bit(f.data[0]);
        if (break_toggle_at_second && segments_sent == 1) toggle = !toggle;
        const uint8_t data[7] = {1, 2, 3, 4, 5, 6, 7};
        bus.send(sdo::segment_frame(0x581, sdo::kScsUploadSegment, toggle, data, 7, segments_sent == 1));
        ++segments_sent;
      }
    }
  }
};

TEST(SdoAbort, ToggleBitNotAlternatedIsDetectedAndAbortedByTheClient) {
  SimClock clock;
  can::VirtualBus::Hub hub(&clock);
  auto master = hub.connect("master"), node = hub.connect("node");
  FakeSegmentServer fake{*node};
  fake.break_toggle_at_second = true;
  SdoClientOptions o;
  o.between_polls = [&] { fake.step(); };
  SdoClient client(*master, clock, 1, o);
  EXPECT_EQ(abort_message([&] { client.upload(0x1008, 0); }),
            "SDO upload 0x1008:00 from node 1 aborted by client: 0x05030000 toggle bit not alternated (expected "
            "toggle 1)");
  can::Frame f;
  ASSERT_TRUE(node->receive(f)) << "the client tells the server with an abort frame";
  EXPECT_EQ(f.id, 0x601u);
  EXPECT_EQ(sdo::command_specifier(f.data[0]), sdo::kCsAbort);
  EXPECT_EQ(sdo::u32_at(f.data + 4), 0x05030000u);
}

TEST(SdoAbort, MoreDataThanIndicatedIsALengthError) {
  SimClock clock;
  can::VirtualBus::Hub hub(&clock);
  auto master = hub.connect("master"), node = hub.connect("node");
  FakeSegmentServer fake{*node};
  fake.lie_about_size = true;
  SdoClientOptions o;
  o.between_polls = [&] { fake.step(); };
  SdoClient client(*master, clock, 1, o);
  EXPECT_THAT(abort_message([&] { client.upload(0x1008, 0); }),
              HasSubstr("aborted by client: 0x06070012 data type does not match, length of service parameter too "
                        "high (received 14 bytes, indicated 10)"));
}

TEST(SdoAbort, NoResponseTimesOutAtTheConfiguredSimulatedTime) {
  SimClock clock(1'000'000'000);
  can::VirtualBus::Hub hub(&clock);
  auto master = hub.connect("master"), silent = hub.connect("silent");
  SdoClientOptions o;
  o.timeout_us = 250'000;
  o.poll_interval_us = 1000;
  int polls = 0;
  o.between_polls = [&] { ++polls; };
  SdoClient client(*master, clock, 5, o);
  EXPECT_EQ(abort_message([&] { client.upload(0x6041, 0); }),
            "SDO upload 0x6041:00 from node 5 aborted by client: 0x05040000 SDO protocol timed out (no response in "
            "250 ms)");
  EXPECT_EQ(clock.now_ns(), 1'000'000'000 + 250'000'000) << "gives up exactly at the deadline";
  EXPECT_EQ(polls, 250);
  can::Frame f;
  ASSERT_TRUE(silent->receive(f));  // the request
  ASSERT_TRUE(silent->receive(f));  // the abort
  EXPECT_EQ(sdo::u32_at(f.data + 4), 0x05040000u);
}

TEST(SdoAbort, BadNodeAndBusOffAreErrorsNotHangs) {
  SimClock clock;
  can::VirtualBus::Hub hub(&clock);
  auto master = hub.connect("master");
  EXPECT_THAT([&] { SdoClient c(*master, clock, 128); },
              ::testing::ThrowsMessage<Error>(HasSubstr("node id 128 is outside 1..127")));
  SdoClient client(*master, clock, 1);
  master->set_bus_off(true);
  EXPECT_THAT([&] { client.upload(0x6041, 0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("refused the request (bus-off)")));
}

TEST(SdoServer, TogglesAreCheckedOnDownloadSegments) {
  SimClock clock;
  can::VirtualBus::Hub hub(&clock);
  auto master = hub.connect("master"), node = hub.connect("node");
  ObjectDictionary od;
  od.add_bytes(0x2000, 1, "", OdAccess::ReadWrite);
  SdoServer server(*node, od, 1);
  can::Frame init = sdo::make_frame(0x601, (sdo::kCcsInitiateDownload << 5) | 0x01, 0x2000, 1);
  sdo::put_u32(init.data + 4, 14);
  master->send(init);
  const uint8_t data[7] = {};
  master->send(sdo::segment_frame(0x601, sdo::kCcsDownloadSegment, true, data, 7, false));  // toggle must be 0
  server.poll();
  can::Frame r;
  ASSERT_TRUE(master->receive(r));
  EXPECT_EQ(sdo::command_specifier(r.data[0]), sdo::kScsInitiateDownload);
  ASSERT_TRUE(master->receive(r));
  EXPECT_EQ(sdo::command_specifier(r.data[0]), sdo::kCsAbort);
  EXPECT_EQ(sdo::u32_at(r.data + 4), 0x05030000u);
  EXPECT_EQ(server.last_abort(), 0x05030000u);
}

}  // namespace
}  // namespace bws::canopen
