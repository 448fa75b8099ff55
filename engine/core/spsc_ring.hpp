#pragma once
// Fixed-capacity single-producer / single-consumer ring, lock-free: neither
// side ever blocks or allocates, so a real-time thread can be either end
// (the supervisor's transitions to the publisher; the simulated rig's walker
// samples, hardware/simcan/walker_feed.hpp). When full, push() refuses and
// the caller decides (count the loss, or wait).

#include <array>
#include <atomic>
#include <cstddef>

namespace bws {

template <class T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity is a power of two");

 public:
  // Producer side.
  bool push(const T& item) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == Capacity) return false;
    slots_[head & (Capacity - 1)] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Consumer side.
  bool pop(T& out) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  std::size_t size() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  static constexpr std::size_t capacity() { return Capacity; }

 private:
  std::array<T, Capacity> slots_{};
  std::atomic<std::size_t> head_{0};  // next slot to write (producer)
  std::atomic<std::size_t> tail_{0};  // next slot to read (consumer)
};

}  // namespace bws
