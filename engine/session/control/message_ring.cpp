#include "session/control/message_ring.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <thread>

namespace bws::control {

MessageRing::MessageRing(int capacity, int slot_bytes, WhenFull when_full)
    : capacity_(capacity),
      slot_bytes_(slot_bytes),
      when_full_(when_full),
      data_bytes_(std::max(static_cast<size_t>(capacity) * kMeanBytes, 2 * static_cast<size_t>(std::max(slot_bytes, 0)))) {
  if (capacity < 2) throw Error("message ring capacity must be at least 2 slots, got " + std::to_string(capacity));
  if (slot_bytes < 64) throw Error("message ring slots must hold at least 64 bytes, got " + std::to_string(slot_bytes));
  data_.reset(new uint8_t[data_bytes_]);
  slots_.resize(static_cast<size_t>(capacity));
}

bool MessageRing::fits(uint64_t head, uint64_t tail, int size, uint64_t* pos) const {
  if (head - tail >= static_cast<uint64_t>(capacity_)) return false;
  uint64_t start = data_head_;
  const uint64_t offset = start % data_bytes_;
  if (offset + static_cast<uint64_t>(size) > data_bytes_) start += data_bytes_ - offset;
  // The oldest unconsumed message holds the lowest byte still in use. Its slot
  // is the producer's own write and the consumer never changes it.
  const uint64_t oldest = head == tail ? start : slots_[static_cast<size_t>(tail % static_cast<uint64_t>(capacity_))].data_pos;
  if (start + static_cast<uint64_t>(size) - oldest > data_bytes_) return false;
  *pos = start;
  return true;
}

MessageRing::Slot* MessageRing::claim(int size) {
  if (size > slot_bytes_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  const uint64_t head = head_.load(std::memory_order_relaxed);
  uint64_t pos = 0;
  while (!fits(head, tail_.load(std::memory_order_acquire), size, &pos)) {
    if (when_full_ == WhenFull::Drop) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return nullptr;
    }
    wait_for_space(head, size);  // simulated time only: batch output must not depend on disk speed
  }
  Slot* slot = &slots_[static_cast<size_t>(head % static_cast<uint64_t>(capacity_))];
  slot->data_pos = pos;
  slot->data = data_.get() + pos % data_bytes_;
  return slot;
}

void MessageRing::wait_for_space(uint64_t head, int size) {
  std::unique_lock<std::mutex> lock(wait_mutex_);
  producer_waiting_.store(true, std::memory_order_seq_cst);
  messages_ready_.notify_one();
  uint64_t pos = 0;
  space_ready_.wait(lock, [&] {
    const uint64_t tail = tail_.load(std::memory_order_seq_cst);
    return below_resume_level(head, tail) && fits(head, tail, size, &pos);
  });
  producer_waiting_.store(false, std::memory_order_relaxed);
}

void MessageRing::wait_for_messages(std::chrono::nanoseconds timeout) {
  if (when_full_ == WhenFull::Drop) {
    std::this_thread::sleep_for(timeout);
    return;
  }
  std::unique_lock<std::mutex> lock(wait_mutex_);
  messages_ready_.wait_for(lock, timeout, [&] {
    return producer_waiting_.load(std::memory_order_seq_cst) &&
           head_.load(std::memory_order_acquire) != tail_.load(std::memory_order_relaxed);
  });
}

void MessageRing::commit(Slot* slot, int channel, int size, int64_t utime) {
  slot->channel = channel;
  slot->size = size;
  slot->utime = utime;
  data_head_ = slot->data_pos + ((static_cast<uint64_t>(size) + 7) & ~uint64_t{7});  // next message 8-byte aligned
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
  const uint64_t head = head_.load(std::memory_order_acquire);
  BWS_DEMAND(tail != head);
  tail_.store(tail + 1, std::memory_order_release);
  if (when_full_ == WhenFull::Drop) return;  // a real-time producer never waits
  // Look for a waiting producer every kWakeCheckEvery releases and when the
  // ring runs empty (the consumer is about to sleep): the full fence it takes
  // was, on every release, a tenth of the publisher thread. The producer waits
  // for half the ring, so it is woken within kWakeCheckEvery releases of that.
  constexpr uint64_t kWakeCheckEvery = 64;
  if ((tail + 1) % kWakeCheckEvery != 0 && tail + 1 != head) return;
  std::atomic_thread_fence(std::memory_order_seq_cst);  // orders the tail store before the flag load
  if (producer_waiting_.load(std::memory_order_relaxed) && below_resume_level(head, tail + 1)) {
    std::lock_guard<std::mutex> lock(wait_mutex_);
    space_ready_.notify_one();
  }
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
