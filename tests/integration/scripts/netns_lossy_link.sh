#!/usr/bin/env bash
# Three "hosts" on a private bridge (UDP only): generator + learner on h1, one worker on h2 and
# one on h3, whose links lose LOSS_PCT % of the packets each way (a tc bpf filter) and, when
# the kernel has netem, are delayed by DELAY_MS each way as well (without netem the delay is
# skipped and the test says so). The run completes with the embedded run's best, bit for bit.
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

impair=(--loss "$LOSS_PCT")
if netns_have_netem "$NETNS_PREFIX" 2; then
  impair+=(--delay "$DELAY_MS")
  LINK="${DELAY_MS} ms delay and ${LOSS_PCT}% loss each way (netem)"
else
  LINK="${LOSS_PCT}% loss each way (tc bpf filter); NO DELAY: this kernel has no netem qdisc"
fi
for k in 2 3; do netns_link "$NETNS_PREFIX" "$k" impair "${impair[@]}"; done
say "links of h2 and h3: $LINK"

t0=$(now)
host_generator 1 gen-h1
host_worker 2 physics-h2 1
host_worker 3 physics-h3 1
host_learner 1 learner "$TMP/dist" --budget "$BUDGET"
check "learner exits 0"
wait_exit learner
T_DIST=$(elapsed "$t0")
DIST=$(run_dir "$TMP/dist")
[ -n "$DIST" ] || fail "learner created no run directory"
expect_completed "$DIST" "$BUDGET" "lossy links"
expect_same_best "$DIST" "$EMB" "lossy links"
check "packets were dropped on the links (the filter acted)"
drops=0
for k in 2 3; do drops=$((drops + $(netns_link_drops "$NETNS_PREFIX" "$k"))); done
[ "$drops" -gt 0 ] || fail "the links dropped no packet: the loss filter did not act"
say "  $drops packets dropped on the two links"
say "PASS (learner wall time ${T_DIST} s over $LINK, $(awk -v b="$BUDGET" -v t="$T_DIST" 'BEGIN { printf "%.1f", b / t }') committed evaluations/s)"
