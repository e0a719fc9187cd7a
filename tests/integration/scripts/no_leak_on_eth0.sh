#!/usr/bin/env bash
# A short distributed run with the default (loopback-only) DDS settings sends no DDS packet
# out of eth0 (docs: /work/shared/docs/NETWORK-RULES.md). Skips (exit 77) without tcpdump or
# without the right to capture on eth0.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=no_leak_on_eth0
DOMAIN=${IMP_TEST_DOMAIN:-15}
BUDGET=100
IFACE=${IMP_TEST_IFACE:-eth0}
source "$(dirname "$0")/common.sh"

skip() { echo "SKIP: $*"; exit 77; }
command -v tcpdump >/dev/null || skip "tcpdump is not installed"
[ -e "/sys/class/net/$IFACE" ] || skip "no interface $IFACE"
[ "$(id -u)" = 0 ] || skip "not root: cannot capture on $IFACE"

# The filter of NETWORK-RULES.md (multicast, ports of domains 0-2) plus the RTPS ports of this
# test's domain (7400 + 250 * domain ... + 249), so that unicast on our domain counts too.
P0=$((7400 + 250 * DOMAIN))
P1=$((P0 + 249))
FILTER="udp and (net 224.0.0.0/4 or portrange 7400-7999 or portrange $P0-$P1)"

if ! start_capture cap_eth0 "$IFACE" "$FILTER"; then
  reason=$(tr '\n' ' ' <"$TMP/cap_eth0.log")
  skip "cannot capture on $IFACE: $reason"
fi
say "capturing on $IFACE: $FILTER"
# Control: the same filter on loopback must see the run's DDS traffic (the filter and the
# capture work, the services really talk over UDP on 127.0.0.1).
LO_OK=1
start_capture cap_lo lo "$FILTER" || LO_OK=0

say "distributed on DDS domain $DOMAIN: generator + 1 worker + learner --budget $BUDGET"
t0=$(now)
start_generator gen
start_worker w1 1
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "learner exits 0"
wait_exit learner
T_DIST=$(elapsed "$t0")
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "run under capture"
sleep 1 # packets of the last announcements
stop_capture cap_eth0
[ "$LO_OK" = 1 ] && stop_capture cap_lo

N_ETH=$(count_packets "$TMP/cap_eth0.pcap")
if [ "$LO_OK" = 1 ]; then
  N_LO=$(count_packets "$TMP/cap_lo.pcap")
  say "control: $N_LO DDS packets on lo during the run"
  [ "$N_LO" -gt 0 ] || fail "the capture on lo saw no DDS packet: the capture or the filter does not work"
else
  say "control on lo not available (tcpdump could not capture on lo)"
fi
check "0 DDS packets on $IFACE"
say "  $N_ETH packets on $IFACE"
if [ "$N_ETH" != 0 ]; then
  tcpdump -r "$TMP/cap_eth0.pcap" -n 2>/dev/null | head -n 20 >&2
  fail "$N_ETH DDS packets left through $IFACE"
fi
say "PASS (run ${T_DIST} s, 0 packets on $IFACE)"
