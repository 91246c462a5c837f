// Composition root of the finger board image: the finger application
// (firmware/app, FingerApp<float, G474Io>) on the STM32G474.
//
// Boot: init_board() (clocks, drivers, outputs off) -> the parameter store
// boots from its two flash slots (bank 2, the last four 2 KiB pages,
// 0x0807'E000: slot A = pages 0-1, slot B = pages 2-3 of that window; the
// newest valid slot, else the defaults) -> the set is published to the
// application -> the loop starts at the set's rate (TIM6) -> run_finger().
//
// Contexts (board.hpp):
//   TIM6 ISR, priority 0    FingerFirmware::sample()  -> app.on_sample()
//   PendSV, priority 15     FingerFirmware::control() -> app.on_control()
//   thread mode             FingerFirmware::background(): the command side.
//
// The command side has no bus yet: CANopen (SDO for parameters, RPDO for
// set_mode / reference / heartbeat, TPDO for telemetry) comes with its own
// issue. The seam is CommandSide below: received frames are drained and
// counted, and every command the bus will carry goes through
// app.submit(); parameters through app.parameters() (commit) and
// store.store() (flash). Without commands the application stays in idle
// (outputs off) after boot, which is the safe state.
#include <cstdint>
#include <new>

#include "board/finger_g474/board.hpp"
#include "board/finger_g474/g474_io.hpp"
#include "firmware/app/finger_app.hpp"
#include "firmware/params/parameter_store.hpp"

namespace {

using namespace phalanx;
using board::g474::FingerBoard;

using Io = board::g474::G474Io<float>;
using App = firmware::FingerApp<float, Io>;
using Store = firmware::ParameterStore<firmware::FirmwareParams>;

// The parameter window (BoardConfig::param_first_page / param_pages: the
// last 4 pages of bank 2) holds the two slots, two pages each.
constexpr firmware::SlotLayout kSlots{0, 2, 2};
static_assert(Store::kSlotBytes <= 2U * 2048U, "a parameter slot must fit its two pages");

class FingerFirmware {
 public:
  FingerFirmware() : app_(io_) {}

  /// Before the loop: drivers, flash, boot set.
  void boot(FingerBoard& b) {
    io_.attach(b);
    store_.emplace(*b.param_flash);
    firmware::FirmwareParams p{};
    boot_report_ = store_.get().boot(p);
    app_.parameters().publish(p);
    io_.set_loop_period_us(p.loop.period_us());
  }
  /// The rate TIM6 starts with (BoardConfig::loop_hz needs a divisor of
  /// 1 MHz); for a period that gives none, 1 kHz, and the application's
  /// first cycle sets the exact period (apply() -> set_loop_period_us).
  [[nodiscard]] std::uint32_t loop_hz() const {
    const std::uint32_t us = io_.period_us();
    return us != 0U && 1'000'000U % us == 0U ? 1'000'000U / us : 1000U;
  }

  // ---- run_finger hooks -------------------------------------------------------------
  void sample(FingerBoard&) { app_.on_sample(); }
  void control(FingerBoard&) { app_.on_control(); }
  void background(FingerBoard& b) {
    b.can->poll();
    drivers::CanFrame rx{};
    while (b.can->receive(rx)) ++rx_frames_;  // CANopen: decode -> app_.submit() / parameters()
    __asm__ volatile("wfi");                  // sleep until the next interrupt (real silicon; see qemu_common for QEMU)
  }

 private:
  // The store needs the flash driver, which exists only after init_board().
  struct StoreSlot {
    alignas(Store) unsigned char storage[sizeof(Store)];
    Store* p = nullptr;
    void emplace(drivers::FlashDevice& f) {
      p = ::new (static_cast<void*>(storage)) Store(f, kSlots, firmware::kFirmwareParamsSchema);
    }
    Store& get() { return *p; }
  };

  Io io_;
  App app_;
  StoreSlot store_;
  firmware::BootReport boot_report_{};
  std::uint32_t rx_frames_ = 0;
};

FingerFirmware g_firmware;

}  // namespace

int main() {
  board::g474::BoardConfig config{};
  FingerBoard& b = board::g474::init_board(config);
  g_firmware.boot(b);
  config.loop_hz = g_firmware.loop_hz();
  board::g474::run_finger(g_firmware, b, config);
}
