#include "session/control/publisher.hpp"

#include "core/thread_role.hpp"

#include <lcm/lcm-cpp.hpp>

#include <chrono>

namespace bws::control {
namespace {

// Decodes one message of type Msg (for its CSV row) and records it with the
// ring's bytes as the log event. The decoded object is reused (this runs on
// the publisher thread only), so steady state allocates nothing beyond what
// the writer's CSV formatting needs.
template <class Msg>
void record_as(capture::SessionWriter& writer, const MessageRing::View& v) {
  static thread_local Msg msg;
  if (msg.decode(v.data, 0, v.size) != v.size)
    throw Error(std::string("capture ring: a ") + Msg::getTypeName() + " message did not decode (" +
                std::to_string(v.size) + " bytes)");
  writer.publish_encoded(msg, v.data, v.size, v.utime);
}

using RecordFn = void (*)(capture::SessionWriter&, const MessageRing::View&);
constexpr RecordFn kRecord[] = {
#define BWS_RECORD_FN(CHANNEL, type) &record_as<type>,
    BWS_FOR_EACH_CHANNEL(BWS_RECORD_FN)
#undef BWS_RECORD_FN
};

}  // namespace

Publisher::Publisher(MessageRing& ring, capture::SessionWriter& writer, const std::string& live_url)
    : ring_(ring), writer_(writer) {
  if (!live_url.empty()) {
    live_ = std::make_unique<lcm::LCM>(live_url);
    if (!live_->good()) throw Error("live LCM '" + live_url + "' could not be opened (for udpm: is there a multicast route?)");
  }
}

Publisher::~Publisher() { stop(); }

void Publisher::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void Publisher::stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

void Publisher::run() {
  // Poll: the control thread never signals (a wake-up is a syscall on its
  // path). 5 ms of latency here is far inside the 100 ms capture bound and
  // below a console's 100 Hz; polling every 1 ms cost 2.2 % of a core in
  // wake-ups alone on the build machine (tests/bench/capture/bench_capture_overhead),
  // 5 ms a fifth of that. The ring holds seconds of messages.
  constexpr auto kPollInterval = std::chrono::milliseconds(5);
  yield_to_control(kCapturePriority);  // core/thread_role.hpp: the control thread comes first
  while (running_.load(std::memory_order_acquire)) {
    drain();
    ring_.wait_for_messages(kPollInterval);  // a batch producer waiting for space wakes it
  }
  drain();
}

void Publisher::drain() {
  MessageRing::View v;
  while (ring_.peek(v)) {
    handle(v);
    ring_.release();
  }
}

void Publisher::on_record(int kind, RecordHandler handler) {
  BWS_DEMAND(kind >= 0 && !running_.load());
  if (handlers_.size() <= static_cast<size_t>(kind)) handlers_.resize(static_cast<size_t>(kind) + 1);
  handlers_[static_cast<size_t>(kind)] = std::move(handler);
}

void Publisher::handle(const MessageRing::View& v) {
  if (v.is_record()) {
    const auto kind = static_cast<size_t>(v.record_kind());
    BWS_DEMAND(kind < handlers_.size() && handlers_[kind]);  // a record nobody formats is a wiring bug
    handlers_[kind](*this, v);
    return;
  }
  republish(channels::kAll[static_cast<size_t>(v.channel)].channel.data(), v.data, v.size);
  record_guarded([&] { kRecord[v.channel](writer_, v); });
}

void Publisher::republish(const char* channel, const uint8_t* data, int size) {
  if (live_) live_->publish(channel, data, static_cast<unsigned>(size));
}

void Publisher::fail(const std::string& what) {
  std::lock_guard<std::mutex> lock(error_mutex_);
  if (error_.empty()) error_ = what;
  failed_.store(true, std::memory_order_release);
}

std::string Publisher::error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return error_;
}

}  // namespace bws::control
