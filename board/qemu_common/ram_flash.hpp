#pragma once
// A FlashDevice (drivers/flash/flash_device.hpp) in RAM for the emulated
// boards: MPS2 has no flash the guest can erase, so the parameter store of
// the plant-in-the-loop image keeps its two slots here (lost at reset, as
// if the part had been erased: boot then takes the defaults). Same rules as
// the real part: erase sets 0xFF, program only onto erased double words.
#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/flash/flash_device.hpp"

namespace phalanx::board {

template <std::size_t PageSize, std::size_t Pages>
class RamFlash final : public drivers::FlashDevice {
 public:
  RamFlash() { cells_.fill(kErased); }
  RamFlash(const RamFlash&) = delete;
  RamFlash& operator=(const RamFlash&) = delete;
  ~RamFlash() = default;

  [[nodiscard]] std::size_t page_size() const override { return PageSize; }
  [[nodiscard]] std::size_t page_count() const override { return Pages; }
  [[nodiscard]] drivers::FlashStatus erase(std::size_t page) override {
    if (page >= Pages) return drivers::FlashStatus::out_of_range;
    for (std::size_t i = 0; i < PageSize; ++i) cells_[page * PageSize + i] = kErased;
    return drivers::FlashStatus::ok;
  }
  [[nodiscard]] drivers::FlashStatus program(std::size_t addr, const std::uint8_t* data, std::size_t len) override {
    if (addr % kProgramUnit != 0 || len % kProgramUnit != 0) return drivers::FlashStatus::misaligned;
    if (addr > cells_.size() || len > cells_.size() - addr) return drivers::FlashStatus::out_of_range;
    for (std::size_t dw = 0; dw < len; dw += kProgramUnit) {
      for (std::size_t i = 0; i < kProgramUnit; ++i) {
        if (cells_[addr + dw + i] != kErased) return drivers::FlashStatus::not_erased;
      }
      for (std::size_t i = 0; i < kProgramUnit; ++i) cells_[addr + dw + i] = data[dw + i];
    }
    return drivers::FlashStatus::ok;
  }
  [[nodiscard]] drivers::FlashStatus read(std::size_t addr, std::uint8_t* out, std::size_t len) override {
    if (addr > cells_.size() || len > cells_.size() - addr) return drivers::FlashStatus::out_of_range;
    for (std::size_t i = 0; i < len; ++i) out[i] = cells_[addr + i];
    return drivers::FlashStatus::ok;
  }

 private:
  std::array<std::uint8_t, PageSize * Pages> cells_{};
};

}  // namespace phalanx::board
