#pragma once
// What a target test or benchmark needs from its board: a console, an exit
// status, and a way to print numbers without printf (newlib's printf family
// pulls in malloc; we link none of it).
#include <cstddef>
#include <cstdint>

namespace phalanx::target {

/// Exit statuses that are not test-failure counts.
inline constexpr int kExitFault = 250;   // HardFault / MemManage / BusFault / UsageFault
inline constexpr int kExitAssert = 251;  // eigen_assert, assert(), abort(), pure virtual call
inline constexpr int kExitUnexpectedIrq = 252;
inline constexpr int kMaxFailureExit = 249;  // a failure count is clamped to this

void write(const char* s, std::size_t n);
void write(const char* s);  // NUL-terminated
[[noreturn]] void exit(int code);

/// A fixed-capacity line buffer: append text and numbers, then flush() as one write.
class Line {
 public:
  Line& text(const char* s);
  Line& dec(std::int64_t v);
  Line& udec(std::uint64_t v);
  Line& hex(std::uint32_t v);  // 0x%08x
  /// Fixed notation with `decimals` digits after the point (exponent form above 1e9).
  Line& real(double v, int decimals = 6);
  Line& ch(char c);
  void flush();  // writes the line plus '\n' and clears it
  [[nodiscard]] const char* c_str() const { return buf_; }

 private:
  static constexpr std::size_t kCap = 256;
  char buf_[kCap + 1] = {};
  std::size_t len_ = 0;
};

}  // namespace phalanx::target
