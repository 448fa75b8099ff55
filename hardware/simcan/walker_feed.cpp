#include "hardware/simcan/walker_feed.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bws::simcan {
namespace {

constexpr double kMaxStandS = 600.0;  // the walker's longest standing window

}  // namespace

WalkerFeed::WalkerFeed(const subject::WalkerConfig& walker, const MountingConfig& mounting,
                       const subject::ImuErrorModel& imu, uint64_t seed)
    : config_(walker),
      seed_(seed),
      body_(make_walker(false)->body()),  // validates the config here, on the caller's thread
      imu_(mounting, imu, seed ^ 0x5a5a5a5aULL),
      thread_([this] { run(); }) {}

WalkerFeed::~WalkerFeed() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  room_.notify_all();
  thread_.join();
}

std::unique_ptr<subject::VirtualWalker> WalkerFeed::make_walker(bool walking) const {
  subject::WalkerConfig c = config_;
  c.stand_s = walking ? 0.0 : kMaxStandS;
  c.speed_mps = std::clamp(c.speed_mps, 0.4, 1.8);
  return std::make_unique<subject::VirtualWalker>(c, seed_);
}

bool WalkerFeed::pop(FedSample& out, int max_wait_ms) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!filled_.wait_for(lock, std::chrono::milliseconds(max_wait_ms), [this] { return count_ > 0; })) {
    ++underruns_;
    return false;
  }
  out = ring_[static_cast<size_t>(head_)];
  head_ = (head_ + 1) % kAhead;
  --count_;
  lock.unlock();
  room_.notify_one();
  return true;
}

void WalkerFeed::run() {
  std::unique_ptr<subject::VirtualWalker> walker = make_walker(false);
  bool walking = false;
  double speed = walker->config().speed_mps;
  double standing_t_s = 0.0;  // how long the current standing walker has stood
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      room_.wait(lock, [this] { return stop_ || count_ < kAhead; });
      if (stop_) return;
    }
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
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ring_[static_cast<size_t>((head_ + count_) % kAhead)] = f;
      ++count_;
    }
    filled_.notify_one();
  }
}

}  // namespace bws::simcan
