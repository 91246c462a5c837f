#!/bin/bash
# The glove station on another host (issue 12, `glove teleop --dds`): host A
# runs `phalanx bridge --bus sim`, host B `phalanx glove teleop --dds` on a
# synthetic glove recording (2 s, 100 Hz, nominal calibration). Every sample
# must be accepted (none refused), the references must reach every finger's
# RPDO1, and when the recording ends every finger must be commanded idle
# within the bridge's teleop_stall_timeout + 10 ms of its last new
# reference (as local teleop; + 50 ms slack for a loaded host's wall clock),
# with no reference after it and no idle before it. (The shaping itself, against local teleop's
# ReferenceShaper: test_bridge_teleop.)
#
# usage: glove_dds.sh PHALANX BRIDGE_PEER OUTDIR [loopback]
set -u
phalanx=$1
peer=$2
out=$3
here=$(dirname "$0")
. "$here/scenario_lib.sh"
trap cleanup_hosts EXIT
rm -rf "$out" && mkdir -p "$out"
setup_hosts "${4:-}"
domain=65  # its own (other DDS tests run in parallel)
# The bridge's default teleop_stall_timeout is local teleop's 50 ms; on a
# loaded 2-core CI host the station or the bridge is sometimes descheduled
# that long (4 idles in a 2 s stream seen under ctest): 200 ms here.
stall=0.2
bound=$(awk "BEGIN { print $stall + 0.01 + 0.05 }")

CYCLONEDDS_URI=$URI_A "${RUN_A[@]}" "$phalanx" bridge --bus sim --domain $domain --sim-state none --name gloveA \
  --param teleop_stall_timeout=$stall --log "$out/bus.log" --stats "$out/bridge.json" >"$out/bridge.out" 2>&1 &
bridge=$!
pids+=("$bridge")
wait_for "$out/bridge.out" "on DDS domain" 60 || exit 1
CYCLONEDDS_URI=$URI_B "${RUN_B[@]}" "$phalanx" glove teleop --dds --domain $domain --name gloveA --station glove_pc \
  --replay synthetic:2 --calibration nominal --json "$out/station.json" >"$out/station.out" 2>&1
station_rc=$?
sleep 0.5
kill -TERM "$bridge"
wait "$bridge"

fail=0
cat "$out/station.out"
[ $station_rc = 0 ] || { echo "FAIL: the station exited $station_rc"; fail=1; }
python3 - "$out" <<'PY' || fail=1
import json, sys
out = sys.argv[1]
s = json.load(open(out + "/station.json"))
b = json.load(open(out + "/bridge.json"))
print(f"station: {s['samples']} samples in {s['duration_s']:.2f} s; bridge: {b['commands_accepted']} accepted, "
      f"{b['commands_refused']} refused ({b['last_refusal']}), {b['idles']} idles")
sys.exit(0 if s["samples"] >= 190 and b["commands_accepted"] == s["samples"] and b["commands_refused"] == 0
         and b["idles"] == 1 else 1)
PY
echo "== the recording ended: bus frames per finger (bound $bound s):"
"$peer" check-stop --log "$out/bus.log" --nodes 1,2,3,4,5 --bound-idle "$bound" || { echo "FAIL: check-stop"; fail=1; }
[ $fail = 0 ] && echo "PASS ($MODE)"
exit $fail
