#!/usr/bin/env bash
# Every tracked C++ source must already be formatted (.clang-format).
set -euo pipefail
clang_format="$1"
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' | grep -v '^toolchain/target_config.h$')
"$clang_format" --dry-run --Werror "${files[@]}"
echo "clang-format: ${#files[@]} files formatted"
