#pragma once
// Publisher: the thread at the far end of the MessageRing. It decodes each
// message, records it in the session folder (capture::SessionWriter: log, CSV)
// and, when a live LCM URL is given, republishes the same bytes there for the
// console, monitors and external tools (lcm-spy, lcm-logger).
//
// A capture failure (disk full, folder gone) never reaches the control thread
// as an exception: the publisher stops recording, keeps draining the ring so the
// loop never blocks on it, and reports failed() with the first error, which the
// supervisor turns into a hold. Nothing already written is lost (the writer's
// contract).

#include "session/capture/session_writer.hpp"
#include "session/control/message_ring.hpp"

#include <atomic>
#include <functional>
#include <vector>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace lcm {
class LCM;
}

namespace bws::control {

class Publisher {
 public:
  // live_url: "" = capture only; otherwise an LCM provider URL such as
  // "udpm://239.255.76.67:7667?ttl=0" or "memq://".
  Publisher(MessageRing& ring, capture::SessionWriter& writer, const std::string& live_url = "");
  ~Publisher();  // stops (drains) if still running
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  void start();  // spawns the publisher thread
  void stop();   // drains the ring, then joins; idempotent
  // Single-threaded use (tests, or a caller that owns the thread): drain now.
  void drain();

  // Records pushed with MessageRing::push_record(kind, ...) are handed to the
  // handler for their kind, on the publisher thread, in ring order; it turns
  // them into messages with emit(). Register before start().
  using RecordHandler = std::function<void(Publisher&, const MessageRing::View&)>;
  void on_record(int kind, RecordHandler handler);
  // Records msg (capture, and live LCM when enabled). Publisher thread only.
  template <class Msg>
  void emit(const Msg& given, int64_t utime) {
    std::optional<Msg> escaped;  // only for a text holding a NUL (bws/texts.hpp)
    const Msg& msg = texts::encodable(given, escaped);
    if (live_) {
      encoded_.resize(static_cast<size_t>(msg.getEncodedSize()));
      msg.encode(encoded_.data(), 0, static_cast<int>(encoded_.size()));
      republish(channel_of<Msg>::name, encoded_.data(), static_cast<int>(encoded_.size()));
    }
    record_guarded([&] { writer_.publish(channel_of<Msg>::name, msg, utime); });
  }

  bool failed() const { return failed_.load(std::memory_order_acquire); }
  std::string error() const;
  int64_t recorded() const { return recorded_.load(std::memory_order_relaxed); }
  lcm::LCM* live() const { return live_.get(); }

 private:
  void run();
  void handle(const MessageRing::View& v);
  void republish(const char* channel, const uint8_t* data, int size);
  template <class F>
  void record_guarded(F&& record) {
    if (failed()) return;
    try {
      record();
      // One writer (this thread): a plain store, not a locked read-modify-write per message.
      recorded_.store(recorded_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }
  void fail(const std::string& what);

  MessageRing& ring_;
  capture::SessionWriter& writer_;
  std::unique_ptr<lcm::LCM> live_;
  std::vector<RecordHandler> handlers_;
  std::vector<uint8_t> encoded_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> failed_{false};
  std::atomic<int64_t> recorded_{0};
  mutable std::mutex error_mutex_;
  std::string error_;
};

}  // namespace bws::control
