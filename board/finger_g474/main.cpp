// Composition root of the finger board image.
//
// The real application (firmware/app) is plugged in by replacing
// PlaceholderApp with it: anything with sample()/control()/background()
// taking the FingerBoard (see board.hpp). Until then the placeholder keeps
// every motor output off, samples the sensors at the loop rate, and answers
// on CAN: it sends a status frame every 100 loop steps (id 0x700 + node,
// payload: sample count, control steps, overruns, temperature raw).
#include <cstdint>

#include "board/finger_g474/board.hpp"

namespace {

using namespace phalanx;
using board::g474::FingerBoard;

constexpr std::uint32_t kNodeId = 1;

class PlaceholderApp {
 public:
  void sample(FingerBoard& b) {
    for (std::size_t i = 0; i < 3; ++i) position_[i] = b.encoder[i]->update();
    (void)b.adc->poll();
  }
  void control(FingerBoard& b) {
    // No controller yet: outputs stay in the safe state.
    board::g474::all_outputs_off(b);
  }
  void background(FingerBoard& b) {
    b.can->poll();
    drivers::CanFrame rx{};
    while (b.can->receive(rx)) ++rx_count_;
    const std::uint32_t steps = b.stats.control_steps;
    if (steps - last_status_ >= 100) {
      last_status_ = steps;
      drivers::CanFrame f{};
      f.id = 0x700 + kNodeId;
      f.len = 8;
      put16(f, 0, b.stats.samples);
      put16(f, 2, steps);
      put16(f, 4, b.stats.overruns);
      put16(f, 6, b.adc->latest(3));
      (void)b.can->send(f);
    }
    __asm__ volatile("wfi");  // sleep until the next interrupt
  }

 private:
  static void put16(drivers::CanFrame& f, std::size_t at, std::uint32_t v) {
    f.data[at] = static_cast<std::uint8_t>(v);
    f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
  }
  std::int32_t position_[3]{};
  std::uint32_t rx_count_ = 0;
  std::uint32_t last_status_ = 0;
};

PlaceholderApp g_app;

}  // namespace

int main() {
  const board::g474::BoardConfig config{};
  FingerBoard& b = board::g474::init_board(config);
  board::g474::run_finger(g_app, b, config);
}
