#!/usr/bin/env bash
# Generator + learner first, no worker: the learner waits. After 3 s (learner still running,
# no evaluation done) one worker starts; the run completes and matches embedded.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=late_worker
DOMAIN=${IMP_TEST_DOMAIN:-13}
BUDGET=300
source "$(dirname "$0")/common.sh"

say "embedded reference: imp learn --budget $BUDGET"
t0=$(now)
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")
say "  embedded took $(elapsed "$t0") s"

say "distributed on DDS domain $DOMAIN: generator + learner --budget $BUDGET, no worker yet"
t0=$(now)
start_generator gen
start_learner learner "$TMP/dist" --budget "$BUDGET"
sleep 3
check "after 3 s without a worker the learner is still running and evaluations.csv has no data rows"
is_running learner || fail "learner ended although no worker was there"
DIST=$(run_dir "$TMP/dist")
rows=0
[ -n "$DIST" ] && rows=$(data_rows "$DIST/evaluations.csv")
[ "$rows" = 0 ] || fail "evaluations.csv has $rows data rows with no worker running"
say "starting worker w1 (--slots 1)"
start_worker w1 1
check "learner exits 0"
wait_exit learner
T_DIST=$(elapsed "$t0")
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "late worker"
expect_same_best "$DIST" "$EMB" "late worker"
expect_same_rows "$DIST" "$EMB" "late worker"
say "PASS (learner wall time ${T_DIST} s incl. 3 s without worker, $(resent_count learner) sent again)"
