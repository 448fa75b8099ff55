#pragma once
// MessageRing: how messages leave the control path (DESIGN.md §3). The control
// thread encodes each LCM message straight into a preallocated slot (LCM's
// encode writes into a caller buffer and does not allocate); the publisher
// thread takes slots off the other end and hands them to capture and to live
// LCM. One producer, one consumer, lock-free.
//
// When the ring is full a real-time producer drops the message and counts it
// (the control tick never waits, and never signals: the consumer polls). A
// simulated-time producer (batch runs, replay) waits for space instead, so
// batch output never depends on how fast the disk was: the same inputs give
// the same log. It sleeps while it waits (a condition variable, woken when
// the consumer has freed half the ring), because spinning on a full ring cost
// a batch replay a sixth of its CPU time in sched_yield calls
// (tests/bench/replay/bench_replay).

#include "bws/channels.hpp"
#include "bws/texts.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <cstring>
#include <type_traits>
#include <cstdint>
#include <memory>
#include <vector>

namespace bws::control {

class MessageRing {
 public:
  enum class WhenFull { Drop, Wait };

  // capacity: messages; slot_bytes: the largest encoded message it carries.
  // The messages' bytes share one contiguous area of capacity x kMeanBytes
  // (at least twice slot_bytes), so the ring is full when either runs out.
  MessageRing(int capacity, int slot_bytes, WhenFull when_full);
  // Messages average ~150 bytes; a slot of the largest size each (4 kB)
  // spread consecutive messages over a new page apiece, and the cache misses
  // of writing and reading them were a tenth of a replay's session thread.
  static constexpr int kMeanBytes = 512;
  MessageRing(const MessageRing&) = delete;
  MessageRing& operator=(const MessageRing&) = delete;

  // Producer side. Encodes msg for its channel at session time utime [us].
  // Returns false when the message was dropped (ring full in Drop mode, or
  // larger than a slot). Never allocates.
  template <class Msg>
  bool push(const Msg& given, int64_t utime) {
    std::optional<Msg> escaped;  // only for a text holding a NUL (bws/texts.hpp)
    const Msg& msg = texts::encodable(given, escaped);
    const int size = msg.getEncodedSize();
    Slot* slot = claim(size);
    if (!slot) return false;
    msg.encode(slot->data, 0, size);
    commit(slot, channel_of<Msg>::index, size, utime);
    return true;
  }
  template <class Msg>
  bool push(const Msg& msg) {
    return push(msg, msg.utime);
  }
  // A plain record that is turned into messages on the publisher thread (for
  // example a supervisor transition, whose BWS_SAFETY text is formatted
  // there), kept in order with the messages around it. kind >= 0 selects the
  // publisher's record handler.
  template <class Record>
  bool push_record(int kind, const Record& record, int64_t utime) {
    static_assert(std::is_trivially_copyable_v<Record>, "records are copied as bytes");
    Slot* slot = claim(static_cast<int>(sizeof(Record)));
    if (!slot) return false;
    std::memcpy(slot->data, &record, sizeof(Record));
    commit(slot, kRecordChannel - kind, static_cast<int>(sizeof(Record)), utime);
    return true;
  }

  // Consumer side.
  static constexpr int kRecordChannel = -1;  // channel = kRecordChannel - kind for records
  struct View {
    int channel = -1;  // index into channels::kAll, or kRecordChannel - kind for a record
    bool is_record() const { return channel <= kRecordChannel; }
    int record_kind() const { return kRecordChannel - channel; }
    template <class Record>
    Record record() const {
      Record r;
      std::memcpy(&r, data, sizeof(Record));
      return r;
    }
    int size = 0;
    int64_t utime = 0;
    const uint8_t* data = nullptr;
  };
  // The oldest unconsumed message, if any; release() frees it.
  bool peek(View& out) const;
  void release();
  // Consumer: sleeps up to `timeout` or, in Wait mode, until a producer
  // waits for space (Drop mode: a plain sleep; its producer never signals).
  void wait_for_messages(std::chrono::nanoseconds timeout);

  int capacity() const { return capacity_; }
  int slot_bytes() const { return slot_bytes_; }
  int in_use() const;
  int high_water() const { return high_water_.load(std::memory_order_relaxed); }
  int64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  int64_t pushed() const { return static_cast<int64_t>(head_.load(std::memory_order_relaxed)); }
  // Largest encoded size among the types it carries (fixed-size fields plus
  // the strings' actual lengths); for sizing slot_bytes.
  static int largest_fixed_message();

 private:
  struct Slot {
    int channel = -1;
    int size = 0;
    int64_t utime = 0;
    uint8_t* data = nullptr;
    uint64_t data_pos = 0;  // where data starts, as a running byte position in the data area
  };
  Slot* claim(int size);
  void commit(Slot* slot, int channel, int size, int64_t utime);
  // Where a message of `size` bytes would go (data_head_, or the start of the
  // area when it would cross the end: messages are contiguous), if it fits.
  bool fits(uint64_t head, uint64_t tail, int size, uint64_t* pos) const;
  void wait_for_space(uint64_t head, int size);  // Wait mode, ring full
  bool below_resume_level(uint64_t head, uint64_t tail) const {
    return head - tail <= static_cast<uint64_t>(capacity_ / 2);
  }

  const int capacity_;
  const int slot_bytes_;
  const WhenFull when_full_;
  const size_t data_bytes_;
  // Not zeroed: a consumer reads only what a producer wrote.
  std::unique_ptr<uint8_t[]> data_;
  std::vector<Slot> slots_;
  uint64_t data_head_ = 0;  // producer only: the next free byte position

  alignas(64) std::atomic<uint64_t> head_{0};  // next slot the producer writes
  alignas(64) std::atomic<uint64_t> tail_{0};  // next slot the consumer reads
  // Wait mode only: the producer sleeps on space_ready_ when the ring is full
  // and wakes a consumer sleeping on messages_ready_; the consumer wakes the
  // producer once half the ring is free. Both flags are read with seq_cst
  // against the index stores, so neither side can miss the other's wake-up.
  alignas(64) std::atomic<bool> producer_waiting_{false};
  std::mutex wait_mutex_;
  std::condition_variable space_ready_, messages_ready_;
  std::atomic<int64_t> dropped_{0};
  std::atomic<int> high_water_{0};
};

}  // namespace bws::control
