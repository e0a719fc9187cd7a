#!/usr/bin/env bash
# A rogue episode worker on the bus (issue 10 item 4, no DDS-Security): it announces itself
# like any worker ("aaa-rogue", so it sorts first) and answers every candidate with 1e9. The
# learner re-runs any result that would become the best on a second worker, and a third
# decides a disagreement: the rogue is outvoted and distrusted, its answers are dropped, and
# the run ends with the embedded run's best, bit for bit.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=forged_results
DOMAIN=${IMP_TEST_DOMAIN:-34}
BUDGET=300
source "$(dirname "$0")/common.sh"
STUB_BIN=$IMP_BIN/tests/bench/stub_worker
[ -x "$STUB_BIN" ] || fail "missing $STUB_BIN (build target stub_worker)"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "distributed on DDS domain $DOMAIN: generator, workers w1 and w2, the rogue aaa-rogue (answers 1e9)"
start_generator gen
start_worker w1 1
start_worker w2 1
start_bg rogue "$SERVICE_LIMIT" "$STUB_BIN" --id aaa-rogue --domain "$DOMAIN" --slots 1 --forge 1e9
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "learner exits 0"
wait_exit learner
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "next to the rogue"
check "the rogue was distrusted (learner log and summary)"
grep -q 'worker aaa-rogue is no longer trusted' "$TMP/learner.log" ||
  fail "the learner log does not say the rogue was outvoted"
distrusted=$(grep -o '"workers_distrusted": *[0-9]*' "$TMP/learner.out" | grep -o '[0-9]*$')
[ "${distrusted:-0}" -ge 1 ] || fail "summary: workers_distrusted is '${distrusted:-missing}'"
check "no forged value reached evaluations.csv"
if grep -q ',1000000000,' "$DIST/evaluations.csv" || grep -q ',1e+09,' "$DIST/evaluations.csv"; then
  fail "a forged 1e9 was committed"
fi
expect_same_best "$DIST" "$EMB" "next to the rogue"
say "PASS ($(grep -o '"episodes": *[0-9]*' "$TMP/learner.out" | head -1) verification episodes)"
