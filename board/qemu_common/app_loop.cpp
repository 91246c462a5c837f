#include "board/qemu_common/app_loop.hpp"

#include "board/qemu_common/loop_clock.hpp"
#include "board/qemu_common/mps2.hpp"

namespace phalanx::board {
namespace {
void* g_ctx = nullptr;
AppLoop::Hook g_sample = nullptr;
AppLoop::Hook g_control = nullptr;
AppLoop::Pacing g_pacing = AppLoop::Pacing::back_to_back;
volatile std::uint32_t g_samples = 0;
volatile std::uint32_t g_controls = 0;
volatile std::uint32_t g_overruns = 0;
std::uint32_t g_period_us = 0;

void on_tick() {
  using namespace mps2;
  g_samples = g_samples + 1U;
  if ((reg(kScbIcsr) & kIcsrPendSvSet) != 0U) g_overruns = g_overruns + 1U;
  if (g_sample != nullptr) g_sample(g_ctx);
  reg(kScbIcsr) = kIcsrPendSvSet;
}
}  // namespace

void AppLoop::install(void* ctx, Hook sample, Hook control, Pacing pacing) {
  using namespace mps2;
  LoopClock::stop();
  g_ctx = ctx;
  g_sample = sample;
  g_control = control;
  g_pacing = pacing;
  g_samples = 0U;
  g_controls = 0U;
  g_overruns = 0U;
  // PendSV lowest (SHPR3[23:16]); SysTick highest (LoopClock::install).
  reg(kScbShpr3) = (reg(kScbShpr3) & 0xFF00'FFFFU) | (0xE0U << 16);
  LoopClock::install(&on_tick, 0x00U);
  if (pacing == Pacing::timer && g_period_us != 0U) set_period_us(g_period_us);
}

void AppLoop::set_period_us(std::uint32_t us) {
  g_period_us = us;
  if (g_pacing == Pacing::timer && g_sample != nullptr) {
    (void)LoopClock::start_cycles(us * (mps2::kSysClkHz / 1'000'000U));
  }
}

void AppLoop::run_period() {
  const std::uint32_t before = g_controls;
  if (g_pacing == Pacing::back_to_back) {
    LoopClock::pend();  // SysTick, then PendSV tail-chained, both above thread mode
  }
  while (g_controls == before) {
  }
}

void AppLoop::stop() {
  LoopClock::stop();
  g_sample = nullptr;
  g_control = nullptr;
}

std::uint32_t AppLoop::samples() { return g_samples; }
std::uint32_t AppLoop::control_steps() { return g_controls; }
std::uint32_t AppLoop::overruns() { return g_overruns; }
std::uint32_t AppLoop::period_us() { return g_period_us; }

}  // namespace phalanx::board

extern "C" void PendSV_Handler() noexcept {
  using namespace phalanx::board;
  if (g_control != nullptr) g_control(g_ctx);
  g_controls = g_controls + 1U;
}
