#!/usr/bin/env bash
# Transport figures across a network link beside loopback, in one run:
#   1. `camrl bench transport` on loopback (all processes on this host), then
#   2. the same benchmark across a veth link between two network namespaces, "host A"
#      (the replay-like reader, the weights publisher, the sample requester) and "host B"
#      (the writer processes, weight subscribers, sample server and ddsperf's publisher),
#      Cyclone on unicast peers with multicast off (deploy/cyclonedds-hosts.xml), as
#      between real hosts. The veth has MTU 1500 like an Ethernet link (loopback: 65536).
#
#   sudo deploy/bench_netns.sh [--rounds N] [--seconds S] [--mtu M] [other bench transport flags]
#   CAMRL_BIN=path/to/camrl sudo -E deploy/bench_netns.sh
#
# Needs root (ip netns). The namespaces and the link are removed on exit, also on Ctrl-C.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${CAMRL_BIN:-build/bin/camrl}
BIN=$(realpath "$BIN")
MTU=1500
ARGS=()
while (($#)); do
  case "$1" in
    --mtu) MTU=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) ARGS+=("$1"); shift ;;
  esac
done
[[ $(id -u) -eq 0 ]] || { echo "bench_netns.sh: needs root (network namespaces); run with sudo" >&2; exit 1; }
[[ -x "$BIN" ]] || { echo "bench_netns.sh: $BIN not found: build first (deploy/setup.sh) or set CAMRL_BIN" >&2; exit 1; }

A=camrl_bench_$$_a
B=camrl_bench_$$_b
NET=10.231.$(($$ % 250))
cleanup() {
  ip netns del "$A" 2>/dev/null || true
  ip netns del "$B" 2>/dev/null || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns add "$A"
ip netns add "$B"
ip link add eth0 netns "$A" type veth peer name eth0 netns "$B"
ip -n "$A" addr add "$NET.1/24" dev eth0
ip -n "$B" addr add "$NET.2/24" dev eth0
for ns in "$A" "$B"; do
  ip -n "$ns" link set eth0 mtu "$MTU" up
  ip -n "$ns" link set lo up
done

echo "== loopback (this host) =="
"$BIN" bench transport "${ARGS[@]}"
echo
echo "== across a veth link, MTU $MTU: helpers in $B ($NET.2), reader/publisher in $A ($NET.1) =="
ip netns exec "$A" env CYCLONEDDS_URI="file://$PWD/deploy/cyclonedds-hosts.xml" CAMRL_DDS_IFACE=eth0 \
  CAMRL_DDS_PEERS_1="$NET.1" CAMRL_DDS_PEERS_2="$NET.2" \
  "$BIN" bench transport --child-netns "$B" "${ARGS[@]}"
