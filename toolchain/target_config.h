// Force-included (-include) into every C++ translation unit of a target build
// by toolchain/arm-none-eabi.cmake. Keep it tiny: it is seen by every file.
#pragma once

// Eigen on target: fixed-size only, never the heap; no debug-only checks.
#define EIGEN_NO_MALLOC 1
#define EIGEN_NO_DEBUG 1

// Eigen's default eigen_assert is assert(), whose newlib version prints
// through fiprintf and so drags in stdio and malloc. Route it to the
// project trap instead (defined by the board: it reports and stops).
#ifdef __cplusplus
extern "C" [[noreturn]] void phalanx_assert_failed(const char* file, int line);
#define eigen_assert(x) ((x) ? static_cast<void>(0) : ::phalanx_assert_failed(__FILE__, __LINE__))
#endif
