#pragma once
// Helpers shared by the application's tests (test_app_*.cpp).
#include <array>
#include <cstdint>

#include "board/host_sim/host_sim.hpp"
#include "firmware/app/finger_params.hpp"
#include "firmware/params/parameter_image.hpp"

namespace phalanx::test {

using board::host_sim::HostSim;
using firmware::Command;
using firmware::CommandError;
using firmware::FaultReason;
using firmware::FirmwareParams;
using firmware::Mode;

/// The serialised image of a set: equality of two sets, field by field.
inline std::array<std::uint8_t, firmware::image_size_v<FirmwareParams>> image_of(const FirmwareParams& p) {
  std::array<std::uint8_t, firmware::image_size_v<FirmwareParams>> out{};
  firmware::serialize(p, firmware::kFirmwareParamsSchema, 0,
                      std::span<std::uint8_t, firmware::image_size_v<FirmwareParams>>(out));
  return out;
}

/// A booted simulation in idle.
inline void boot_to_idle(HostSim& sim) {
  (void)sim.boot();
  sim.run(2);
}

/// Cycles until the outputs are off (or max); returns how many ran.
inline std::uint64_t cycles_until_outputs_off(HostSim& sim, std::uint64_t max) {
  return sim.run_until([&] { return !sim.io().outputs_enabled(); }, max);
}

}  // namespace phalanx::test
