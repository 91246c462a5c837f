#!/bin/sh
# compare_scenario.sh: the closed-loop scenario's metrics on an emulated
# board against the host build's (board/sim/closed_loop_scenario.hpp).
#
#   compare_scenario.sh <qemu-system-arm> <machine> <cpu> <image.elf> <tol_float_deg> <tol_float_settle_deg> <tol_q16_deg> -- <host command...>
#
# Runs the host command (it prints `scenario ...` lines, tests/target/
# scenario_line.hpp), boots the image in QEMU (the command line of
# phalanx_qemu_command in cmake/phalanx_target.cmake), and requires, for
# every scenario line of the image, a host line of the same axis and scalar
# whose rms_deg, sse_deg, cross_peak_deg and final_deg are each within the
# tolerance (absolute, deg): q16 all four within tol_q16; float rms_deg and
# cross_peak_deg within tol_float, sse_deg and final_deg (where the finger
# came to rest in the friction band) within tol_float_settle; and the same
# saturated flag and step count. Exit 0 = match, 1 = mismatch or a failed run, 77 = skipped
# (no QEMU, or the image is not built: the cross build is a separate tree).
# With PHALANX_REQUIRE_TARGET_IMAGES=1 in the environment (toolchain/run-tests
# sets it: every preset is built before any ctest runs) a missing QEMU or
# image is a FAILURE (exit 1), never a skip.
set -u
qemu=$1 machine=$2 cpu=$3 image=$4 tol_float=$5 tol_settle=$6 tol_q16=$7
shift 7
[ "${1:-}" = "--" ] && shift

missing() {
  if [ "${PHALANX_REQUIRE_TARGET_IMAGES:-0}" = "1" ]; then
    echo "FAIL: $1 (PHALANX_REQUIRE_TARGET_IMAGES=1: the images must be there)"; exit 1
  fi
  echo "SKIP: $1"; exit 77
}
if [ ! -x "$qemu" ] && ! command -v "$qemu" >/dev/null 2>&1; then
  missing "no qemu-system-arm ($qemu)"
fi
if [ ! -f "$image" ]; then
  missing "$image is not built (build its cross preset first)"
fi

tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT

"$@" > "$tmp/host.txt" 2>&1
host_rc=$?
grep '^scenario ' "$tmp/host.txt" > "$tmp/host_lines.txt"
if [ $host_rc -ne 0 ] || [ ! -s "$tmp/host_lines.txt" ]; then
  echo "FAIL: host run (exit $host_rc):"; cat "$tmp/host.txt"; exit 1
fi

timeout 600 "$qemu" -machine "$machine" -cpu "$cpu" -nographic -serial none -monitor none \
  -chardev stdio,id=stdout0 -semihosting-config enable=on,target=native,chardev=stdout0 \
  -icount shift=0,sleep=off -kernel "$image" > "$tmp/target.txt" 2>&1
target_rc=$?
grep '^scenario ' "$tmp/target.txt" > "$tmp/target_lines.txt"
if [ $target_rc -ne 0 ] || [ ! -s "$tmp/target_lines.txt" ]; then
  echo "FAIL: $image in $machine (exit $target_rc):"; cat "$tmp/target.txt"; exit 1
fi
echo "image: $image ($machine, $cpu); file date $(date -r "$image" '+%F %T')"

awk -v tf="$tol_float" -v ts="$tol_settle" -v tq="$tol_q16" '
  function field(line, key,    i, n, kv, parts) {
    n = split(line, parts, " ")
    for (i = 2; i <= n; ++i) { split(parts[i], kv, "="); if (kv[1] == key) return kv[2] }
    return ""
  }
  function absd(x) { return x < 0 ? -x : x }
  FNR == NR { host[field($0, "axis") "/" field($0, "scalar")] = $0; next }
  {
    key = field($0, "axis") "/" field($0, "scalar")
    q16 = field($0, "scalar") == "q16"
    if (!(key in host)) { printf "FAIL %s: no host line\n", key; bad = 1; next }
    h = host[key]; ++checked
    if (field($0, "saturated") != field(h, "saturated") || field($0, "steps") != field(h, "steps")) {
      printf "FAIL %s: saturated/steps differ: target %s/%s host %s/%s\n", key,
             field($0, "saturated"), field($0, "steps"), field(h, "saturated"), field(h, "steps"); bad = 1
    }
    split("rms_deg sse_deg cross_peak_deg final_deg", names, " ")
    for (i = 1; i <= 4; ++i) {
      tol = q16 ? tq : (names[i] == "sse_deg" || names[i] == "final_deg" ? ts : tf)
      t = field($0, names[i]) + 0; v = field(h, names[i]) + 0; d = absd(t - v)
      ok = d <= tol + 0
      printf "%-4s %-16s %-15s target %.9f host %.9f |diff| %.3g (tol %s)\n", ok ? "ok" : "FAIL", key, names[i], t, v, d, tol
      if (!ok) bad = 1
    }
  }
  END { if (checked == 0) { print "FAIL: nothing compared"; bad = 1 } exit bad }
' "$tmp/host_lines.txt" "$tmp/target_lines.txt"
