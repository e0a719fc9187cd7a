#!/usr/bin/env bash
# Generator + 2 workers (1 slot each) + learner (budget 1200, --lost-after 1.5). When
# evaluations.csv has >= 150 rows, one worker is killed with SIGKILL. The learner must notice
# ("lost"), send that worker's episodes again, finish (exit 0, completed, 1200 evaluations) and
# end with the embedded run's best.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=kill_worker
DOMAIN=${IMP_TEST_DOMAIN:-12}
BUDGET=1200  # long enough that the run outlasts --lost-after after the kill
KILL_AT_ROWS=150
source "$(dirname "$0")/common.sh"

say "embedded reference: imp learn --budget $BUDGET"
t0=$(now)
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")
say "  embedded took $(elapsed "$t0") s"

say "distributed on DDS domain $DOMAIN: generator + 2 workers (--slots 1) + learner --budget $BUDGET --lost-after 1.5"
t0=$(now)
start_generator gen
start_worker w1 1
start_worker w2 1
start_learner learner "$TMP/dist" --budget "$BUDGET" --lost-after 1.5

check "evaluations.csv reaches $KILL_AT_ROWS data rows while the learner runs (within 60 s)"
deadline=$((SECONDS + 60))
rows=0
while :; do
  DIST=$(run_dir "$TMP/dist")
  [ -n "$DIST" ] && rows=$(data_rows "$DIST/evaluations.csv")
  [ "$rows" -ge "$KILL_AT_ROWS" ] && break
  is_running learner || fail "learner ended before evaluations.csv had $KILL_AT_ROWS rows (had $rows)"
  [ $SECONDS -lt $deadline ] || fail "evaluations.csv still has $rows rows after 60 s"
  sleep 0.02
done
victim=$(service_pid w1) || fail "cannot find the pid of worker w1"
kill -KILL "$victim"
{ wait "${PID_OF[w1]}"; } 2>/dev/null || true # reap the wrapper quietly (exit 137)
T_KILL=$(elapsed "$t0")
say "killed worker w1 (pid $victim) with SIGKILL at $rows rows, ${T_KILL} s after start"

check "learner exits 0"
wait_exit learner
T_DIST=$(elapsed "$t0")
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "after kill"
check "learner log reports the lost worker"
grep -i 'lost' "$TMP/learner.log" | grep -q 'w1' || fail "learner log does not mention worker w1 lost"
say "  $(grep -i -m1 'lost' "$TMP/learner.log")"
expect_same_best "$DIST" "$EMB" "after kill"
expect_same_rows "$DIST" "$EMB" "after kill"
say "PASS (learner wall time ${T_DIST} s, kill at ${T_KILL} s, $(resent_count learner) sent again, $(data_rows "$DIST/evaluations.csv") rows in evaluations.csv)"
