#!/usr/bin/env bash
# A worker stopped with SIGTERM announces "stopping" with its slots: the learner must drop it
# at once and hand its queued work to the other worker (logged as a hand-over, not a loss, no
# deadline re-send), and the run must end with the embedded run's best.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=worker_sigterm_handover
DOMAIN=${IMP_TEST_DOMAIN:-26}
BUDGET=1200
STOP_AT_ROWS=150
source "$(dirname "$0")/common.sh"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "distributed on DDS domain $DOMAIN: generator + 2 workers + learner --budget $BUDGET"
start_generator gen
start_worker w1 1
start_worker w2 1
start_learner learner "$TMP/dist" --budget "$BUDGET"
wait_rows "$TMP/dist" "$STOP_AT_ROWS" 60
rows=$(data_rows "$(run_dir "$TMP/dist")/evaluations.csv")
victim=$(service_pid w1) || fail "cannot find the pid of worker w1"
kill -TERM "$victim"
say "sent SIGTERM to worker w1 (pid $victim) at $rows rows"
check "learner exits 0"
wait_exit learner
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "after SIGTERM"
check "the learner logged a hand-over from w1, and no loss of it"
grep -q 'worker w1 stopping' "$TMP/learner.log" || fail "no hand-over logged for w1"
if grep -q 'worker w1 lost' "$TMP/learner.log"; then fail "w1 was treated as lost"; fi
check "nothing was sent again for a deadline or a loss"
[ "$(resent_count learner)" = 0 ] || fail "$(resent_count learner) candidates sent again"
expect_same_best "$DIST" "$EMB" "after SIGTERM"
expect_same_rows "$DIST" "$EMB" "after SIGTERM"
say "PASS ($(handover_count learner) handed over)"
