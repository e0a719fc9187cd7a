#!/usr/bin/env bash
# The defect: imp-learner crashed (map::at, exit 1) in 8 of 10 tries when its only worker was
# paused longer than the loss deadline (SIGSTOP 3 s at 1.5 s into the run) and then resumed: a
# result arrived for a candidate that had been queued again but not yet re-sent. Now the run
# must complete with the embedded run's best, three times in a row.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=paused_worker
DOMAIN=${IMP_TEST_DOMAIN:-27}
BUDGET=1200
source "$(dirname "$0")/common.sh"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")
start_generator gen
start_worker w1 1
for round in 1 2 3; do
  say "round $round: learner --budget $BUDGET, worker paused 3 s at 1.5 s"
  start_learner "learner$round" "$TMP/dist$round" --budget "$BUDGET"
  sleep 1.5
  victim=$(service_pid w1) || fail "cannot find the pid of worker w1"
  kill -STOP "$victim"
  sleep 3
  kill -CONT "$victim"
  check "round $round: learner exits 0"
  wait_exit "learner$round"
  DIST=$(run_dir "$TMP/dist$round")
  expect_completed "$DIST" "$BUDGET" "paused worker, round $round"
  expect_same_best "$DIST" "$EMB" "paused worker, round $round"
  expect_same_rows "$DIST" "$EMB" "paused worker, round $round"
done
say "PASS"
