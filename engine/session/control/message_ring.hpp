#pragma once
// MessageRing: how messages leave the control path (DESIGN.md §3). The control
// thread encodes each LCM message straight into a preallocated slot (LCM's
// encode writes into a caller buffer and does not allocate); the publisher
// thread takes slots off the other end and hands them to capture and to live
// LCM. One producer, one consumer, lock-free.
//
// When the ring is full a real-time producer drops the message and counts it
// (the control tick never waits). A simulated-time producer (batch runs,
// replay) waits for space instead, so batch output never depends on how fast
// the disk was: the same inputs give the same log.

#include "bws/channels.hpp"

#include <atomic>
#include <cstring>
#include <type_traits>
#include <cstdint>
#include <vector>

namespace bws::control {

class MessageRing {
 public:
  enum class WhenFull { Drop, Wait };

  // capacity: slots; slot_bytes: the largest encoded message it carries.
  MessageRing(int capacity, int slot_bytes, WhenFull when_full);
  MessageRing(const MessageRing&) = delete;
  MessageRing& operator=(const MessageRing&) = delete;

  // Producer side. Encodes msg for its channel at session time utime [us].
  // Returns false when the message was dropped (ring full in Drop mode, or
  // larger than a slot). Never allocates.
  template <class Msg>
  bool push(const Msg& msg, int64_t utime) {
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
  };
  Slot* claim(int size);
  void commit(Slot* slot, int channel, int size, int64_t utime);

  const int capacity_;
  const int slot_bytes_;
  const WhenFull when_full_;
  std::vector<uint8_t> storage_;
  std::vector<Slot> slots_;
  alignas(64) std::atomic<uint64_t> head_{0};  // next slot the producer writes
  alignas(64) std::atomic<uint64_t> tail_{0};  // next slot the consumer reads
  std::atomic<int64_t> dropped_{0};
  std::atomic<int> high_water_{0};
};

}  // namespace bws::control
