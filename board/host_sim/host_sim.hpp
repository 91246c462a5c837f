#pragma once
// The host_sim board: the finger application as a Linux process against the
// simulated finger. Composition root: plant, Io, emulated flash, parameter
// store, application.
//
//   BasicHostSim<float> sim({});      // plant at rest at options.start_theta
//   sim.boot();                       // store.boot() from the emulated flash, publish, first cycle
//   sim.submit(Command::set_mode(Mode::run));
//   sim.run(1000);                    // 1000 loop cycles
//
// Time: deterministic simulated time, one loop period per cycle (the plant
// is stepped by exactly that). With Options::realtime each cycle is also
// paced to the wall clock (sleep until the next period), for interactive use.
//
// The seam for the later CAN bus: commands go in through submit() (and
// parameters through commit()/store()), telemetry comes out through the
// sink set with set_telemetry_sink(), one Telemetry per cycle. Nothing else
// of the application is reached from outside in normal use (the accessors
// are for tests).
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "board/sim/finger_plant_host.hpp"
#include "board/sim/plant_io.hpp"
#include "drivers/flash/emulated_flash.hpp"
#include "firmware/app/finger_app.hpp"
#include "firmware/params/parameter_store.hpp"

namespace phalanx::board::host_sim {

using firmware::Command;
using firmware::CommandResult;
using firmware::FirmwareParams;
using firmware::Mode;

struct HostSimOptions {
  sim::PlantParams plant{};
  Eigen::Vector3d start_theta{0.6544985, 0.0, 0.6544985};  // rad (dist, abd, flex): mid-range, 37.5 deg
  std::size_t flash_page_size = 2048;                      // bytes (STM32G4 page)
  std::size_t flash_pages = 4;                             // slot A: pages 0-1, slot B: pages 2-3
  std::uint32_t flash_seed = 1;
  bool realtime = false;  // pace cycles to the wall clock
};

template <typename Scalar>
class BasicHostSim {
 public:
  using Io = sim::PlantIo<Scalar>;
  using App = firmware::FingerApp<Scalar, Io>;
  using Store = firmware::ParameterStore<FirmwareParams>;
  using Telemetry = firmware::Telemetry<Scalar>;
  using Sink = std::function<void(const Telemetry&)>;

  explicit BasicHostSim(const HostSimOptions& options = {});
  BasicHostSim(const BasicHostSim&) = delete;
  BasicHostSim& operator=(const BasicHostSim&) = delete;

  /// Power-on: the store boots from the flash (newest valid slot, or the
  /// defaults), the set is published to the application, the loop timer is
  /// set to its rate, and one cycle runs (boot -> idle).
  firmware::BootReport boot();
  /// Power cycle: a new application and a fresh plant at the start pose;
  /// the flash keeps its cells (and is rebooted if a power cut was armed).
  firmware::BootReport power_cycle();

  /// One loop cycle: keep-alive heartbeat (if set), sample, control, plant
  /// step, telemetry to the sink, wall-clock pacing (if realtime).
  void cycle();
  void run(std::uint64_t cycles);
  /// Runs until pred() or max_cycles; returns the cycles run.
  std::uint64_t run_until(const std::function<bool()>& pred, std::uint64_t max_cycles);

  CommandResult submit(const Command& c) { return app_->submit(c); }
  /// Stages and commits a set (taken by the loop at its next cycle boundary).
  firmware::ParamResult commit(const FirmwareParams& p);
  /// Commits a set and stores it in the flash (A/B store).
  firmware::StoreResult store(const FirmwareParams& p);

  /// The host side of a heartbeat: submit Command::heartbeat() every `cycles`
  /// cycles (0: off), before the cycle's control step.
  void set_keepalive(std::uint32_t cycles) { keepalive_ = cycles; }
  void set_telemetry_sink(Sink sink) { sink_ = std::move(sink); }

  [[nodiscard]] App& app() { return *app_; }
  [[nodiscard]] Io& io() { return *io_; }
  [[nodiscard]] sim::FingerPlant& plant() { return plant_; }
  [[nodiscard]] drivers::EmulatedFlash& flash() { return flash_; }
  [[nodiscard]] Store& parameter_store() { return store_; }
  [[nodiscard]] std::uint64_t cycles() const { return io_->cycles(); }
  [[nodiscard]] double time_s() const { return static_cast<double>(io_->time_us()) * 1.0e-6; }
  [[nodiscard]] double period_s() const { return static_cast<double>(io_->period_us()) * 1.0e-6; }

 private:
  void construct_app();

  HostSimOptions options_;
  sim::FingerPlant plant_;
  drivers::EmulatedFlash flash_;
  Store store_;
  std::optional<Io> io_;
  std::unique_ptr<App> app_;
  std::uint32_t keepalive_ = 0;
  std::uint64_t keepalive_count_ = 0;
  Sink sink_;
  std::chrono::steady_clock::time_point wall_start_{};
};

using HostSim = BasicHostSim<float>;

/// One telemetry line: "t=<s> mode=<m> fault=<r> id=<phase> out=<0|1>
/// q=<3> qdot=<3> tau=<3> temp=<3> ref=<3> duty=<3>" (SI units, rad).
template <typename Scalar>
std::string format_telemetry(const firmware::Telemetry<Scalar>& t);

/// The store's slot layout for the host_sim flash.
[[nodiscard]] firmware::SlotLayout host_sim_slot_layout(const HostSimOptions& o);

extern template class BasicHostSim<float>;
extern template class BasicHostSim<fixed::Q16>;

}  // namespace phalanx::board::host_sim
