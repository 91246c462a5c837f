#!/bin/bash
# Packet loss (issue 12, "Loss"): CycloneDDS's Internal/Test/XmitLossiness
# drops 20 % of the packets each side sends. The station sends a ramp of
# 1000 reliable commands (500 Hz): every one must reach the bus, in order
# (bridge_peer check-order on the bus log). The best-effort joint states
# degrade (the subscriber sees fewer than the bridge wrote) without
# stalling the bridge (its loop keeps its rate, states keep flowing).
#
# usage: loss.sh PHALANX BRIDGE_PEER OUTDIR [loopback]
# PHALANX_LOSS_PEER_ARGS: more arguments of the station (the control run:
# "--max-blocking 0.1", rclcpp's blocking time, drops commands in dds_write).
set -u
phalanx=$1
peer=$2
out=$3
here=$(dirname "$0")
. "$here/scenario_lib.sh"
trap cleanup_hosts EXIT
rm -rf "$out" && mkdir -p "$out"
lossy="<Internal><Test><XmitLossiness>200</XmitLossiness></Test></Internal>"
# The station's side also holds the whole run's commands (1000 x ~250 B) in
# its writer history: the default high-water mark starts at 30 kB (~120
# commands), and under 20 % loss on a loaded machine (CI, ctest -j2) the acks
# of one stretch once took longer than the 1 s a write may block, so
# dds_write gave up on one command (stop 17's CI). What is measured here is
# the transport's reliability under loss, not the writer's flow control
# while it starves for CPU; a station on a lossy link is configured the same
# way (README, "DDS bridge").
station="<Internal><Watermarks><WhcHighInit>500 kB</WhcHighInit><WhcAdaptive>false</WhcAdaptive></Watermarks><Test><XmitLossiness>200</XmitLossiness></Test></Internal>"
setup_hosts "${4:-}" "$lossy" "$station"
domain=63  # its own (other DDS tests run in parallel)

CYCLONEDDS_URI=$URI_A "${RUN_A[@]}" "$phalanx" bridge --bus sim --domain $domain --sim-state none --name lossy \
  --param command_deadline=0.2 --param max_command_age=2 --log "$out/bus.log" --stats "$out/bridge.json" >"$out/bridge.out" 2>&1 &
bridge=$!
pids+=("$bridge")
wait_for "$out/bridge.out" "on DDS domain" 60 || exit 1
CYCLONEDDS_URI=$URI_B "${RUN_B[@]}" "$peer" listen --domain $domain --hands lossy --duration 4 --out "$out/listen.json" \
  >"$out/listen.out" 2>&1 &
listener=$!
pids+=("$listener")
CYCLONEDDS_URI=$URI_B "${RUN_B[@]}" "$peer" command --domain $domain --hand lossy --rate 500 --duration 1.998 --ramp \
  --station lossy ${PHALANX_LOSS_PEER_ARGS:-} >"$out/cmd.out" 2>&1
wait "$listener"
kill -TERM "$bridge"
wait "$bridge"

fail=0
writes=$(grep -o '{"written".*}' "$out/cmd.out")
echo "station: $writes"
python3 -c "import json,sys; w = json.loads(sys.argv[1]); sys.exit(0 if w['written'] == 1000 and w['write_failures'] == 0 else 1)" "$writes" \
  || { echo "FAIL: the station could not write every command"; fail=1; }
order=$("$peer" check-order --log "$out/bus.log" --node 1) || { echo "FAIL: commands out of order"; fail=1; }
echo "commands on the bus (1000 sent, 20 % of the packets dropped): $order"
python3 - "$out" <<'PY' || fail=1
import json, sys
out = sys.argv[1]
b = json.load(open(out + "/bridge.json"))
l = json.load(open(out + "/listen.json"))["lossy"]
c = b["command_to_rpdo_us"]
print(f"bridge: {b['commands_accepted']} commands accepted, {b['commands_refused']} refused, {b['holds']} holds, "
      f"{b['joint_states']} joint states written, {b['loops']} loops in {b['wall_s']:.1f} s; "
      f"subscriber: {l['states']} joint states ({100.0 * l['states'] / max(b['joint_states'], 1):.0f} %)")
print(f"command -> RPDO1 under loss: median {c['median'] / 1e3:.1f} ms, p99 {c['p99'] / 1e3:.1f} ms")
ok = b["commands_accepted"] == 1000
ok = ok and 0 < l["states"] < b["joint_states"]
ok = ok and b["loops"] > 0.5 * b["wall_s"] / 0.001  # the loop was not stalled by the losses
sys.exit(0 if ok else 1)
PY
d=$(echo "$order" | python3 -c "import json,sys; print(json.load(sys.stdin)['distinct_references'])")
[ "$d" -ge 1000 ] || { echo "FAIL: $d distinct references on the bus, 1000 sent"; fail=1; }
[ $fail = 0 ] && echo "PASS ($MODE)"
exit $fail
