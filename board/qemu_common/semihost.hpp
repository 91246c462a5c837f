#pragma once
// ARM semihosting (the "BKPT 0xAB" interface on M-profile), as QEMU
// implements it with -semihosting-config enable=on. Used by the emulated
// boards for output and for the exit status; never on real hardware (a BKPT
// without a debugger attached is a fault there).
#include <cstddef>
#include <cstdint>

namespace phalanx::board::semihost {

enum class Op : std::uint32_t {
  open = 0x01,
  write0 = 0x04,         // NUL-terminated string to the debug console
  write = 0x05,          // buffer to a handle; returns the number of bytes NOT written
  exit = 0x18,           // AArch32: r1 = reason only -> QEMU exits 0 or 1
  exit_extended = 0x20,  // r1 -> {reason, subcode}: the subcode is the exit status
};

inline constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;
inline constexpr std::uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023;

inline std::uint32_t call(Op op, const void* arg) {
  register std::uint32_t r0 asm("r0") = static_cast<std::uint32_t>(op);
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

/// Writes a NUL-terminated string to the semihosting console.
void write0(const char* s);
/// Writes n bytes to the console's output stream (":tt" opened for writing).
void write(const char* s, std::size_t n);
/// Ends the emulation with this exit status (SYS_EXIT_EXTENDED; any int).
[[noreturn]] void exit(int code);

}  // namespace phalanx::board::semihost
