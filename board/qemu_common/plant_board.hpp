#pragma once
// The plant-in-the-loop emulated board: the finger application
// (FingerApp<Scalar, PlantIo<Scalar>>) with the simulated finger compiled
// into the image in place of the motors. Composition root, the target
// counterpart of board/host_sim/host_sim.hpp (same interface where they
// overlap, so that board/sim/app_scenario.hpp drives either):
//
//   plant (board/sim FingerPlant, at rest at the start pose), PlantIo,
//   a RAM flash of 4 x 2 KiB pages (slot A = pages 0-1, slot B = 2-3, as on
//   the host_sim flash), the parameter store, the application, and the loop
//   (board/qemu_common/app_loop.hpp: sample in SysTick, control in PendSV,
//   plant and commands in thread mode).
//
//   static PlantBoard<float> b(sim::default_plant_params(), start);
//   b.boot();                        // store.boot(), publish, first cycle
//   b.submit(Command::set_mode(Mode::run));
//   for (...) b.cycle();             // one loop period each
//
// Not copyable; large (the application alone is ~8 KiB): a static.
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "board/qemu_common/app_loop.hpp"
#include "board/qemu_common/icount.hpp"
#include "board/qemu_common/ram_flash.hpp"
#include "board/sim/finger_plant.hpp"
#include "board/sim/plant_io.hpp"
#include "firmware/app/finger_app.hpp"
#include "firmware/params/parameter_store.hpp"

namespace phalanx::board {

template <typename Scalar>
class PlantBoard {
 public:
  using Io = sim::PlantIo<Scalar>;
  using App = firmware::FingerApp<Scalar, Io>;
  using Store = firmware::ParameterStore<firmware::FirmwareParams>;
  using Flash = RamFlash<2048, 4>;

  PlantBoard(const sim::PlantParams& plant, const Eigen::Vector3d& start_theta,
             AppLoop::Pacing pacing = AppLoop::Pacing::back_to_back)
      : plant_(sim::FingerPlant::create(plant)),
        store_(flash_, firmware::SlotLayout{0, 2, 2}, firmware::kFirmwareParamsSchema),
        pacing_(pacing) {
    if (!plant_) return;
    plant_->reset(start_theta);
    io_.emplace(*plant_, firmware::FirmwareParams{}.loop.period_us(), &AppLoop::set_period_us);
    app_.emplace(*io_);
  }
  PlantBoard(const PlantBoard&) = delete;
  PlantBoard& operator=(const PlantBoard&) = delete;

  /// False if the plant parameters were refused (nothing else works then).
  [[nodiscard]] bool ok() const { return plant_.has_value(); }

  /// Power-on: boot the store (newest valid slot or the defaults), start the
  /// loop clock at the set's rate, publish the set, one cycle (boot -> idle).
  firmware::BootReport boot() {
    firmware::FirmwareParams p{};
    const firmware::BootReport report = store_.boot(p);
    icount::start();
    AppLoop::install(this, &sample_hook, &control_hook, pacing_);
    io_->set_loop_period_us(p.loop.period_us());  // the board starts its clock with the stored rate
    app_->parameters().publish(p);
    cycle();
    return report;
  }

  /// One loop period: sample (SysTick) and control (PendSV), then the plant.
  void cycle() {
    AppLoop::run_period();
    io_->advance();
  }

  firmware::CommandResult submit(const firmware::Command& c) { return app_->submit(c); }
  firmware::ParamResult commit(const firmware::FirmwareParams& p) {
    app_->parameters().staging() = p;
    const firmware::ParamResult r = app_->parameters().commit();
    if (!r.ok()) app_->parameters().discard_staging();
    return r;
  }
  /// Stores a set in the flash and commits it (as BasicHostSim::store).
  firmware::StoreResult store(const firmware::FirmwareParams& p) {
    firmware::StoreResult s = store_.store(p);
    if (s.ok()) (void)commit(p);
    return s;
  }
  void stop() { AppLoop::stop(); }

  [[nodiscard]] App& app() { return *app_; }
  [[nodiscard]] Io& io() { return *io_; }
  [[nodiscard]] sim::FingerPlant& plant() { return *plant_; }
  [[nodiscard]] Store& parameter_store() { return store_; }
  [[nodiscard]] double period_s() const { return static_cast<double>(io_->period_us()) * 1.0e-6; }

  /// Instructions spent in on_control() (icount timer, +-40 per reading),
  /// over every control step and over those that ran the controller (run).
  struct ControlCost {
    std::uint64_t instructions = 0;
    std::uint32_t steps = 0;
    std::uint64_t run_instructions = 0;
    std::uint32_t run_steps = 0;
  };
  [[nodiscard]] const ControlCost& control_cost() const { return cost_; }

 private:
  static void sample_hook(void* self) { static_cast<PlantBoard*>(self)->app_->on_sample(); }
  static void control_hook(void* self) {
    auto& b = *static_cast<PlantBoard*>(self);
    const std::uint32_t t0 = icount::now();
    b.app_->on_control();
    const std::uint64_t n = icount::to_instructions(icount::now() - t0);
    b.cost_.instructions += n;
    ++b.cost_.steps;
    if (b.app_->outputs_enabled() && b.app_->mode() == firmware::Mode::run) {
      b.cost_.run_instructions += n;
      ++b.cost_.run_steps;
    }
  }

  std::optional<sim::FingerPlant> plant_;
  Flash flash_;
  Store store_;
  std::optional<Io> io_;
  std::optional<App> app_;
  AppLoop::Pacing pacing_;
  ControlCost cost_{};
};

}  // namespace phalanx::board
