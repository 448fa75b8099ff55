// Five simulated IMU nodes on a VirtualBus with different clock offsets and
// drifts, one-way jitter, dropouts, a clock jump, a silent spell, bad
// quaternions and malformed frames; the receiver must give 100 Hz frames that
// match the true orientations, flag what it cannot trust, and warn on the jump.
#include "bws/imu_sample_t.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/rotation.hpp"
#include "hardware/can/virtual_bus.hpp"
#include "hardware/devices/imu_can_receiver.hpp"
#include "hardware/devices/sim_imu_node.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace bws::devices {
namespace {

constexpr int64_t kStepUs = 100;  // simulation resolution

// Sensor i turns at omega_i about its own axis: the truth at any time.
Eigen::Quaterniond truth(int i, int64_t t_us) {
  const Eigen::Vector3d axes[5] = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 1, 1}};
  const double omega = 0.5 + 0.4 * i;  // rad/s
  return Eigen::Quaterniond(Eigen::AngleAxisd(omega * t_us * 1e-6, axes[i].normalized())) *
         Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitX()));
}

struct ImuRig {
  ImuRig() {
    rx_port = hub.connect("engine");
    const SimImuClock clocks[5] = {{3'000'000, 40}, {-1'000'000, -60}, {123'456'789, 15}, {0, 95}, {4'294'000'000, -20}};
    Rng rng(7);
    for (int i = 0; i < 5; ++i) {
      ports.push_back(hub.connect("imu" + std::to_string(i)));
      SimImuLatency lat;
      lat.min_us = 200;
      lat.jitter_mean_us = 600;
      lat.spike_probability = 0.002;
      nodes.push_back(std::make_unique<SimImuNode>(*ports.back(), static_cast<uint8_t>(16 + i), clocks[i], lat, rng.fork(i)));
      drift_ppm[i] = clocks[i].drift_ppm;
      next_sample_us[i] = 1'000 * (i + 1);  // unsynchronised sensors
    }
    cfg.clock.min_latency_us = 200;
    receiver = std::make_unique<ImuCanReceiver>(*rx_port, cfg);
  }

  // Runs until end_us; calls per_tick for each emitted tick. hook(t) runs each step first.
  template <class Hook, class PerTick>
  void run(int64_t end_us, Hook hook, PerTick per_tick) {
    Rng drop_rng(99);
    for (; t < end_us; t += kStepUs) {
      clock.sleep_until(t * 1000);
      hook(t);
      for (int i = 0; i < 5; ++i) {
        if (t >= next_sample_us[i]) {
          if (drop_rng.uniform() < 0.01) nodes[i]->drop_next(1);  // 1 % dropouts
          nodes[i]->sample(t, sample_override ? sample_override(i, t) : truth(i, t));
          // The sensor samples every 10 ms of ITS clock.
          next_sample_us[i] += 10'000.0 / (1.0 + drift_ppm[i] * 1e-6);
        }
        nodes[i]->tick(t);
      }
      ImuTick tick;
      while (receiver->poll(t, tick)) per_tick(tick);
    }
  }

  SimClock clock;
  can::VirtualBus::Hub hub{&clock};
  std::unique_ptr<can::VirtualBus> rx_port;
  std::vector<std::unique_ptr<can::VirtualBus>> ports;
  std::vector<std::unique_ptr<SimImuNode>> nodes;
  double drift_ppm[5] = {};
  double next_sample_us[5] = {};
  ImuReceiverConfig cfg;
  std::unique_ptr<ImuCanReceiver> receiver;
  std::function<Eigen::Quaterniond(int, int64_t)> sample_override;
  int64_t t = 0;
};

TEST(ImuCanReceiver, AlignsFiveDriftingJitteryStreamsOntoCommon100HzTicks) {
  ImuRig rig;
  std::vector<std::vector<double>> errors(5);
  int ticks = 0, invalid = 0;
  int64_t last_tick_us = -1;
  rig.run(
      12'000'000, [](int64_t) {},
      [&](const ImuTick& tick) {
        const auto t_us = static_cast<int64_t>(std::llround(tick.frame.t_s * 1e6));
        if (last_tick_us >= 0) {
          EXPECT_EQ(t_us - last_tick_us, 10'000);
        }
        EXPECT_EQ(t_us % 10'000, 0);
        last_tick_us = t_us;
        if (t_us < 2'000'000) return;  // let the drift estimates settle
        ++ticks;
        for (int i = 0; i < 5; ++i) {
          if (!tick.frame.valid[i]) {
            ++invalid;
            EXPECT_NE(tick.status[i] & bws::imu_sample_t::STATUS_STALE, 0);
            continue;
          }
          errors[i].push_back(angle_between(tick.frame.q_ws[i], truth(i, t_us)));
        }
      });
  EXPECT_GT(ticks, 990);
  // Interpolated ticks: angle error from timing (< ~0.2 ms at up to 2.1 rad/s;
  // the rig quantises receive times to its 100 us step) and int16 quantisation
  // (~1e-4): 99 % under 0.5 mrad. A 1 ms alignment error would be 2 mrad on the
  // fastest sensor. The rare ticks with one side missing hold the nearest
  // sample (<= 5 ms away): bounded by omega * 5 ms.
  for (int i = 0; i < 5; ++i) {
    std::vector<double>& e = errors[i];
    std::sort(e.begin(), e.end());
    const std::string name = segment_name(static_cast<Segment>(i));
    RecordProperty("p99_angle_error_rad_" + name, std::to_string(e[e.size() * 99 / 100]));
    RecordProperty("max_angle_error_rad_" + name, std::to_string(e.back()));
    EXPECT_LT(e[e.size() * 99 / 100], 5e-4) << name;
    EXPECT_LT(e.back(), (0.5 + 0.4 * i) * 0.005 + 5e-4) << segment_name(static_cast<Segment>(i));
  }
  // Single dropouts are slerped across; only rare double dropouts / spikes go stale.
  RecordProperty("invalid_sensor_ticks", std::to_string(invalid) + " of " + std::to_string(5 * ticks));
  EXPECT_LT(invalid, ticks * 5 / 200);
  for (int i = 0; i < 5; ++i) {
    const ImuSensorStats& s = rig.receiver->stats(static_cast<Segment>(i));
    EXPECT_GT(s.dropped, 5u) << i;  // ~1 % of 1200
    EXPECT_EQ(s.clock_jumps, 0u) << i;
    EXPECT_EQ(s.unpaired, 0u) << i;
    // Within 10 ppm: the rig's 100 us receive-time quantisation puts the
    // envelope floor on a 100 us grid (exact receive times: test_imu_clock_sync).
    EXPECT_NEAR(rig.receiver->clock_sync(static_cast<Segment>(i)).drift() * 1e6, -rig.drift_ppm[i], 10.0) << i;
  }
  EXPECT_GT(rig.receiver->stats(Segment::ShankL).samples, 1000u) << "the 32-bit device clock wrapped on shank_l";
}

TEST(ImuCanReceiver, ClockJumpIsRealignedWithAWarning) {
  ImuRig rig;
  bool flagged = false;
  double worst_after = 0.0;
  rig.run(
      8'000'000, [&](int64_t t) { if (t == 5'000'000) rig.nodes[2]->jump_clock(750'000); },
      [&](const ImuTick& tick) {
        const auto t_us = static_cast<int64_t>(std::llround(tick.frame.t_s * 1e6));
        flagged |= tick.clock_jump[2];
        if (t_us > 5'100'000 && tick.frame.valid[2])
          worst_after = std::max(worst_after, angle_between(tick.frame.q_ws[2], truth(2, t_us)));
      });
  ImuClockWarning w;
  ASSERT_TRUE(rig.receiver->pop_warning(w));
  EXPECT_EQ(w.segment, Segment::ShankR);
  EXPECT_NEAR(static_cast<double>(w.jump_us), 750'000.0, 3'000.0);
  EXPECT_GT(w.engine_us, 5'000'000);
  EXPECT_LT(w.engine_us, 5'100'000);
  EXPECT_FALSE(rig.receiver->pop_warning(w)) << "one jump, one warning";
  EXPECT_TRUE(flagged);
  EXPECT_EQ(rig.receiver->stats(Segment::ShankR).clock_jumps, 1u);
  EXPECT_LT(worst_after, 2e-3) << "re-aligned, not silently offset by 0.75 s";
}

TEST(ImuCanReceiver, SilentSensorGoesStaleInsteadOfBeingExtrapolated) {
  ImuRig rig;
  int stale = 0;
  bool recovered = false;
  rig.run(
      4'000'000, [&](int64_t t) { if (t == 2'000'000) rig.nodes[0]->drop_next(20); },
      [&](const ImuTick& tick) {
        const auto t_us = static_cast<int64_t>(std::llround(tick.frame.t_s * 1e6));
        if (t_us > 2'010'000 && t_us < 2'190'000) {
          EXPECT_FALSE(tick.frame.valid[0]) << t_us;
          EXPECT_NE(tick.status[0] & bws::imu_sample_t::STATUS_STALE, 0);
          stale += !tick.frame.valid[0];
        }
        if (t_us > 2'300'000) recovered |= tick.frame.valid[0];
      });
  EXPECT_GE(stale, 17);
  EXPECT_TRUE(recovered);
}

TEST(ImuCanReceiver, NonUnitNanAndMalformedAreFlaggedAndNotUsed) {
  ImuRig rig;
  rig.sample_override = [](int i, int64_t t) {
    Eigen::Quaterniond q = truth(i, t);
    if (i == 3 && t >= 1'000'000 && t < 1'100'000) q.coeffs() *= 1.2;  // |q| = 1.2
    if (i == 4 && t >= 1'000'000 && t < 1'050'000) q.w() = NAN;
    return q;
  };
  int32_t seen3 = 0, seen4 = 0;
  rig.run(
      2'000'000,
      [&](int64_t t) {
        if (t == 500'000) {
          can::Frame bad;
          bad.id = 0x180 + 16;
          bad.len = 5;
          rig.ports[0]->send(bad);
        }
      },
      [&](const ImuTick& tick) {
        seen3 |= tick.status[3];
        seen4 |= tick.status[4];
        const auto t_us = static_cast<int64_t>(std::llround(tick.frame.t_s * 1e6));
        if (t_us > 1'030'000 && t_us < 1'090'000) {
          EXPECT_FALSE(tick.frame.valid[3]) << t_us;
        }
      });
  EXPECT_NE(seen3 & bws::imu_sample_t::STATUS_NON_UNIT, 0);
  EXPECT_NE(seen4 & bws::imu_sample_t::STATUS_NAN, 0);
  EXPECT_NEAR(static_cast<double>(rig.receiver->stats(Segment::ThighL).non_unit), 10.0, 1.0);
  EXPECT_NEAR(static_cast<double>(rig.receiver->stats(Segment::ShankL).nan), 5.0, 1.0);
  EXPECT_EQ(rig.receiver->stats(Segment::Pelvis).wrong_length, 1u);
}

TEST(ImuCanReceiver, RejectsBadConfigNamingKeyAndValue) {
  SimClock clock;
  can::VirtualBus::Hub hub{&clock};
  auto port = hub.connect("engine");
  ImuReceiverConfig cfg;
  cfg.max_bracket_us = 5'000;
  try {
    ImuCanReceiver rx(*port, cfg);
    FAIL();
  } catch (const bws::Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("imu receiver config: max_bracket_us (5000) must be at least period_us"));
  }
}

}  // namespace
}  // namespace bws::devices
