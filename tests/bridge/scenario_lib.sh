# Shared by the bridge scenarios: network namespaces joined by a veth pair
# (or loopback), CycloneDDS configured for unicast discovery on exactly that
# interface, and process bookkeeping. Sourced, not run.
#
# setup_hosts sets: RUN_A / RUN_B (command prefixes of the two hosts),
# URI_A / URI_B (CYCLONEDDS_URI of each), MODE (netns | loopback), REASON.
pids=()
ns_a="phx-dds-a-$$"
ns_b="phx-dds-b-$$"
veth_a="pxa$$"
veth_b="pxb$$"
addr_a=10.231.$(( $$ % 250 )).1
addr_b=10.231.$(( $$ % 250 )).2

cleanup_hosts() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  if [ "${MODE:-}" = netns ]; then
    ip netns del "$ns_a" 2>/dev/null
    ip netns del "$ns_b" 2>/dev/null
  fi
}

# cyclone_uri IFACE PEER [EXTRA_XML]
# SPDPInterval 200 ms (default 30 s): under injected loss a lost discovery
# packet is repeated within the run, not after it.
cyclone_uri() {
  echo "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"$1\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><SPDPInterval>200 ms</SPDPInterval><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>40</MaxAutoParticipantIndex><Peers><Peer Address=\"$2\"/></Peers></Discovery>${3:-}</Domain></CycloneDDS>"
}

try_netns() {
  [ "$(id -u)" = 0 ] || { REASON="not root (network namespaces need CAP_SYS_ADMIN)"; return 1; }
  command -v ip >/dev/null || { REASON="no ip(8)"; return 1; }
  local err
  err=$(ip netns add "$ns_a" 2>&1) || { REASON="ip netns add: $err"; return 1; }
  MODE=netns
  ip netns add "$ns_b" 2>/dev/null || { REASON="second namespace refused"; return 1; }
  err=$(ip link add "$veth_a" type veth peer name "$veth_b" 2>&1) || { REASON="veth: $err"; return 1; }
  ip link set "$veth_a" netns "$ns_a" && ip link set "$veth_b" netns "$ns_b" || { REASON="veth into namespace refused"; return 1; }
  ip -n "$ns_a" addr add "$addr_a/30" dev "$veth_a" && ip -n "$ns_b" addr add "$addr_b/30" dev "$veth_b" || { REASON="addresses refused"; return 1; }
  ip -n "$ns_a" link set "$veth_a" up && ip -n "$ns_b" link set "$veth_b" up || return 1
  ip -n "$ns_a" link set lo up && ip -n "$ns_b" link set lo up || return 1
  return 0
}

# setup_hosts [loopback] [EXTRA_XML_A] [EXTRA_XML_B]
setup_hosts() {
  if [ "${1:-}" != loopback ] && try_netns; then
    RUN_A=(ip netns exec "$ns_a")
    RUN_B=(ip netns exec "$ns_b")
    URI_A=$(cyclone_uri "$veth_a" "$addr_b" "${2:-}")
    URI_B=$(cyclone_uri "$veth_b" "$addr_a" "${3:-}")
    echo "two hosts: network namespaces $ns_a ($addr_a) and $ns_b ($addr_b) joined by a veth pair"
  else
    if [ "${1:-}" = loopback ]; then REASON="loopback asked for"; fi
    [ "${MODE:-}" = netns ] && { ip netns del "$ns_a" 2>/dev/null; ip netns del "$ns_b" 2>/dev/null; }
    MODE=loopback
    RUN_A=()
    RUN_B=()
    URI_A=$(cyclone_uri lo 127.0.0.1 "${2:-}")
    URI_B=$(cyclone_uri lo 127.0.0.1 "${3:-}")
    echo "SKIPPED two network namespaces: ${REASON:-unknown}; the same scenario runs over loopback"
  fi
}

# wait_for FILE TEXT SECONDS
wait_for() {
  local i
  for ((i = 0; i < $3 * 10; i++)); do
    grep -q "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  echo "FAIL: '$2' not in $1 after $3 s"; cat "$1"
  return 1
}
