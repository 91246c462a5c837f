#pragma once
// Fixed-capacity single-producer / single-consumer queue (the command
// mailbox): the producer is the command context (CAN, background loop), the
// consumer the control loop at its cycle boundary. Lock-free: head and tail
// are each written by one side only (32-bit atomics: LDR/STR with barriers
// on a Cortex-M). Capacity must be a power of two; no heap.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace phalanx::firmware {

template <class T, std::size_t Capacity>
class SpscQueue {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1U)) == 0U, "capacity must be a power of two");
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

 public:
  /// Producer side. False if full (nothing written).
  bool push(const T& item) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= Capacity) return false;
    items_[head & kMask] = item;
    head_.store(head + 1U, std::memory_order_release);
    return true;
  }
  /// Consumer side. False if empty.
  bool pop(T& out) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    if (head == tail) return false;
    out = items_[tail & kMask];
    tail_.store(tail + 1U, std::memory_order_release);
    return true;
  }
  [[nodiscard]] std::size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  static constexpr std::size_t capacity() { return Capacity; }

 private:
  static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(Capacity - 1U);
  std::array<T, Capacity> items_{};
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
};

}  // namespace phalanx::firmware
