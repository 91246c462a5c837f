// The dashboard server's CPU per finger (issue 13): what `phalanx ui` does
// for each finger's telemetry, from the frame off the bus to the JSON text
// the pages get: record (history, bus load), decode (HandLink) into a
// Sample, and per stream period take_samples + telemetry_message. One
// iteration is 40 ms of one hand's traffic at the default PDO rates
// (TPDO1 every 10 ms, TPDO2/3 every 40 ms) for `fingers` fingers, so
//   cpu_pct_per_finger = CPU time per iteration / (fingers x 40 ms) x 100.
// Not counted: civetweb's WebSocket write (one per page and stream period).
#include <benchmark/benchmark.h>

#include <stdexcept>
#include <string>

#include "firmware/canopen/pdo_layout.hpp"
#include "host_tools/bus/sim_hand_bus.hpp"
#include "host_tools/ui/hand_session.hpp"
#include "host_tools/ui/ui_messages.hpp"

namespace {

namespace pdo = phalanx::canopen::pdo;

constexpr double kIterationSeconds = 0.040;
constexpr int kTpdo1PerIteration = 4;
constexpr double kPercent = 100.0;

phalanx::drivers::CanFrame tpdo(std::uint8_t number, std::uint8_t node, float q) {
  pdo::TelemetryValues v{};
  v.q = {q, 0.1F, -0.1F};
  v.qd = {0.5F, -0.5F, 0.25F};
  v.tau = {0.01F, 0.02F, 0.03F};
  v.mode = 2;
  phalanx::drivers::CanFrame f;
  const pdo::PdoSpec* spec = pdo::find(pdo::Direction::transmit, number);
  if (spec == nullptr) throw std::logic_error("no TPDO " + std::to_string(number));
  f.id = spec->cob_base + node;
  f.len = spec->length;
  pdo::pack(*spec, v, std::span<std::uint8_t>(f.data.data(), f.len));
  return f;
}

void BM_ServerPerFinger(benchmark::State& state) {
  const auto fingers = static_cast<std::size_t>(state.range(0));
  phalanx::host::SimHandBus bus(phalanx::board::sim_hand::SimHandOptions{}, false);
  phalanx::board::sim_hand::HandDescription hand = bus.hand().options().hand;
  hand.fingers.resize(fingers);
  phalanx::ui::HandSession session(bus, hand, phalanx::ui::UiParams{});
  std::vector<phalanx::drivers::CanFrame> frames;
  for (int k = 0; k < kTpdo1PerIteration; ++k) {
    for (const auto& f : hand.fingers) frames.push_back(tpdo(1, f.node, 0.01F * static_cast<float>(k)));
    if (k == 1) {
      for (const auto& f : hand.fingers) {
        frames.push_back(tpdo(2, f.node, 0.0F));
        frames.push_back(tpdo(3, f.node, 0.0F));
      }
    }
  }
  std::size_t bytes = 0;
  for (auto _ : state) {
    for (std::size_t half = 0; half < 2; ++half) {  // two stream periods of 20 ms
      for (std::size_t i = half * frames.size() / 2; i < (half + 1) * frames.size() / 2; ++i) {
        session.record(frames[i], false);
        session.on_frame(frames[i]);
      }
      const std::string text = phalanx::ui::telemetry_message(session.take_samples());
      bytes += text.size();
      benchmark::DoNotOptimize(text.data());
    }
  }
  const double finger_s = static_cast<double>(fingers) * kIterationSeconds / kPercent;
  state.counters["cpu_pct_per_finger"] =
      benchmark::Counter(finger_s, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["json_bytes_per_finger_s"] = static_cast<double>(bytes) / static_cast<double>(state.iterations()) /
                                              (static_cast<double>(fingers) * kIterationSeconds);
}
BENCHMARK(BM_ServerPerFinger)->Arg(1)->Arg(5);

}  // namespace

BENCHMARK_MAIN();
