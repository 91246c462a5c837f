#pragma once
// Counts heap allocations in this process: global operator new/delete are
// replaced (all builds), and malloc/calloc/realloc are wrapped where no
// sanitizer owns them (ASan and UBSan's runtime interpose malloc itself).
#include <cstddef>

namespace phalanx::test {

/// Allocations (operator new + malloc family) since the process started.
std::size_t allocation_count();
/// True where malloc itself is counted, false where only operator new is.
bool counts_malloc();

}  // namespace phalanx::test
