#pragma once
// The hand-over of parameter sets from the command side to the control loop.
//
//   command side (one writer: SDO handler, CAN ISR or main loop)
//       staging()  -- edit fields one at a time, as SDO writes arrive
//       commit()   -- check the staging set; if good, publish a copy
//   control loop (one reader: the cycle ISR / task)
//       acquire_at_cycle_boundary() -- at the top of each cycle; the
//                                      reference stays valid until the next call
//
// Three published buffers plus the staging set (a triple buffer):
//   back    owned by the writer; commit() copies staging into it,
//   middle  shared; its index lives in one atomic word with a "fresh" flag,
//   front   owned by the reader; what the loop is using this cycle.
// commit() swaps back and middle with one atomic exchange (setting fresh);
// acquire swaps front and middle (clearing fresh) only when fresh is set.
// Neither side ever waits, and the buffer one side is using is never touched
// by the other, so the loop never sees a half-written set: a set is either
// entirely old or entirely new.
//
// Memory ordering: both exchanges are acq_rel. The writer's release orders
// its copy into the back buffer before the index that publishes it; the
// reader's acquire makes that copy visible before it reads the buffer. In the
// other direction the reader's release (its reads of the old front are done)
// pairs with the writer's acquire before the writer overwrites that buffer.
// On a Cortex-M3/M4 std::atomic<uint32_t>::exchange is LDREX/STREX with DMBs:
// lock-free and safe between thread mode and any interrupt priority (an
// interrupt between LDREX and STREX clears the exclusive monitor, and the
// exchange retries). It is not safe for two writers or two readers.
//
// A refused commit touches nothing but its return value: the active set, any
// pending (published, not yet acquired) set and the staging set stay as they
// are (discard_staging() brings staging back to the last committed set).
#include <array>
#include <atomic>
#include <cstdint>

#include "firmware/params/parameter_image.hpp"

namespace phalanx::firmware {

static_assert(std::atomic<std::uint32_t>::is_always_lock_free, "the hand-over needs a lock-free 32-bit atomic");

template <class Config>
class ParameterHandover {
 public:
  explicit ParameterHandover(const Config& initial = Config{})
      : staging_(initial), last_committed_(initial), buffers_{initial, initial, initial} {}
  ParameterHandover(const ParameterHandover&) = delete;
  ParameterHandover& operator=(const ParameterHandover&) = delete;

  // ---- writer side (command context) ---------------------------------------

  /// The set being edited. Only the writer touches it.
  [[nodiscard]] Config& staging() { return staging_; }
  [[nodiscard]] const Config& staging() const { return staging_; }
  /// The last set that commit() accepted (or the initial one).
  [[nodiscard]] const Config& last_committed() const { return last_committed_; }
  /// Staging back to the last committed set.
  void discard_staging() { staging_ = last_committed_; }

  /// Checks the staging set (ranges, then Config::validate()). If it passes,
  /// publishes a copy for the loop's next cycle boundary and returns ok; if
  /// not, returns the reason and changes nothing.
  ParamResult commit() {
    const ParamResult r = check_config(staging_);
    if (!r.ok()) return r;
    publish(staging_);
    return r;
  }

  /// Publishes a set that the caller has already checked (e.g. the one the
  /// parameter store booted, which deserialize() validated).
  void publish(const Config& cfg) {
    buffers_[back_] = cfg;
    last_committed_ = cfg;
    const std::uint32_t previous = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = previous & kIndexMask;
    commits_ = commits_ + 1U;
  }

  /// Sets accepted by commit()/publish() so far (writer side count).
  [[nodiscard]] std::uint32_t commit_count() const { return commits_; }

  // ---- reader side (control loop) ------------------------------------------

  /// Call once at the top of each cycle. Returns the newest published set
  /// (or the same one as last cycle); it is not modified until the next call.
  [[nodiscard]] const Config& acquire_at_cycle_boundary() {
    changed_ = false;
    if ((middle_.load(std::memory_order_relaxed) & kFresh) != 0U) {
      const std::uint32_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = previous & kIndexMask;
      changed_ = true;
    }
    return buffers_[front_];
  }

  /// The set acquired by the last call (reader side only).
  [[nodiscard]] const Config& active() const { return buffers_[front_]; }
  /// True if the last acquire switched to a new set.
  [[nodiscard]] bool changed_at_last_acquire() const { return changed_; }

  /// True if a published set waits for the reader (diagnostics; a snapshot).
  [[nodiscard]] bool pending() const { return (middle_.load(std::memory_order_acquire) & kFresh) != 0U; }

 private:
  static constexpr std::uint32_t kIndexMask = 0x3U;
  static constexpr std::uint32_t kFresh = 0x4U;

  // writer only
  Config staging_;
  Config last_committed_;
  std::uint32_t back_ = 2;
  std::uint32_t commits_ = 0;
  // shared
  std::array<Config, 3> buffers_;
  std::atomic<std::uint32_t> middle_{1};
  // reader only
  std::uint32_t front_ = 0;
  bool changed_ = false;
};

}  // namespace phalanx::firmware
