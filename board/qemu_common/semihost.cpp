#include "board/qemu_common/semihost.hpp"

namespace phalanx::board::semihost {
namespace {
// The console output handle, opened on first use (SYS_OPEN ":tt", mode "w").
std::int32_t g_stdout = -1;

std::int32_t console_out() {
  if (g_stdout < 0) {
    static const char tt[] = ":tt";
    const std::uint32_t block[3] = {reinterpret_cast<std::uint32_t>(tt), 4 /* "w" */, sizeof(tt) - 1};
    g_stdout = static_cast<std::int32_t>(call(Op::open, block));
  }
  return g_stdout;
}
}  // namespace

void write0(const char* s) { call(Op::write0, s); }

void write(const char* s, std::size_t n) {
  const std::int32_t h = console_out();
  if (h < 0 || n == 0) return;
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(h), reinterpret_cast<std::uint32_t>(s),
                                  static_cast<std::uint32_t>(n)};
  call(Op::write, block);
}

void exit(int code) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  call(Op::exit_extended, block);
  // Only reached if the host lacks SYS_EXIT_EXTENDED: plain SYS_EXIT keeps pass/fail.
  call(Op::exit,
       reinterpret_cast<const void*>(code == 0 ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeErrorUnknown));
  for (;;) asm volatile("wfi");
}

}  // namespace phalanx::board::semihost
