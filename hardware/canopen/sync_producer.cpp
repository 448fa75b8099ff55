#include "hardware/canopen/sync_producer.hpp"

#include "core/error.hpp"
#include "hardware/canopen/cob_id.hpp"

namespace bws::canopen {

SyncProducer::SyncProducer(can::Bus& bus, int64_t period_us, uint8_t counter_overflow)
    : bus_(bus), period_us_(period_us), overflow_(counter_overflow) {
  if (period_us <= 0) throw Error("SYNC producer: period must be > 0 us, got " + std::to_string(period_us));
  if (counter_overflow == 1 || counter_overflow > 240)
    throw Error("SYNC producer: counter overflow must be 0 (no counter) or 2..240, got " +
                std::to_string(counter_overflow));
}

bool SyncProducer::tick(int64_t now_us) {
  if (!started_) {
    started_ = true;
    next_us_ = now_us;
  }
  if (now_us < next_us_) return false;
  const int64_t behind = (now_us - next_us_) / period_us_;  // whole periods missed
  skipped_ += static_cast<uint64_t>(behind);
  next_us_ += (behind + 1) * period_us_;
  can::Frame f;
  f.id = kSyncCobId;
  if (overflow_ != 0) {
    counter_ = static_cast<uint8_t>(counter_ >= overflow_ ? 1 : counter_ + 1);
    f.len = 1;
    f.data[0] = counter_;
  }
  if (!bus_.send(f)) {
    ++failed_;
    return false;
  }
  ++sent_;
  return true;
}

}  // namespace bws::canopen
