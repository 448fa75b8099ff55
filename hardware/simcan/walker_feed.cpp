#include "hardware/simcan/walker_feed.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bws::simcan {
namespace {

constexpr double kMaxStandS = 600.0;  // the walker's longest standing window
// The rig takes a sample every 10 ms: an empty ring is looked at again well
// within that; a full one holds 320 ms, so its producer can nap.
constexpr auto kEmptyPoll = std::chrono::microseconds(200);
constexpr auto kFullPoll = std::chrono::milliseconds(2);

}  // namespace

WalkerFeed::WalkerFeed(const subject::WalkerConfig& walker, const MountingConfig& mounting,
                       const subject::ImuErrorModel& imu, uint64_t seed)
    : config_(walker),
      seed_(seed),
      body_(make_walker(false)->body()),  // validates the config here, on the caller's thread
      imu_(mounting, imu, seed ^ 0x5a5a5a5aULL),
      thread_([this] { run(); }) {}

WalkerFeed::~WalkerFeed() {
  stop_ = true;
  thread_.join();
}

std::unique_ptr<subject::VirtualWalker> WalkerFeed::make_walker(bool walking) const {
  subject::WalkerConfig c = config_;
  c.stand_s = walking ? 0.0 : kMaxStandS;
  c.speed_mps = std::clamp(c.speed_mps, 0.4, 1.8);
  return std::make_unique<subject::VirtualWalker>(c, seed_);
}

bool WalkerFeed::pop(FedSample& out, int max_wait_ms) {
  // Polled, not waited on a condition variable: see the header.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(max_wait_ms);
  while (!ring_.pop(out)) {
    if (std::chrono::steady_clock::now() >= deadline) {
      underruns_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    std::this_thread::sleep_for(kEmptyPoll);
  }
  return true;
}

void WalkerFeed::run() {
  std::unique_ptr<subject::VirtualWalker> walker = make_walker(false);
  bool walking = false;
  double speed = walker->config().speed_mps;
  double standing_t_s = 0.0;  // how long the current standing walker has stood
  for (;;) {
    while (ring_.size() == ring_.capacity()) {
      if (stop_) return;
      std::this_thread::sleep_for(kFullPoll);
    }
    if (stop_) return;
    const bool want_walking = walking_request_;
    if (want_walking != walking) {
      // A fresh walker (same body and seed): it steps off from standing, or stands.
      walker = make_walker(want_walking);
      walking = want_walking;
      speed = walker->config().speed_mps;
      standing_t_s = 0.0;
    } else if (!walking && walker->config().stand_s - standing_t_s < 1.0) {
      walker = make_walker(false);  // still standing: the same pose on a new standing window
      standing_t_s = 0.0;
    }
    if (walking) {
      const double v = std::clamp(speed_request_.load(), 0.4, 1.8);
      if (std::abs(v - speed) > 0.01) {
        walker->set_speed(v);
        speed = v;
      }
    }
    const subject::WalkerSample& s = walker->step();
    if (!walking) standing_t_s = s.t_s;
    FedSample f;
    f.com_height_m = s.com_height_m;
    f.frame = imu_.measure(s).frame;
    ring_.push(f);  // room was checked above, and only this thread fills it
  }
}

}  // namespace bws::simcan
