#include "host_tools/glove/live_source.hpp"

namespace phalanx::glove {

LiveSource::LiveSource(GloveReader& reader, LiveSourceConfig cfg) : reader_(reader), cfg_(cfg) {
  thread_ = std::thread([this] { read_loop(); });
}

LiveSource::~LiveSource() { stop(); }

void LiveSource::stop() {
  run_.store(false);
  if (thread_.joinable()) thread_.join();
}

void LiveSource::read_loop() {
  while (run_.load()) {
    const ReadOutcome o = reader_.next();
    const SteadyTime at = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    switch (o.status) {
      case ReadStatus::sample:
        if (queue_.size() >= cfg_.queue_max) {
          queue_.pop_front();
          ++dropped_;
        }
        queue_.push_back(ArrivedSample{o.sample, at});
        break;
      case ReadStatus::glove_error:
        // 's' (one bad sample) is skipped; 'g' is the glove unplugged from its box.
        if (o.glove_error == cyberglove::kGloveUnplugged && ended_.empty()) {
          ended_ = "glove unplugged (the glove reported 'e' 'g')";
        }
        break;
      case ReadStatus::disconnected:
        if (ended_.empty()) ended_ = "glove disconnected: " + o.message;
        break;
      case ReadStatus::timeout:
      case ReadStatus::reconnected:
        break;
    }
    if (!ended_.empty()) return;  // the session stops the hand; reading on is pointless
  }
}

std::optional<ArrivedSample> LiveSource::poll(Micros now) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (queue_.empty()) return std::nullopt;
  // Only the newest counts: a session that fell behind (the burst of records
  // buffered while it started) would otherwise send stale poses late.
  dropped_ += queue_.size() - 1;
  ArrivedSample s = queue_.back();
  queue_.clear();
  s.sample.host_time_us = static_cast<std::uint64_t>(now.count());
  return s;
}

Micros LiveSource::next_poll(Micros now) const { return now + cfg_.poll_period; }

std::string LiveSource::ended() const {
  std::lock_guard<std::mutex> lock(mutex_);
  // Samples still queued go out first: the stop follows the last real sample.
  return queue_.empty() ? ended_ : std::string();
}

std::size_t LiveSource::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

}  // namespace phalanx::glove
