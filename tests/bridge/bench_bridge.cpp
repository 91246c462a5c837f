// The bridge's own cost per finger sample (a TPDO1 from the bus to a
// JointState written on DDS), and the heap allocations per sample on that
// hot path: decode_frame() is the bridge's code alone, handle_frame() adds
// CycloneDDS's dds_write (serialisation, delivery to a local reader), so
// the difference is CycloneDDS's own. Allocations per second in steady
// state = per sample x samples per second (classic: 500/s, FD: 5000/s).
// Counted by tests/support/allocation_counter (operator new always, malloc
// where no sanitizer owns it: the counter "malloc_counted" says which).
#include <benchmark/benchmark.h>

#include "firmware/canopen/pdo_layout.hpp"
#include "host_tools/bridge/dds_bridge.hpp"
#include "host_tools/bridge/ros_types.hpp"
#include "host_tools/bridge/topics.hpp"
#include "host_tools/bus/sim_hand_bus.hpp"
#include "tests/support/allocation_counter.hpp"

namespace {

namespace pdo = phalanx::canopen::pdo;
using phalanx::bridge::DdsBridge;
constexpr std::uint32_t kBenchDomain = 73;  // its own (other DDS tests run in parallel)

struct Rig {
  Rig() : bus(board(), false), bridge(bus, bus.hand().options().hand, options()) { bridge.prepare(); }
  static phalanx::board::sim_hand::SimHandOptions board() { return {}; }
  static phalanx::bridge::BridgeOptions options() {
    phalanx::bridge::BridgeOptions o;
    o.hand_name = "bench";
    o.domain = kBenchDomain;
    return o;
  }
  phalanx::host::SimHandBus bus;
  DdsBridge bridge;
};

phalanx::drivers::CanFrame tpdo1(std::uint8_t node, float q) {
  pdo::TelemetryValues v{};
  v.q = {q, 0.1F, -0.1F};
  v.mode = 1;
  phalanx::drivers::CanFrame f;
  const pdo::PdoSpec* spec = pdo::find(pdo::Direction::transmit, 1);
  f.id = spec->cob_base + node;
  f.len = spec->length;
  pdo::pack(*spec, v, std::span<std::uint8_t>(f.data.data(), f.len));
  return f;
}

constexpr double kClassicSamplesPerS = 5 * 100;  // 5 fingers x TPDO1 at 100 Hz
constexpr double kFdSamplesPerS = 5 * 1000;      // 5 fingers x TPDO4 at 1 kHz

void report(benchmark::State& state, std::size_t allocations) {
  const double per_sample = static_cast<double>(allocations) / static_cast<double>(state.iterations());
  state.counters["allocs_per_sample"] = per_sample;
  state.counters["allocs_per_s_classic"] = per_sample * kClassicSamplesPerS;
  state.counters["allocs_per_s_fd"] = per_sample * kFdSamplesPerS;
  state.counters["malloc_counted"] = phalanx::test::counts_malloc() ? 1.0 : 0.0;
}

void BM_DecodeFingerSample(benchmark::State& state) {
  Rig rig;
  const auto frame = tpdo1(3, 0.25F);
  for (int i = 0; i < 100; ++i) (void)rig.bridge.decode_frame(frame);  // warm
  const std::size_t a0 = phalanx::test::allocation_count();
  for (auto _ : state) benchmark::DoNotOptimize(rig.bridge.decode_frame(frame));
  report(state, phalanx::test::allocation_count() - a0);
}
BENCHMARK(BM_DecodeFingerSample);

void BM_FingerSampleToDds(benchmark::State& state) {
  Rig rig;
  // A local subscriber, so that the write serialises and delivers.
  const dds_entity_t p = dds_create_participant(kBenchDomain, nullptr, nullptr);
  const dds_entity_t t =
      dds_create_topic(p, phalanx::bridge::ros::kJointStateDesc, "rt/bench/joint_states", nullptr, nullptr);
  const phalanx::bridge::Qos q = phalanx::bridge::sensor_data_qos();
  const dds_entity_t r = dds_create_reader(p, t, q.get(), nullptr);
  (void)r;
  const auto frame = tpdo1(3, 0.25F);
  for (int i = 0; i < 100; ++i) rig.bridge.handle_frame(frame);
  const std::size_t a0 = phalanx::test::allocation_count();
  for (auto _ : state) rig.bridge.handle_frame(frame);
  report(state, phalanx::test::allocation_count() - a0);
  dds_delete(p);
}
BENCHMARK(BM_FingerSampleToDds);

// The whole bridge in steady state, idle (no station): one iteration = 1 s of
// bus time of step() on the simulated hand (not paced: as fast as it runs).
// Per bus-second: 500 joint states (CycloneDDS's 2 allocations each), two
// status samples (built fresh: allocates, by design) and 20 SDO reads of the
// slow values (an SdoClient each). The count is the process's: CycloneDDS's
// own threads and the simulated hand included.
void BM_BridgeSteadyStatePerBusSecond(benchmark::State& state) {
  Rig rig;
  const dds_entity_t p = dds_create_participant(kBenchDomain, nullptr, nullptr);
  const dds_entity_t t =
      dds_create_topic(p, phalanx::bridge::ros::kJointStateDesc, "rt/bench/joint_states", nullptr, nullptr);
  const phalanx::bridge::Qos q = phalanx::bridge::sensor_data_qos();
  (void)dds_create_reader(p, t, q.get(), nullptr);
  auto bus_s = [&] { return static_cast<double>(rig.bus.now().count()) * 1e-6; };
  const double warm = bus_s() + 1.0;
  while (bus_s() < warm) rig.bridge.step();
  const std::size_t a0 = phalanx::test::allocation_count();
  const std::uint64_t s0 = rig.bridge.stats().joint_states;
  for (auto _ : state) {
    const double end = bus_s() + 1.0;
    while (bus_s() < end) rig.bridge.step();
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["allocs_per_bus_s"] = static_cast<double>(phalanx::test::allocation_count() - a0) / n;
  state.counters["joint_states_per_bus_s"] = static_cast<double>(rig.bridge.stats().joint_states - s0) / n;
  state.counters["malloc_counted"] = phalanx::test::counts_malloc() ? 1.0 : 0.0;
  dds_delete(p);
}
BENCHMARK(BM_BridgeSteadyStatePerBusSecond)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
