#!/bin/bash
# The measurements of issue 12 in one gated test (budget: 60 s wall):
# four bridges on one domain, each with its own simulated hand at full
# telemetry rate (classic CAN: TPDO1 100 Hz, TPDO2/3 25 Hz), paced in real
# time, on host A; on host B a subscriber of all four hands and a 1 kHz
# command stream to hand1 for 10.5 s.
#   - latency, reference published -> RPDO1 handed to the bus (hand1's bridge):
#     over >= 10 000 samples, median and p99;
#   - latency, TPDO received -> joint state at the subscriber: all hands;
#   - no sample crosses hands: every joint state on rt/handK/joint_states
#     has frame_id handK/..., and bridges 2..4 accept no command and send
#     no reference;
#   - the CPU of each bridge (with its simulated hand: the hand's share is in it).
#
# usage: measure.sh PHALANX BRIDGE_PEER OUTDIR [loopback]
set -u
phalanx=$1
peer=$2
out=$3
here=$(dirname "$0")
. "$here/scenario_lib.sh"
trap cleanup_hosts EXIT
rm -rf "$out" && mkdir -p "$out"
setup_hosts "${4:-}"
domain=64  # its own (other DDS tests run in parallel)

for k in 1 2 3 4; do
  CYCLONEDDS_URI=$URI_A "${RUN_A[@]}" "$phalanx" bridge --bus sim --domain $domain --sim-state none --name hand$k --param max_command_age=2 \
    --log "$out/bus$k.log" --stats "$out/bridge$k.json" >"$out/bridge$k.out" 2>&1 &
  eval "bridge$k=$!"
  pids+=("$!")
done
for k in 1 2 3 4; do wait_for "$out/bridge$k.out" "on DDS domain" 60 || exit 1; done
CYCLONEDDS_URI=$URI_B "${RUN_B[@]}" "$peer" listen --domain $domain --hands hand1,hand2,hand3,hand4 --duration 12 \
  --out "$out/listen.json" >"$out/listen.out" 2>&1 &
listener=$!
pids+=("$listener")
CYCLONEDDS_URI=$URI_B "${RUN_B[@]}" "$peer" command --domain $domain --hand hand1 --rate 1000 --duration 10.5 --station measure \
  >"$out/cmd.out" 2>&1
wait "$listener"
for k in 1 2 3 4; do eval "kill -TERM \$bridge$k"; done
wait

python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
l = json.load(open(out + "/listen.json"))
fail = False
print("hand   states  foreign  TPDO->state us (median / p99)  CPU %  commands  RPDO1 sent")
pooled = []
for k in range(1, 5):
    h = f"hand{k}"
    b = json.load(open(f"{out}/bridge{k}.json"))
    rpdo1 = sum(1 for line in open(f"{out}/bus{k}.log") if line.split()[3] == "T" and line.split()[2][:2] == "20")
    s = l[h]
    lat = s["tpdo_to_state_us"]
    cpu = 100.0 * b["cpu_s"] / b["wall_s"]
    print(f"{h}  {s['states']:7d}  {s['foreign']:7d}  {lat['median']:8.0f} / {lat['p99']:8.0f} ({lat['samples']})"
          f"  {cpu:5.1f}  {b['commands_accepted']:8d}  {rpdo1:8d}")
    if s["foreign"] != 0 or s["states"] == 0:
        fail = True
    if k > 1 and (b["commands_accepted"] != 0 or rpdo1 != 0):
        fail = True
a = l["all_hands_tpdo_to_state_us"]
print(f"TPDO -> joint state at the subscriber, all hands: median {a['median']:.0f} us, p99 {a['p99']:.0f} us "
      f"over {a['samples']} samples")
if a["samples"] < 10000:
    print("FAIL: fewer than 10 000 joint-state samples")
    fail = True
b1 = json.load(open(out + "/bridge1.json"))
c = b1["command_to_rpdo_us"]
print(f"reference published -> RPDO1 on the bus (hand1): median {c['median']:.0f} us, p99 {c['p99']:.0f} us "
      f"over {c['samples']} samples")
if c["samples"] < 10000:
    print("FAIL: fewer than 10 000 command samples")
    fail = True
json.dump({"listen": l, "command_to_rpdo_us": c}, open(out + "/measure.json", "w"), indent=2)
sys.exit(1 if fail else 0)
PY
rc=$?
[ $rc = 0 ] && echo "PASS ($MODE)"
exit $rc
