#pragma once
// Engine-side receiver of the five IMU streams over CAN (frame layout:
// imu_can_frames.hpp, docs/imu-can.md).
//
// Input:  one bws::can::Bus endpoint carrying the five sensor nodes' frames.
// Output: one ImuTick per 100 Hz engine tick (t = k * period on the engine
//         clock), emitted output_delay_us after the tick so that the sample
//         after it has arrived: per sensor the slerped orientation and a
//         validity flag, plus imu_sample_t STATUS_* bits and a clock-jump flag.
//
// Per sensor: pair decoding (wrong DLC counted and ignored, unpaired frames
// counted), 32-bit device-time unwrapping, sequence gaps (dropouts) and
// duplicates, |q| check (non-unit beyond unit_tolerance -> STATUS_NON_UNIT,
// no orientation at the source -> STATUS_NAN; neither is used), device clock
// alignment (ImuClockSync: offset + drift, one-way-jitter robust, jumps
// re-aligned and reported as warnings), then resampling (ImuResampler).
//
// poll() runs on the thread that consumes the IMU stream: fixed-size state,
// no allocation, no exceptions, no formatting.

#include "core/types.hpp"
#include "hardware/can/bus.hpp"
#include "hardware/devices/imu_can_frames.hpp"
#include "hardware/devices/imu_clock_sync.hpp"
#include "hardware/devices/imu_resampler.hpp"

#include <array>
#include <cstdint>

namespace bws::devices {

struct ImuReceiverConfig {
  uint8_t first_node = 16;            // CanConfig::imu_first_node; sensor i is node first_node + i
  int64_t period_us = 10'000;         // output tick period (100 Hz)
  int64_t output_delay_us = 30'000;   // a tick is emitted this long after its time
  int64_t max_bracket_us = 25'000;    // slerp only between samples at most this far apart (one dropout)
  int64_t max_hold_us = 5'000;        // else the nearest sample, if at most this far from the tick
  double unit_tolerance = 0.01;       // | |q| - 1 | above this is STATUS_NON_UNIT
  ImuClockSync::Config clock;
};

struct ImuTick {
  ImuFrame frame;                                  // t_s = tick time [s]; q_ws, valid per segment
  std::array<int32_t, kNumSegments> status{};      // imu_sample_t STATUS_* seen since the previous tick
  std::array<bool, kNumSegments> clock_jump{};     // the sensor's clock was re-aligned since the previous tick
};

struct ImuSensorStats {
  uint64_t samples = 0;          // complete pairs decoded
  uint64_t wrong_length = 0;     // frames with a DLC other than 8 (ignored)
  uint64_t unpaired = 0;         // timing frames without their orientation frame
  uint64_t dropped = 0;          // samples missing by the sequence counter
  uint64_t duplicates = 0;
  uint64_t non_unit = 0;
  uint64_t nan = 0;
  uint64_t late = 0;             // samples dropped as implausibly late
  uint64_t clock_jumps = 0;
  uint64_t stale_ticks = 0;      // output ticks with valid = false
};

struct ImuClockWarning {
  Segment segment = Segment::Pelvis;
  int64_t engine_us = 0;         // receive time of the sample that confirmed the jump
  int64_t jump_us = 0;           // device clock step relative to the engine clock
};

class ImuCanReceiver {
 public:
  // Throws bws::Error naming the first bad config field.
  ImuCanReceiver(can::Bus& bus, const ImuReceiverConfig& config);

  // Drains the bus, then emits the next due tick, if any: call until false.
  bool poll(int64_t now_us, ImuTick& out);

  // A frame's receive stamp (Frame::t_us, when not 0) is on its bus's clock;
  // the receiver's time (poll's now_us) is that clock minus this origin.
  // A live rig sets it to the session's start on the wall clock. Default 0.
  void set_stamp_origin_us(int64_t origin_us) { stamp_origin_us_ = origin_us; }

  const ImuSensorStats& stats(Segment s) const { return sensors_[index(s)].stats; }
  const ImuClockSync& clock_sync(Segment s) const { return sensors_[index(s)].sync; }
  // Clock-jump warnings, oldest first (a ring of 16; older ones are overwritten).
  bool pop_warning(ImuClockWarning& w);
  uint64_t foreign_frames() const { return foreign_; }

 private:
  struct Sensor {
    Sensor(uint8_t node, const ImuReceiverConfig& c)
        : decoder(node), sync(c.clock), resampler(c.max_bracket_us, c.max_hold_us) {}
    ImuPairDecoder decoder;
    ImuClockSync sync;
    ImuResampler resampler;
    ImuSensorStats stats;
    bool have_time = false;
    uint32_t last_device32 = 0;
    int64_t device_us = 0;       // unwrapped
    uint8_t last_sequence = 0;
    int32_t pending_status = 0;
    bool pending_jump = false;
    Eigen::Quaterniond last_q{1, 0, 0, 0};
  };
  void on_frame(const can::Frame& f, int64_t now_us);
  void on_sample(Sensor& s, int i, const ImuWireSample& w, int64_t receive_us);

  can::Bus& bus_;
  ImuReceiverConfig cfg_;
  std::array<Sensor, kNumSegments> sensors_;
  bool started_ = false;
  int64_t next_tick_us_ = 0;
  std::array<ImuClockWarning, 16> warnings_{};
  int warn_head_ = 0, warn_n_ = 0;
  uint64_t foreign_ = 0;
  int64_t stamp_origin_us_ = 0;
};

}  // namespace bws::devices
