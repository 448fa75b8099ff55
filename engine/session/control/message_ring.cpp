#include "session/control/message_ring.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <thread>

namespace bws::control {

MessageRing::MessageRing(int capacity, int slot_bytes, WhenFull when_full)
    : capacity_(capacity), slot_bytes_(slot_bytes), when_full_(when_full) {
  if (capacity < 2) throw Error("message ring capacity must be at least 2 slots, got " + std::to_string(capacity));
  if (slot_bytes < 64) throw Error("message ring slots must hold at least 64 bytes, got " + std::to_string(slot_bytes));
  storage_.assign(static_cast<size_t>(capacity) * static_cast<size_t>(slot_bytes), 0);
  slots_.resize(static_cast<size_t>(capacity));
  for (int i = 0; i < capacity; ++i) slots_[static_cast<size_t>(i)].data = storage_.data() + static_cast<size_t>(i) * slot_bytes;
}

MessageRing::Slot* MessageRing::claim(int size) {
  if (size > slot_bytes_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  const uint64_t head = head_.load(std::memory_order_relaxed);
  for (;;) {
    const uint64_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail < static_cast<uint64_t>(capacity_)) break;
    if (when_full_ == WhenFull::Drop) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return nullptr;
    }
    std::this_thread::yield();  // simulated time only: batch output must not depend on disk speed
  }
  return &slots_[static_cast<size_t>(head % static_cast<uint64_t>(capacity_))];
}

void MessageRing::commit(Slot* slot, int channel, int size, int64_t utime) {
  slot->channel = channel;
  slot->size = size;
  slot->utime = utime;
  const uint64_t head = head_.load(std::memory_order_relaxed) + 1;
  head_.store(head, std::memory_order_release);
  const int used = static_cast<int>(head - tail_.load(std::memory_order_acquire));
  if (used > high_water_.load(std::memory_order_relaxed)) high_water_.store(used, std::memory_order_relaxed);
}

bool MessageRing::peek(View& out) const {
  const uint64_t tail = tail_.load(std::memory_order_relaxed);
  if (tail == head_.load(std::memory_order_acquire)) return false;
  const Slot& s = slots_[static_cast<size_t>(tail % static_cast<uint64_t>(capacity_))];
  out.channel = s.channel;
  out.size = s.size;
  out.utime = s.utime;
  out.data = s.data;
  return true;
}

void MessageRing::release() {
  const uint64_t tail = tail_.load(std::memory_order_relaxed);
  BWS_DEMAND(tail != head_.load(std::memory_order_acquire));
  tail_.store(tail + 1, std::memory_order_release);
}

int MessageRing::in_use() const {
  return static_cast<int>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
}

int MessageRing::largest_fixed_message() {
  int largest = 0;
#define BWS_RING_SIZE(CHANNEL, type) largest = std::max(largest, type{}.getEncodedSize());
  BWS_FOR_EACH_CHANNEL(BWS_RING_SIZE)
#undef BWS_RING_SIZE
  return largest;
}

}  // namespace bws::control
