#!/bin/bash
# The bridge on one host, a station on the other (issue 12, "Two test hosts"
# and "Command stream stops"). Host A: `phalanx bridge --bus sim` (the
# simulated hand in that process, paced to the clock). Host B: bridge_peer:
# a subscriber, the bad commands (each refused on the status topic, none on
# the bus), then a 1 kHz command stream that is killed (SIGKILL): the bus
# log must show the references frozen (hold), RPDO2 idle to every finger
# within command_deadline + hold_time + 10 ms of the last command, no
# reference after it, and every finger's TPDO1 saying idle.
#
# usage: two_hosts.sh PHALANX BRIDGE_PEER OUTDIR [loopback]
set -u
phalanx=$1
peer=$2
out=$3
here=$(dirname "$0")
. "$here/scenario_lib.sh"
trap cleanup_hosts EXIT
rm -rf "$out" && mkdir -p "$out"
setup_hosts "${4:-}"
# A domain of its own (other DDS tests run in parallel; loopback shares the interface).
domain=$([ "${4:-}" = loopback ] && echo 62 || echo 61)

deadline=0.05
hold=0.2
# The bound is deadline + hold + 10 ms on the bus clock; the log has the wall
# clock, and a loaded CI host may run the paced simulation late: 50 ms slack.
bound=$(awk "BEGIN { print $deadline + $hold + 0.01 + 0.05 }")

CYCLONEDDS_URI=$URI_A "${RUN_A[@]}" "$phalanx" bridge --bus sim --domain $domain --sim-state none --name handA \
  --param command_deadline=$deadline --param hold_time=$hold --param max_command_age=2 \
  --log "$out/bus.log" --stats "$out/bridge.json" >"$out/bridge.out" 2>&1 &
bridge=$!
pids+=("$bridge")
wait_for "$out/bridge.out" "on DDS domain" 60 || exit 1

CYCLONEDDS_URI=$URI_B "${RUN_B[@]}" "$peer" listen --domain $domain --hands handA --duration 6 --out "$out/listen.json" \
  >"$out/listen.out" 2>&1 &
listener=$!
pids+=("$listener")
CYCLONEDDS_URI=$URI_B "${RUN_B[@]}" "$peer" bad-input --domain $domain --hand handA --out "$out/bad.json" >"$out/bad.out" 2>&1
bad_rc=$?
t_stream=$(date +%s.%N)

CYCLONEDDS_URI=$URI_B "${RUN_B[@]}" "$peer" command --domain $domain --hand handA --rate 1000 --station glove >"$out/cmd.out" 2>&1 &
commander=$!
pids+=("$commander")
wait_for "$out/cmd.out" "publishing" 20 || exit 1
sleep 2.5
kill -KILL "$commander"
sleep 1.0
kill -TERM "$bridge"
wait "$bridge"
wait "$listener"

fail=0
echo "== bad input (each refused, with its diagnostic on the status topic):"
cat "$out/bad.json"
[ $bad_rc = 0 ] || { echo "FAIL: a bad command was not refused"; fail=1; }
# Nothing of the bad commands on the bus: no RPDO1/RPDO2 sent before the stream started.
early=$(awk -v t="$t_stream" '{ gsub(/[()]/, "", $1); split($3, f, "#"); if ($1 < t && $4 == "T" && f[1] ~ /^[23]0[1-5]$/) n++ } END { print n + 0 }' "$out/bus.log")
echo "RPDOs sent before the command stream: $early"
[ "$early" = 0 ] || { echo "FAIL: bad commands reached the bus"; fail=1; }
echo "== stream killed: bus frames per finger (bound $bound s):"
"$peer" check-stop --log "$out/bus.log" --nodes 1,2,3,4,5 --bound-idle "$bound" || { echo "FAIL: check-stop"; fail=1; }
echo "== subscriber on the other host:"
cat "$out/listen.json"
states=$(python3 -c "import json; d = json.load(open('$out/listen.json'))['handA']; print(d['states'] if d['foreign'] == 0 else 0)")
[ "$states" -gt 100 ] || { echo "FAIL: joint states at the subscriber: $states"; fail=1; }
cat "$out/bridge.json"
if [ "$MODE" = netns ]; then
  echo "veth $veth_a packets: $(ip -n "$ns_a" -s link show "$veth_a" | awk '/RX:/ { getline; print "rx " $2 }')"
fi
[ $fail = 0 ] && echo "PASS ($MODE)"
exit $fail
