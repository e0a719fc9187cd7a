#!/usr/bin/env bash
# Three "hosts" on a private bridge (UDP only): generator + learner on h1, one worker on h2 and
# one on h3, whose links are delayed by DELAY_MS and lose LOSS_PCT % of the packets, each way:
# by netem when the kernel has it, else by imp-link-emulator (user space, inserted into each
# link by deploy/netns/lib.sh; the test fails if it is not built). Before the learner starts,
# the ping round trip h1 -> h2 must be >= 35 ms (2 x 20 ms: the delay really holds packets).
# The run completes with the embedded run's best, bit for bit; the links dropped packets; and
# no IP fragment crossed h2's interface (tcpdump there): every datagram fits the link's MTU, so
# a lost packet costs one datagram (a 74 KB trajectory or a large result used to travel as up to
# 45 fragments, all lost with any one of them).
set -euo pipefail
# shellcheck disable=SC2034,SC1091
TEST_NAME=netns_lossy_link
DOMAIN=${IMP_TEST_DOMAIN:-23}
NETNS_HOSTS=3
BUDGET=${NETNS_LOSSY_BUDGET:-200}
LOSS_PCT=2
DELAY_MS=20
source "$(dirname "$0")/netns_lib.sh"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

if netns_have_netem "$NETNS_PREFIX" 2; then
  LINK="${DELAY_MS} ms delay and ${LOSS_PCT}% loss each way (netem)"
else
  LINK="${DELAY_MS} ms delay and ${LOSS_PCT}% loss each way (imp-link-emulator: this kernel has no netem qdisc)"
fi
for k in 2 3; do
  netns_link "$NETNS_PREFIX" "$k" impair --delay "$DELAY_MS" --loss "$LOSS_PCT" ||
    fail "cannot impair host $k's link (status $?; see the netns: line above)"
done
say "links of h2 and h3: $LINK"

# rtt_ms K ADDR: "MIN AVG" of 5 ICMP echoes from host K to ADDR in ms, empty when none came back
# (ping: iputils-ping, installed by deploy/setup.sh).
rtt_ms() {
  command -v ping >/dev/null || fail "ping is not installed (iputils-ping: deploy/setup.sh installs it)"
  ip netns exec "$(netns_name "$NETNS_PREFIX" "$1")" ping -n -c 5 -i 0.2 -W 2 -q "$2" 2>/dev/null |
    sed -n 's|^rtt min/avg/max/mdev = \([0-9.]*\)/\([0-9.]*\)/.*|\1 \2|p'
}
check "ping round trip h1 -> h2 >= 35 ms (the link's delay, each way)"
read -r rtt_min rtt_avg <<<"$(rtt_ms 1 "$NETNS_SUBNET.2")" || true
[ -n "${rtt_min:-}" ] || fail "no echo reply from h2 in 5 tries"
awk -v r="$rtt_min" 'BEGIN { exit !(r >= 35) }' || fail "round trip h1 -> h2 is ${rtt_min} ms (min of 5), expected >= 35: the delay is not applied"
say "  round trip h1 -> h2: min ${rtt_min} ms, avg ${rtt_avg} ms"

# Fragments on h2's interface, whichever direction (the IPv4 more-fragments flag or an offset).
command -v tcpdump >/dev/null || fail "tcpdump is not installed (deploy/setup.sh installs it)"
start_capture cap_h2 imp0 'ip[6:2] & 0x3fff != 0' "$(netns_name "$NETNS_PREFIX" 2)" ||
  fail "tcpdump on h2 did not start: $(tr '\n' ' ' <"$TMP/cap_h2.log")"

t0=$(now)
host_generator 1 gen-h1
host_worker 2 physics-h2 1
host_worker 3 physics-h3 1
host_learner 1 learner "$TMP/dist" --budget "$BUDGET"
expect_learner_matches_embedded "$t0" "lossy links"
expect_same_rows "$DIST" "$EMB" "lossy links"
check "packets were dropped on the links (the filter or the emulator acted)"
for k in 2 3; do
  c=$(netns_link_counters "$NETNS_PREFIX" "$k")
  [ -z "$c" ] || say "  emulator on h$k's link: $c"
done
drops=0
for k in 2 3; do drops=$((drops + $(netns_link_drops "$NETNS_PREFIX" "$k"))); done
[ "$drops" -gt 0 ] || fail "the links dropped no packet: the loss did not act"
say "  $drops packets dropped on the two links"
check "no IP fragment on h2's interface (datagrams fit the MTU)"
stop_capture cap_h2
fragments=$(count_packets "$TMP/cap_h2.pcap")
mtu=$(ip netns exec "$(netns_name "$NETNS_PREFIX" 2)" cat /sys/class/net/imp0/mtu)
grep -q "datagrams of at most $((mtu - 28)) bytes" "$TMP/physics-h2.log" ||
  fail "physics-h2 did not limit its datagrams to h2's MTU $mtu - 28: $(grep -m1 'started on domain' "$TMP/physics-h2.log")"
[ "$fragments" -eq 0 ] || fail "$fragments IP fragments crossed h2's interface, e.g. $(tcpdump -r "$TMP/cap_h2.pcap" -n 2>/dev/null | head -n 2 | tr '\n' ' ')"
say "PASS (learner wall time ${T_DIST} s over $LINK, $(awk -v b="$BUDGET" -v t="$T_DIST" 'BEGIN { printf "%.1f", b / t }') committed evaluations/s)"
