// Not a ttest binary: an out-of-range Eigen coefficient access. Eigen's
// eigen_assert is routed (toolchain/target_config.h) to the board's trap,
// which must report file:line and exit with target::kExitAssert, without
// pulling printf or malloc into the image (this image is link-checked too).
#include <Eigen/Core>

#include "board/qemu_common/target_io.hpp"

int main() {
  Eigen::Matrix<float, 3, 1> v = Eigen::Matrix<float, 3, 1>::Zero();
  volatile Eigen::Index i = 3;
  phalanx::target::write("eigen_assert_traps: v(3) on a 3-vector\n");
  v(i) = 1.0F;
  return static_cast<int>(v(0));
}
