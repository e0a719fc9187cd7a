#!/usr/bin/env bash
# The defect: a worker that joined after the generator died never got the trajectory (its
# candidates were answered "unknown trajectory" and committed as failed evaluations). Now the
# learner holds the verified trajectory: generator + learner first, the generator is killed
# with SIGKILL once the learner has the trajectory, then one worker starts; the run completes
# with the embedded run's best and no failed evaluation.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=late_worker_after_generator
DOMAIN=${IMP_TEST_DOMAIN:-29}
BUDGET=300
source "$(dirname "$0")/common.sh"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "distributed on DDS domain $DOMAIN: generator + learner, no worker yet"
start_generator gen
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "the learner receives and verifies the trajectory (within 30 s)"
deadline=$((SECONDS + 30))
until grep -q 'verified and held' "$TMP/learner.log"; do
  [ $SECONDS -lt $deadline ] || fail "the learner never verified the trajectory"
  sleep 0.1
done
victim=$(service_pid gen) || fail "cannot find the pid of the generator"
kill -KILL "$victim"
{ wait "${PID_OF[gen]}"; } 2>/dev/null || true
say "killed the generator (pid $victim) with SIGKILL; starting worker w1"
start_worker w1 1
check "learner exits 0"
wait_exit learner
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "worker after generator"
check "no evaluation failed (every status ok)"
failed=$(awk -F, 'NR > 1 && $4 != "ok"' "$DIST/evaluations.csv" | wc -l)
[ "$failed" = 0 ] || fail "$failed evaluations failed: $(awk -F, 'NR > 1 && $4 != "ok"' "$DIST/evaluations.csv" | head -3)"
expect_same_best "$DIST" "$EMB" "worker after generator"
expect_same_rows "$DIST" "$EMB" "worker after generator"
say "PASS"
