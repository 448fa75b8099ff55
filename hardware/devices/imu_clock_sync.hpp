#pragma once
// Aligns one sensor's device clock to the engine clock from (device time,
// receive time) pairs: engine(d) = ref_engine + (d - ref_device) * (1 + drift).
//
// Why a lower envelope: a frame's receive time is its sample time plus a
// transport delay that is never negative but jitters upwards (bus load,
// gateway buffering). A least-squares fit through all points would be biased
// late by the mean delay and pulled by spikes; instead the fit goes through
// the EARLIEST arrivals: the window is cut into blocks, the minimum of
// (receive - device) is taken per block, and a line is fitted (Eigen, least
// squares) through the block minima. Its slope is the drift, its value the
// offset. The mapped time is therefore "sample time + minimum transport
// latency"; Config::min_latency_us subtracts a known minimum.
//
// Clock jumps: a sample whose residual against the model exceeds
// jump_threshold_us (either sign) is held back as suspect. confirm_samples
// consecutive suspects that agree with each other (within the threshold)
// are a JUMP: the window restarts from them, keeping the drift (a property of
// the oscillator, which a jump does not change), and add() reports
// Result::Jump with the size of the step -- never silently. A suspect that is
// followed by a normal sample was a late frame: it is dropped (Result::Late).
//
// Fixed-size state, no allocation: runs on the receiving thread.

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace bws::devices {

class ImuClockSync {
 public:
  struct Config {
    int block_samples = 50;           // samples per lower-envelope block (0.5 s at 100 Hz; window 8 s)
    int64_t jump_threshold_us = 20'000;
    int confirm_samples = 3;
    int64_t min_latency_us = 0;       // known minimum transport latency, subtracted
    double max_drift = 500e-6;        // |drift| is clamped to this (crystal oscillators: < 100 ppm)
  };
  static constexpr int kBlocks = 16;  // window = kBlocks * block_samples samples

  enum class Result : uint8_t { Accepted, Suspect, Late, Jump };

  ImuClockSync();
  explicit ImuClockSync(const Config& config);

  // Feeds one sample. For Accepted and Jump, engine_us is the sample's time on
  // the engine clock. For Jump, jump_us is the estimated step of the device
  // clock relative to the engine clock (positive = device clock jumped ahead).
  // Suspect: held back (engine_us not set). Late: the previous suspect was a
  // late frame and is dropped; this sample is Accepted-equivalent and mapped.
  Result add(int64_t device_us, int64_t receive_us, int64_t& engine_us, int64_t& jump_us);

  bool synced() const { return count_ > 0; }
  double drift() const { return drift_; }
  // engine - device at device time d.
  double offset_at(int64_t device_us) const;
  int64_t to_engine(int64_t device_us) const;
  uint64_t jumps() const { return jumps_; }
  uint64_t late() const { return late_; }
  const Config& config() const { return cfg_; }

 private:
  struct Point {
    int64_t device_us;
    double offset_us;  // receive - device
  };
  void accept(int64_t device_us, int64_t receive_us);
  void refit();
  void restart(int64_t device_us, double offset_us);

  Config cfg_;
  std::array<Point, kBlocks> block_min_{};  // ring of finished blocks' minima
  int blocks_ = 0;
  int block_head_ = 0;
  Point current_{};                         // minimum of the block being filled
  int current_n_ = 0;
  uint64_t count_ = 0;

  double drift_ = 0.0;
  int64_t ref_device_us_ = 0;
  double ref_offset_us_ = 0.0;

  std::array<Point, 8> suspects_{};
  int suspect_n_ = 0;
  uint64_t jumps_ = 0;
  uint64_t late_ = 0;
};

}  // namespace bws::devices
