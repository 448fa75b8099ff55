#pragma once
// SDO client (CiA 301 §7.2.4.3): expedited and segmented upload (read) and
// download (write) of one object of one node.
//
// NOT for the control thread: each call blocks until the transfer ends,
// pumping the bus itself. While it waits it calls `between_polls` (if set)
// and then clock.sleep_until(now + poll_interval): with a SimClock that
// advances simulated time, so a single-threaded test can step simulated nodes
// from the hook and a timeout happens at a reproducible simulated instant.
//
// Failures throw SdoAbortError (sdo_abort.hpp): an abort from the server, or
// one this client sends itself and then raises (toggle bit not alternated,
// timeout, wrong command specifier, size mismatch).

#include "core/clock.hpp"
#include "hardware/can/bus.hpp"
#include "hardware/canopen/sdo_abort.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace bws::canopen {

struct SdoClientOptions {
  int64_t timeout_us = 1'000'000;   // per response
  int64_t poll_interval_us = 200;   // sleep between empty polls of the bus
  std::function<void()> between_polls;              // e.g. step simulated nodes
  std::function<void(const can::Frame&)> other_frame;  // frames that are not our SDO responses
  size_t max_upload_bytes = 65536;  // larger indicated sizes are aborted (out of memory)
};

class SdoClient {
 public:
  // Throws bws::Error if node is not 1..127 or the options are not positive.
  SdoClient(can::Bus& bus, Clock& clock, uint8_t node, SdoClientOptions options = {});

  std::vector<uint8_t> upload(uint16_t index, uint8_t sub);
  // Expedited for 1..4 bytes, segmented otherwise.
  void download(uint16_t index, uint8_t sub, const std::vector<uint8_t>& data);

  // Little-endian integers of whatever size the server sends (1..8 bytes).
  uint64_t upload_unsigned(uint16_t index, uint8_t sub);
  int64_t upload_signed(uint16_t index, uint8_t sub);
  std::string upload_string(uint16_t index, uint8_t sub);
  // size: 1, 2, 4 or 8 bytes; throws bws::Error if value does not fit.
  void download_integer(uint16_t index, uint8_t sub, int64_t value, size_t size);

  uint8_t node() const { return node_; }
  uint64_t transfers() const { return transfers_; }
  // Initiate responses and aborts for another object than the one asked for
  // (late answers to earlier requests), skipped.
  uint64_t stale_responses() const { return stale_responses_; }

 private:
  uint64_t upload_integer(uint16_t index, uint8_t sub, bool sign_extend);
  can::Frame await_response(SdoDirection dir, uint16_t index, uint8_t sub);
  [[noreturn]] void fail(SdoDirection dir, uint16_t index, uint8_t sub, uint32_t code, const std::string& detail);
  void send(const can::Frame& f, SdoDirection dir, uint16_t index, uint8_t sub);

  can::Bus& bus_;
  Clock& clock_;
  uint8_t node_;
  SdoClientOptions options_;
  uint64_t transfers_ = 0;
  uint64_t stale_responses_ = 0;
};

}  // namespace bws::canopen
