#pragma once
// SYNC producer (CiA 301 §7.2.5): sends the SYNC object (COB-ID 0x080) every
// period, driven by the caller's tick. Deadlines are start + k * period, as in
// PeriodicSchedule: a late tick sends one SYNC and skips the missed ones
// (counted) rather than bursting. With a counter overflow value of 2..240 the
// frame carries a 1-byte counter 1..overflow (CiA 301 object 0x1019); 0 means
// no counter (empty frame). Control-thread safe.

#include "hardware/can/bus.hpp"

#include <cstdint>

namespace bws::canopen {

class SyncProducer {
 public:
  // Throws bws::Error for period <= 0 or overflow outside {0, 2..240}.
  SyncProducer(can::Bus& bus, int64_t period_us, uint8_t counter_overflow = 0);

  // Sends a SYNC if one is due at now_us; returns whether one was sent.
  bool tick(int64_t now_us);

  uint64_t sent() const { return sent_; }
  uint64_t send_failed() const { return failed_; }
  uint64_t skipped() const { return skipped_; }
  uint8_t last_counter() const { return counter_; }

 private:
  can::Bus& bus_;
  int64_t period_us_;
  uint8_t overflow_;
  uint8_t counter_ = 0;
  bool started_ = false;
  int64_t next_us_ = 0;
  uint64_t sent_ = 0, failed_ = 0, skipped_ = 0;
};

}  // namespace bws::canopen
