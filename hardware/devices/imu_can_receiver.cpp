#include "hardware/devices/imu_can_receiver.hpp"

#include "bws/imu_sample_t.hpp"
#include "core/error.hpp"

#include <cmath>
#include <string>

namespace bws::devices {

namespace {
ImuReceiverConfig checked(const ImuReceiverConfig& c) {
  const auto bad = [](const std::string& key, const std::string& value, const char* rule) {
    throw Error("imu receiver config: " + key + " (" + value + ") " + rule);
  };
  if (c.first_node < 1 || c.first_node + kNumSegments - 1 > 127)
    bad("first_node", std::to_string(c.first_node), "must leave five node ids within 1..127");
  if (c.period_us <= 0) bad("period_us", std::to_string(c.period_us), "must be > 0");
  if (c.output_delay_us < 0) bad("output_delay_us", std::to_string(c.output_delay_us), "must be >= 0");
  if (c.max_bracket_us < c.period_us)
    bad("max_bracket_us", std::to_string(c.max_bracket_us), "must be at least period_us");
  if (c.max_hold_us < 0) bad("max_hold_us", std::to_string(c.max_hold_us), "must be >= 0");
  if (!(c.unit_tolerance > 0.0 && c.unit_tolerance < 0.5))
    bad("unit_tolerance", std::to_string(c.unit_tolerance), "must be in (0, 0.5)");
  return c;
}
}  // namespace

ImuCanReceiver::ImuCanReceiver(can::Bus& bus, const ImuReceiverConfig& config)
    : bus_(bus),
      cfg_(checked(config)),
      sensors_{Sensor(static_cast<uint8_t>(cfg_.first_node + 0), cfg_), Sensor(static_cast<uint8_t>(cfg_.first_node + 1), cfg_),
               Sensor(static_cast<uint8_t>(cfg_.first_node + 2), cfg_), Sensor(static_cast<uint8_t>(cfg_.first_node + 3), cfg_),
               Sensor(static_cast<uint8_t>(cfg_.first_node + 4), cfg_)} {}

void ImuCanReceiver::on_frame(const can::Frame& f, int64_t now_us) {
  const int base = (f.id & 0x780) == 0x180 ? 0x180 : (f.id & 0x780) == 0x280 ? 0x280 : -1;
  const int i = base < 0 ? -1 : static_cast<int>(f.id) - base - cfg_.first_node;
  if (i < 0 || i >= kNumSegments) {
    ++foreign_;
    return;
  }
  Sensor& s = sensors_[i];
  ImuWireSample w;
  switch (s.decoder.on_frame(f, w)) {
    case ImuDecode::Sample: on_sample(s, i, w, f.t_us != 0 ? f.t_us - stamp_origin_us_ : now_us); break;
    case ImuDecode::WrongLength: ++s.stats.wrong_length; break;
    case ImuDecode::Unpaired: ++s.stats.unpaired; break;
    case ImuDecode::Pending: break;
    case ImuDecode::NotImu: ++foreign_; break;
  }
}

void ImuCanReceiver::on_sample(Sensor& s, int i, const ImuWireSample& w, int64_t receive_us) {
  ++s.stats.samples;
  if (s.have_time) {
    const auto step = static_cast<uint8_t>(w.sequence - s.last_sequence);
    if (step == 0) {
      ++s.stats.duplicates;
      s.pending_status |= bws::imu_sample_t::STATUS_DUPLICATE;
      return;
    }
    s.stats.dropped += static_cast<uint64_t>(step - 1);
    if (step > 1) s.pending_status |= bws::imu_sample_t::STATUS_DROPPED;
    // Signed modular difference: unwraps the 32-bit counter; a backwards
    // step comes out negative and is the clock sync's to judge.
    s.device_us += static_cast<int32_t>(w.device_time_us - s.last_device32);
  } else {
    s.device_us = w.device_time_us;
    s.have_time = true;
  }
  s.last_device32 = w.device_time_us;
  s.last_sequence = w.sequence;

  int64_t engine_us = 0, jump_us = 0;
  const ImuClockSync::Result r = s.sync.add(s.device_us, receive_us, engine_us, jump_us);
  if (r == ImuClockSync::Result::Suspect) return;
  if (r == ImuClockSync::Result::Late) ++s.stats.late;
  if (r == ImuClockSync::Result::Jump) {
    ++s.stats.clock_jumps;
    s.pending_jump = true;
    // Samples already held keep their times: they were mapped by the alignment
    // that was right for them, so slerping across the jump stays correct.
    warnings_[(warn_head_ + warn_n_) % warnings_.size()] = ImuClockWarning{static_cast<Segment>(i), receive_us, jump_us};
    if (warn_n_ < static_cast<int>(warnings_.size())) ++warn_n_; else warn_head_ = (warn_head_ + 1) % warnings_.size();
  }

  if (w.status & kImuStatusNoOrientation) {
    ++s.stats.nan;
    s.pending_status |= bws::imu_sample_t::STATUS_NAN;
    return;
  }
  const double norm = w.q.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > cfg_.unit_tolerance) {
    ++s.stats.non_unit;
    s.pending_status |= bws::imu_sample_t::STATUS_NON_UNIT;
    return;
  }
  s.resampler.add(engine_us, w.q.normalized());
}

bool ImuCanReceiver::poll(int64_t now_us, ImuTick& out) {
  can::Frame f;
  while (bus_.receive(f)) on_frame(f, now_us);

  if (!started_) {
    bool any = false;
    for (const Sensor& s : sensors_) any |= s.stats.samples > 0;
    if (!any) return false;
    const int64_t first = now_us - cfg_.output_delay_us;
    next_tick_us_ = (first >= 0 ? (first + cfg_.period_us - 1) : first) / cfg_.period_us * cfg_.period_us;
    started_ = true;
  }
  if (now_us - cfg_.output_delay_us < next_tick_us_) return false;

  const int64_t t = next_tick_us_;
  next_tick_us_ += cfg_.period_us;
  out.frame.t_s = static_cast<double>(t) * 1e-6;
  for (int i = 0; i < kNumSegments; ++i) {
    Sensor& s = sensors_[i];
    Eigen::Quaterniond q;
    const bool ok = s.resampler.at(t, q);
    if (ok) s.last_q = q;
    out.frame.q_ws[i] = s.last_q;  // stale: the last good value, flagged
    out.frame.valid[i] = ok;
    out.status[i] = s.pending_status | (ok ? 0 : bws::imu_sample_t::STATUS_STALE);
    out.clock_jump[i] = s.pending_jump;
    if (!ok) ++s.stats.stale_ticks;
    s.pending_status = 0;
    s.pending_jump = false;
  }
  return true;
}

bool ImuCanReceiver::pop_warning(ImuClockWarning& w) {
  if (warn_n_ == 0) return false;
  w = warnings_[warn_head_];
  warn_head_ = (warn_head_ + 1) % warnings_.size();
  --warn_n_;
  return true;
}

}  // namespace bws::devices
