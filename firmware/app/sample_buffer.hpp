#pragma once
// Hand-over of the sampled sensors from the sampling interrupt (writer,
// highest priority) to the control step (reader, lower priority).
//
// Three slots. The writer fills a slot that is neither the published one
// nor the one the reader has claimed, then publishes it. The reader claims
// the published slot and re-checks that it is still the published one; if
// the writer published in between, it claims again. Because the writer runs
// to completion whenever it interrupts the reader (it has the higher
// priority), a claimed slot is never written while the reader copies it, and
// the reader never waits more than one extra claim.
#include <array>
#include <atomic>
#include <cstdint>

namespace phalanx::firmware {

template <class T>
class SampleBuffer {
 public:
  /// Writer (sampling interrupt).
  void write(const T& value) {
    const std::uint32_t published = published_.load(std::memory_order_relaxed);
    const std::uint32_t claimed = claimed_.load(std::memory_order_acquire);
    std::uint32_t w = 0;
    while (w == published || w == claimed) ++w;
    slots_[w] = value;
    published_.store(w, std::memory_order_release);
    count_.store(count_.load(std::memory_order_relaxed) + 1U, std::memory_order_release);
  }

  /// Reader (control step). False if nothing was ever written. `samples` is
  /// the writer's count when the copy was taken (to see missed or stale ones).
  bool read(T& out, std::uint32_t& samples) {
    std::uint32_t p = published_.load(std::memory_order_acquire);
    for (;;) {
      claimed_.store(p, std::memory_order_seq_cst);
      const std::uint32_t again = published_.load(std::memory_order_seq_cst);
      if (again == p) break;
      p = again;
    }
    samples = count_.load(std::memory_order_acquire);
    if (samples == 0U) return false;
    out = slots_[p];
    return true;
  }

 private:
  static constexpr std::uint32_t kNone = 3;
  std::array<T, 3> slots_{};
  std::atomic<std::uint32_t> published_{0};
  std::atomic<std::uint32_t> claimed_{kNone};
  std::atomic<std::uint32_t> count_{0};
};

}  // namespace phalanx::firmware
