#!/usr/bin/env bash
# Three "hosts" on a private bridge (UDP only): generator + learner on h1, one worker on h2 and
# one on h3. When evaluations.csv has CUT_AT_ROWS rows, h3's link is cut (every packet dropped,
# both ways) for 10 s, then restored. The learner must treat h3's worker as lost (--lost-after
# 1.5), send its work again, go on with h2, and end with the embedded run's best, bit for bit.
set -euo pipefail
# shellcheck disable=SC2034,SC1091
TEST_NAME=netns_link_cut
DOMAIN=${IMP_TEST_DOMAIN:-22}
NETNS_HOSTS=3
BUDGET=${NETNS_CUT_BUDGET:-1500}
CUT_AT_ROWS=100
CUT_S=10
source "$(dirname "$0")/netns_lib.sh"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "cluster $NETNS_PREFIX: h1 generator + learner, h2 and h3 one worker each (domain $DOMAIN)"
t0=$(now)
host_generator 1 gen-h1
host_worker 2 physics-h2 1
host_worker 3 physics-h3 1
host_learner 1 learner "$TMP/dist" --budget "$BUDGET" --lost-after 1.5
check "evaluations.csv reaches $CUT_AT_ROWS rows (within 40 s)"
wait_rows "$TMP/dist" "$CUT_AT_ROWS" 40
netns_link "$NETNS_PREFIX" 3 cut
T_CUT=$(elapsed "$t0")
say "cut h3's link at ${T_CUT} s"
sleep "$CUT_S"
netns_link "$NETNS_PREFIX" 3 restore
say "restored h3's link at $(elapsed "$t0") s (learner still running: $(is_running learner && echo yes || echo no))"
check "learner exits 0"
wait_exit learner
T_DIST=$(elapsed "$t0")
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "after the cut"
check "learner log reports h3's worker lost"
grep -i 'lost' "$TMP/learner.log" | grep -q 'physics-h3' || fail "learner log does not mention physics-h3 lost"
say "  $(grep -i -m1 'lost' "$TMP/learner.log" | sed 's/.*\] //')"
expect_same_best "$DIST" "$EMB" "after the cut"
expect_same_rows "$DIST" "$EMB" "after the cut"
say "PASS (learner wall time ${T_DIST} s, cut at ${T_CUT} s for ${CUT_S} s)"
