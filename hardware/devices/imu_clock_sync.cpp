#include "hardware/devices/imu_clock_sync.hpp"

#include "core/error.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <string>

namespace bws::devices {

ImuClockSync::ImuClockSync() : ImuClockSync(Config{}) {}

ImuClockSync::ImuClockSync(const Config& config) : cfg_(config) {
  if (cfg_.block_samples < 2)
    throw Error("imu clock sync: block_samples " + std::to_string(cfg_.block_samples) + " must be >= 2");
  if (cfg_.jump_threshold_us <= 0)
    throw Error("imu clock sync: jump_threshold_us " + std::to_string(cfg_.jump_threshold_us) + " must be > 0");
  if (cfg_.confirm_samples < 1 || cfg_.confirm_samples > static_cast<int>(suspects_.size()))
    throw Error("imu clock sync: confirm_samples " + std::to_string(cfg_.confirm_samples) + " must be 1..8");
}

double ImuClockSync::offset_at(int64_t device_us) const {
  return ref_offset_us_ + drift_ * static_cast<double>(device_us - ref_device_us_);
}

int64_t ImuClockSync::to_engine(int64_t device_us) const {
  return device_us + static_cast<int64_t>(std::llround(offset_at(device_us))) - cfg_.min_latency_us;
}

void ImuClockSync::restart(int64_t device_us, double offset_us) {
  blocks_ = 0;
  block_head_ = 0;
  current_ = Point{device_us, offset_us};
  current_n_ = 1;
  ref_device_us_ = device_us;
  ref_offset_us_ = offset_us;
}

void ImuClockSync::accept(int64_t device_us, int64_t receive_us) {
  const double off = static_cast<double>(receive_us - device_us);
  if (count_++ == 0) {
    restart(device_us, off);
    return;
  }
  if (current_n_ == 0 || off < current_.offset_us) current_ = Point{device_us, off};
  ++current_n_;
  const bool block_done = current_n_ >= cfg_.block_samples;
  if (block_done) {
    block_min_[block_head_] = current_;
    block_head_ = (block_head_ + 1) % kBlocks;
    blocks_ = std::min(blocks_ + 1, kBlocks);
    current_n_ = 0;
  }
  if (blocks_ < 3) {
    // Too short for a slope: offset only, from the earliest arrival so far,
    // keeping whatever drift is known (none at start, the old one after a jump).
    const double candidate = off;
    if (candidate < offset_at(device_us)) {
      ref_device_us_ = device_us;
      ref_offset_us_ = candidate;
    }
    return;
  }
  if (block_done) refit();
}

void ImuClockSync::refit() {
  // Only finished blocks: the open block's running minimum over a few samples
  // sits high, and at the end of the window it would tilt the slope.
  const int n = blocks_;
  const int64_t d0 = block_min_[0].device_us;
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    const double x = static_cast<double>(block_min_[i].device_us - d0);
    ata(0, 0) += 1.0;
    ata(0, 1) += x;
    ata(1, 1) += x * x;
    atb(0) += block_min_[i].offset_us;
    atb(1) += x * block_min_[i].offset_us;
  }
  ata(1, 0) = ata(0, 1);
  const Eigen::Vector2d ab = ata.ldlt().solve(atb);  // offset = a + b * (d - d0), least squares
  drift_ = std::clamp(ab(1), -cfg_.max_drift, cfg_.max_drift);
  // A line through the minima lies above the lowest of them by their scatter;
  // shift it down so it touches the lowest one (the envelope, not the mean).
  double shift = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = static_cast<double>(block_min_[i].device_us - d0);
    shift = std::min(shift, block_min_[i].offset_us - (ab(0) + drift_ * x));
  }
  ref_device_us_ = d0;
  ref_offset_us_ = ab(0) + shift;
}

ImuClockSync::Result ImuClockSync::add(int64_t device_us, int64_t receive_us, int64_t& engine_us, int64_t& jump_us) {
  jump_us = 0;
  if (count_ == 0) {
    accept(device_us, receive_us);
    engine_us = to_engine(device_us);
    return Result::Accepted;
  }
  const double residual = static_cast<double>(receive_us - device_us) - offset_at(device_us);
  // Earlier than the envelope by a little is a new minimum, later by a little is jitter.
  const bool suspect = std::abs(residual) > static_cast<double>(cfg_.jump_threshold_us);
  if (!suspect) {
    const bool was_late = suspect_n_ > 0;
    if (was_late) {
      late_ += static_cast<uint64_t>(suspect_n_);
      suspect_n_ = 0;
    }
    accept(device_us, receive_us);
    engine_us = to_engine(device_us);
    return was_late ? Result::Late : Result::Accepted;
  }
  const Point p{device_us, static_cast<double>(receive_us - device_us)};
  // Suspects must agree with each other to be one step, not scattered spikes.
  if (suspect_n_ > 0 && std::abs(p.offset_us - suspects_[0].offset_us) > static_cast<double>(cfg_.jump_threshold_us)) {
    late_ += static_cast<uint64_t>(suspect_n_);
    suspect_n_ = 0;
  }
  suspects_[suspect_n_++] = p;
  if (suspect_n_ < cfg_.confirm_samples) return Result::Suspect;

  // Confirmed: re-align on the suspects' earliest arrival, drift kept.
  const Point* best = &suspects_[0];
  for (int i = 1; i < suspect_n_; ++i)
    if (suspects_[i].offset_us < best->offset_us) best = &suspects_[i];
  jump_us = -static_cast<int64_t>(std::llround(best->offset_us - offset_at(best->device_us)));
  const double keep_drift = drift_;
  restart(best->device_us, best->offset_us);
  for (int i = 0; i < suspect_n_; ++i) {
    if (&suspects_[i] == best) continue;
    if (suspects_[i].offset_us < current_.offset_us) current_ = suspects_[i];
    ++current_n_;
  }
  drift_ = keep_drift;
  suspect_n_ = 0;
  ++jumps_;
  engine_us = to_engine(device_us);
  return Result::Jump;
}

}  // namespace bws::devices
