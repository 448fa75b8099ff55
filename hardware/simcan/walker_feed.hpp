#pragma once
// WalkerFeed: the virtual walker and its simulated IMUs stepped ahead on a
// thread of their own, for the free-running rig (free_rig.hpp). A walker
// step that finds a gait event re-evaluates the whole model many times
// (docs/walker.md): about 5 ms once a stride in a release build, 20 ms under
// ASan. Inside the rig's 1 ms device step that would be a pause in what the
// devices send, which the engine's 20 ms load-cell watchdog rightly takes as
// a fault. So the walker runs up to kAhead samples (320 ms) ahead here, and
// the rig takes one sample per 10 ms. The hand-over is a lock-free ring
// (core/spsc_ring.hpp): the rig's device loop runs SCHED_FIFO and must never
// wait on a lock the SCHED_OTHER walker thread holds (a priority inversion;
// a suspect for a 27 ms rig step once seen under ASan). An empty ring is
// polled for up to max_wait_ms; a full one makes the walker thread sleep.
//
// The rig steers it: set_walking() (the belt moves or has stopped: a fresh
// walker steps off from standing, or stands again) and set_speed() (the belt
// speed, held within the walker's 0.4..1.8 m/s). Both take effect on the
// samples made after the call, so up to kAhead samples late, like a person
// reacting to the belt.
//
// Simulation-side code: it allocates, and its thread is its own.

#include "core/mounting.hpp"
#include "core/spsc_ring.hpp"
#include "core/types.hpp"
#include "subject/imu_sim.hpp"
#include "subject/walker.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

namespace bws::simcan {

struct FedSample {
  double com_height_m = 0.0;  // the walker's pelvis height, unsupported
  ImuFrame frame;             // the five sensors' orientations (sensor to world)
};

class WalkerFeed {
 public:
  static constexpr int kAhead = 32;  // a power of two, for the ring
  // Throws bws::Error for an invalid walker config.
  WalkerFeed(const subject::WalkerConfig& walker, const MountingConfig& mounting, const subject::ImuErrorModel& imu,
             uint64_t seed);
  ~WalkerFeed();  // stops the thread
  WalkerFeed(const WalkerFeed&) = delete;
  WalkerFeed& operator=(const WalkerFeed&) = delete;

  // The next sample; waits up to max_wait_ms for it (the thread is normally
  // far ahead). False when none came: the caller repeats its last one.
  bool pop(FedSample& out, int max_wait_ms = 5);
  void set_walking(bool walking) { walking_request_ = walking; }
  void set_speed(double speed_mps) { speed_request_ = speed_mps; }
  const subject::BodyGeometry& body() const { return body_; }
  uint64_t underruns() const { return underruns_.load(std::memory_order_relaxed); }

 private:
  void run();
  std::unique_ptr<subject::VirtualWalker> make_walker(bool walking) const;

  subject::WalkerConfig config_;
  uint64_t seed_;
  subject::BodyGeometry body_;
  subject::ImuSimulator imu_;
  std::atomic<bool> walking_request_{false};
  std::atomic<double> speed_request_{0.0};
  std::atomic<uint64_t> underruns_{0};

  SpscRing<FedSample, kAhead> ring_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: started once everything above exists
};

}  // namespace bws::simcan
