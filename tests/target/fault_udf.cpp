// Not a ttest binary: executes a permanently undefined instruction. The
// board's fault handler must report it over semihosting and exit with
// target::kExitFault (checked by cmake/run_expect.cmake).
#include "board/qemu_common/target_io.hpp"

int main() {
  phalanx::target::write("fault_udf: executing UDF\n");
  asm volatile("udf #0x42");
  phalanx::target::write("fault_udf: survived UDF?!\n");
  return 0;
}
