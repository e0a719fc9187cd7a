#!/usr/bin/env bash
# A crashed worker restarted under its own id is taken back within --lost-after, not after its
# dead participant's lease (Fast DDS default 20 s), which is how long the dead participant stays
# discovered. Generator + ONE worker w1 (1 slot) + learner (--lost-after 1.5). At 150 rows w1 is
# killed with SIGKILL and started again at once under the same id, as a lab's systemd would.
# With no other worker, every row after that comes from the restarted w1, so the run must go on
# within a few seconds (TAKEN_BACK_S, well under the lease), finish, and match the embedded run.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=restart_same_id
DOMAIN=${IMP_TEST_DOMAIN:-73}
BUDGET=900
KILL_AT_ROWS=150
MORE_ROWS=50      # rows that prove the restarted worker answers
TAKEN_BACK_S=10   # half the dead participant's 20 s lease: a refusal until the lease ends fails
source "$(dirname "$0")/common.sh"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "distributed on DDS domain $DOMAIN: generator + worker w1 (--slots 1) + learner --lost-after 1.5"
start_generator gen
start_worker w1 1
start_learner learner "$TMP/dist" --budget "$BUDGET" --lost-after 1.5

check "evaluations.csv reaches $KILL_AT_ROWS data rows (within 60 s)"
wait_rows "$TMP/dist" "$KILL_AT_ROWS" 60
DIST=$(run_dir "$TMP/dist")
rows=$(data_rows "$DIST/evaluations.csv")
victim=$(service_pid w1) || fail "cannot find the pid of worker w1"
kill -KILL "$victim"
{ wait "${PID_OF[w1]}"; } 2>/dev/null || true # reap the wrapper quietly (exit 137)
start_worker w1 1
say "killed w1 (pid $victim) with SIGKILL at $rows rows and started it again under the same id"

check "the restarted w1 answers: $MORE_ROWS more rows within $TAKEN_BACK_S s of the kill"
WAIT_ROWS_LEARNER=learner wait_rows "$TMP/dist" $((rows + MORE_ROWS)) "$TAKEN_BACK_S"
say "  ok: $(data_rows "$DIST/evaluations.csv") rows"
check "learner log: w1 confirmed the handshake twice (before and after the kill)"
n=$(grep -c 'worker w1 confirmed the handshake' "$TMP/learner.log" || true)
[ "$n" -ge 2 ] || fail "learner log confirms w1's handshake $n time(s), expected 2"

check "learner exits 0"
wait_exit learner
expect_completed "$DIST" "$BUDGET" "after the restart"
expect_same_best "$DIST" "$EMB" "after the restart"
expect_same_rows "$DIST" "$EMB" "after the restart"
refused=$(grep -c "status for 'w1' refused" "$TMP/learner.log" || true)
say "PASS ($(resent_count learner) sent again; $refused status(es) of the new w1 refused while the dead one was still bound)"
