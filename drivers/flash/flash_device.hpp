#pragma once
// A NOR-like internal flash as the parameter store sees it (STM32G4-style):
//  - erase(page) sets every byte of the page to 0xFF;
//  - program() writes whole double words (8 bytes, 8-byte aligned) and only
//    onto double words that are fully erased; a double word that is not
//    erased is refused with not_erased (the earlier double words of the same
//    call have then been written, as on the real part);
//  - read() copies bytes out.
// Addresses are byte offsets from the start of the device (the real driver
// adds the bank base). Operations are synchronous: when one returns ok it is
// complete; operations take effect in the order they are issued.
//
// A slow device: a plain virtual interface is enough. The destructor is
// protected and non-virtual so that no deleting destructor (and no operator
// delete) is ever referenced from a firmware image.
#include <cstddef>
#include <cstdint>

namespace phalanx::drivers {

enum class FlashStatus : std::uint8_t {
  ok = 0,
  out_of_range,  // address/page outside the device
  misaligned,    // program address or length not a multiple of the program unit
  not_erased,    // program onto a double word that is not all 0xFF
  power_lost,    // supply gone (emulation) / brown-out detected: nothing more happens
  device_error,  // controller reported an error (write protection, ECC, timeout)
};

[[nodiscard]] constexpr const char* to_string(FlashStatus s) {
  switch (s) {
    case FlashStatus::ok:
      return "ok";
    case FlashStatus::out_of_range:
      return "out_of_range";
    case FlashStatus::misaligned:
      return "misaligned";
    case FlashStatus::not_erased:
      return "not_erased";
    case FlashStatus::power_lost:
      return "power_lost";
    case FlashStatus::device_error:
      return "device_error";
  }
  return "?";
}

class FlashDevice {
 public:
  /// Smallest programmable unit in bytes (a double word on the STM32G4).
  static constexpr std::size_t kProgramUnit = 8;
  /// Value of an erased byte.
  static constexpr std::uint8_t kErased = 0xFF;

  [[nodiscard]] virtual std::size_t page_size() const = 0;
  [[nodiscard]] virtual std::size_t page_count() const = 0;
  [[nodiscard]] virtual FlashStatus erase(std::size_t page) = 0;
  /// addr and len multiples of kProgramUnit; data holds len bytes.
  [[nodiscard]] virtual FlashStatus program(std::size_t addr, const std::uint8_t* data, std::size_t len) = 0;
  [[nodiscard]] virtual FlashStatus read(std::size_t addr, std::uint8_t* out, std::size_t len) = 0;

  [[nodiscard]] std::size_t size_bytes() const { return page_size() * page_count(); }

 protected:
  FlashDevice() = default;
  ~FlashDevice() = default;
  // Copy only for implementations that want it (snapshots of an emulation);
  // protected, so a FlashDevice& can never be sliced.
  FlashDevice(const FlashDevice&) = default;
  FlashDevice& operator=(const FlashDevice&) = default;
};

}  // namespace phalanx::drivers
