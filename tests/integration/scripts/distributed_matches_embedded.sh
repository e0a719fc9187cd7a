#!/usr/bin/env bash
# Generator + one worker (2 slots) + learner, budget 300, versus `imp learn` (embedded, no DDS):
# the best weights and value must be bit-identical.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=distributed_matches_embedded
DOMAIN=${IMP_TEST_DOMAIN:-11}
BUDGET=300
source "$(dirname "$0")/common.sh"

say "embedded reference: imp learn --budget $BUDGET"
t0=$(now)
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")
say "  embedded took $(elapsed "$t0") s"

say "distributed on DDS domain $DOMAIN: generator + 1 worker (--slots 2) + learner --budget $BUDGET"
t0=$(now)
start_generator gen
start_worker w1 2
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "learner exits 0"
wait_exit learner
T_DIST=$(elapsed "$t0")
DIST=$(run_dir "$TMP/dist")
[ -n "$DIST" ] || fail "learner created no run directory under $TMP/dist"
expect_completed "$DIST" "$BUDGET" "distributed"
expect_same_best "$DIST" "$EMB" "distributed"
expect_same_rows "$DIST" "$EMB" "distributed"
check "speculation behind a success was skipped, not run (moot_skipped in the summary)"
moot=$(grep -o '"moot_skipped": *[0-9]*' "$TMP/learner.out" | grep -o '[0-9]*$')
[ "${moot:-0}" -ge 1 ] || fail "summary: moot_skipped is '${moot:-missing}' (DHC on a worker holding more than its slots)"
say "PASS (distributed learner wall time ${T_DIST} s, $(resent_count learner) sent again, $(data_rows "$DIST/evaluations.csv") rows in evaluations.csv)"
