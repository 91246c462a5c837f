#pragma once
// A live glove as a teleoperation source (host only): the GloveReader runs
// on a thread of its own (its next() blocks up to the reader's timeout, the
// session must not), samples go through a small queue to the session's
// poll(). The session stops the hand on what this reports:
//  - the glove says it is unplugged ('e' 'g') or the device vanishes: ended()
//    names it at once, so the hand goes idle without waiting for the stall
//    timeout;
//  - the glove stalls (no records): no samples, the session's stall timeout.
// A sample's host_time_us is the bus time of the poll that hands it over;
// `arrived` is the wall clock when the reader produced it (the latency).
// A poll hands over the newest sample and drops older ones (dropped()).
#include <atomic>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "host_tools/glove/glove_reader.hpp"
#include "host_tools/glove/teleop_session.hpp"

namespace phalanx::glove {

struct LiveSourceConfig {
  std::chrono::microseconds poll_period{1000};  // how often the session looks for a sample
  std::size_t queue_max = 64;                   // bound while nobody polls (older ones dropped)
};

class LiveSource final : public GloveSource {
 public:
  /// `reader` must be connected; it is read on this source's thread until
  /// the source is destroyed or stop() is called.
  LiveSource(GloveReader& reader, LiveSourceConfig cfg = {});
  ~LiveSource() override;
  LiveSource(const LiveSource&) = delete;
  LiveSource& operator=(const LiveSource&) = delete;

  std::optional<ArrivedSample> poll(Micros now) override;
  [[nodiscard]] Micros next_poll(Micros now) const override;
  [[nodiscard]] std::string ended() const override;

  /// Ends the reading thread (idempotent).
  void stop();
  /// Samples dropped because the session fell behind (a newer one was there).
  [[nodiscard]] std::size_t dropped() const;

 private:
  void read_loop();

  GloveReader& reader_;
  LiveSourceConfig cfg_;
  mutable std::mutex mutex_;
  std::deque<ArrivedSample> queue_;
  std::string ended_;
  std::size_t dropped_ = 0;
  std::atomic<bool> run_{true};
  std::thread thread_;
};

}  // namespace phalanx::glove
