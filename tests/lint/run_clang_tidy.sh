#!/usr/bin/env bash
# clang-tidy (.clang-tidy, warnings are errors) over the host libraries'
# sources and the control/ instantiation TU, two at a time.
#
# The phalanx CLI's files are compiled with GCC's precompiled header
# (-include .../cmake_pch.hxx, host_tools/CMakeLists.txt), which clang cannot
# read: tidy gets the compile commands without it (each file includes what it
# uses; the precompiled header only saves compile time).
set -euo pipefail
clang_tidy="$1"
build_dir="$2"
tidy_db="$(mktemp -d)"
trap 'rm -rf "$tidy_db"' EXIT
python3 - "$build_dir/compile_commands.json" "$tidy_db/compile_commands.json" <<'PY'
import json, re, sys
db = json.load(open(sys.argv[1]))
for entry in db:
    entry["command"] = re.sub(r" -Winvalid-pch| -include \S*cmake_pch\.hxx", "", entry["command"])
json.dump(db, open(sys.argv[2], "w"))
PY
mapfile -t files < <(git ls-files 'board/sim/*.cpp' 'board/host_sim/*.cpp' 'board/sim_hand/*.cpp' 'host_tools/*.cpp' \
                       'drivers/*.cpp' 'tests/lint/*.cpp')
printf '%s\n' "${files[@]}" | xargs -P 2 -n 1 "$clang_tidy" -p "$tidy_db" --quiet
echo "clang-tidy: ${#files[@]} files clean"
