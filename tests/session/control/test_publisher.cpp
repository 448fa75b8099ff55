// The publisher thread: everything pushed on the control side reaches the
// session log in order; a capture failure is reported, not thrown at the loop.
#include "core/error.hpp"
#include "session/control/publisher.hpp"
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <filesystem>
#include <vector>

namespace bws::control {
namespace {

capture::SessionOptions options(const std::filesystem::path& dir) {
  capture::SessionOptions o;
  o.out_dir = dir.string();
  o.start_utc = 1706702400;
  o.seed = 3;
  return o;
}

TEST(Publisher, RecordsEveryMessageInOrderFromItsThread) {
  test::TempDir tmp("bws-publisher");
  std::string log_path;
  {
    capture::SessionWriter writer(options(tmp.path()));
    log_path = writer.dir() + "/events.lcmlog";
    MessageRing ring(16, 4096, MessageRing::WhenFull::Wait);
    Publisher pub(ring, writer);
    pub.start();
    for (int i = 0; i < 3000; ++i) {
      harness_force_t f{};
      f.utime = i * 1000;
      f.force_n = 100.0 + i;
      ring.push(f);
      if (i % 100 == 0) {
        protocol_event_t p{};
        p.utime = i * 1000;
        p.phase = "phase " + std::to_string(i / 100);
        ring.push(p);
      }
    }
    pub.stop();
    EXPECT_FALSE(pub.failed());
    EXPECT_EQ(pub.recorded(), 3030);
    writer.finish("completed", 1706702500);
  }
  lcm::LogFile log(log_path, "r");
  ASSERT_TRUE(log.good());
  int forces = 0, protocols = 0;
  int64_t last = -1;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    EXPECT_GE(e->timestamp, last);
    last = e->timestamp;
    if (e->channel == "BWS_FORCE") {
      harness_force_t f;
      ASSERT_EQ(f.decode(e->data, 0, e->datalen), e->datalen);
      EXPECT_EQ(f.force_n, 100.0 + forces);
      ++forces;
    } else if (e->channel == "BWS_PROTOCOL") {
      protocol_event_t p;
      ASSERT_EQ(p.decode(e->data, 0, e->datalen), e->datalen);
      EXPECT_EQ(p.phase, "phase " + std::to_string(protocols));
      ++protocols;
    }
  }
  EXPECT_EQ(forces, 3000);
  EXPECT_EQ(protocols, 30);
}

TEST(Publisher, ACaptureFailureIsReportedAndTheRingKeepsDraining) {
  test::TempDir tmp("bws-publisher");
  capture::SessionWriter writer(options(tmp.path()));
  MessageRing ring(8, 4096, MessageRing::WhenFull::Drop);
  Publisher pub(ring, writer);
  harness_force_t f{};
  f.utime = 5000;
  ring.push(f);
  f.utime = 1000;  // time going backwards: the writer refuses it
  ring.push(f);
  f.utime = 6000;
  ring.push(f);
  pub.drain();
  EXPECT_TRUE(pub.failed());
  EXPECT_NE(pub.error().find("BWS_FORCE"), std::string::npos) << pub.error();
  EXPECT_EQ(pub.recorded(), 1);
  EXPECT_EQ(ring.in_use(), 0);  // the control side is never blocked by a dead capture
}

TEST(Publisher, RepublishesOnALiveLcm) {
  test::TempDir tmp("bws-publisher");
  capture::SessionWriter writer(options(tmp.path()));
  MessageRing ring(8, 4096, MessageRing::WhenFull::Drop);
  Publisher pub(ring, writer, "memq://");
  // Subscribed through LCM's C API: LCM 1.3.1's C++ subscription trampolines
  // (lcm-cpp-impl.hpp) trip UBSan's null / vptr checks inside the header.
  struct Sink {
    int n = 0;
    double last = 0;
    static void on(const lcm_recv_buf_t* rb, const char*, void* user) {
      auto* self = static_cast<Sink*>(user);
      harness_force_t m{};
      if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
      ++self->n;
      self->last = m.force_n;
    }
  } sink;
  lcm_subscribe(pub.live()->getUnderlyingLCM(), "BWS_FORCE", &Sink::on, &sink);
  harness_force_t f{};
  f.utime = 1;
  f.force_n = 321.5;
  ring.push(f);
  pub.drain();
  while (pub.live()->handleTimeout(0) > 0) {
  }
  EXPECT_EQ(sink.n, 1);
  EXPECT_EQ(sink.last, 321.5);
}

TEST(Publisher, RecordsAreFormattedOnThePublisherSideInRingOrder) {
  test::TempDir tmp("bws-publisher");
  std::string log_path;
  struct Mark {
    int phase;
    double value;
  };
  {
    capture::SessionWriter writer(options(tmp.path()));
    log_path = writer.dir() + "/events.lcmlog";
    MessageRing ring(8, 4096, MessageRing::WhenFull::Wait);
    Publisher pub(ring, writer);
    pub.on_record(0, [](Publisher& p, const MessageRing::View& v) {
      const Mark m = v.record<Mark>();
      protocol_event_t e{};
      e.utime = v.utime;
      e.phase_index = m.phase;
      e.text = "value " + std::to_string(m.value);  // formatting happens here, not in the producer
      p.emit(e, v.utime);
    });
    harness_force_t f{};
    f.utime = 10;
    ring.push(f);
    ring.push_record(0, Mark{3, 2.5}, 20);
    f.utime = 30;
    ring.push(f);
    pub.drain();
    EXPECT_FALSE(pub.failed()) << pub.error();
    EXPECT_EQ(pub.recorded(), 3);
    writer.finish("completed", 1706702500);
  }
  lcm::LogFile log(log_path, "r");
  std::vector<std::string> order;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    order.push_back(e->channel);
    if (e->channel == "BWS_PROTOCOL") {
      protocol_event_t p;
      p.decode(e->data, 0, e->datalen);
      EXPECT_EQ(p.phase_index, 3);
      EXPECT_EQ(p.text, "value 2.500000");
      EXPECT_EQ(e->timestamp, 20);
    }
  }
  EXPECT_EQ(order, (std::vector<std::string>{"BWS_FORCE", "BWS_PROTOCOL", "BWS_FORCE"}));
}

TEST(Publisher, RefusesALiveUrlThatCannotOpen) {
  test::TempDir tmp("bws-publisher");
  capture::SessionWriter writer(options(tmp.path()));
  MessageRing ring(8, 4096, MessageRing::WhenFull::Drop);
  try {
    Publisher pub(ring, writer, "nosuchprovider://x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nosuchprovider://x"), std::string::npos);
  }
}

}  // namespace
}  // namespace bws::control
