#!/usr/bin/env bash
# A stuck consumer on the episode topics (issue 10; docs/security.md "Floods and hostile
# samples"): a rogue (tests/security/rogue.cpp silent-readers) matches reliable readers on
# imp/episode/request and imp/episode/result and never takes a sample, so after 8 samples per
# instance it acknowledges nothing more. With keep-all writers, every request and result stayed
# in its writer's history until that reader acknowledged it; at 5000 per instance the writers
# blocked, and learning stalled (4306 of 8000 evaluations in 90 s, against 8000 in 20 s alone).
# The stream writers keep the last 64 samples per instance instead (never blocking).
# Checks: a learner with more evaluations than a keep-all instance held (6000 > 5000) completes
# next to the rogue with the embedded run's best; neither the learner nor the worker failed to
# send; the worker stops on SIGTERM within 10 s while the stuck readers are still matched; the
# rogue's readers matched (the attack was in place).
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=silent_readers
DOMAIN=${IMP_TEST_DOMAIN:-43}
BUDGET=6000
source "$(dirname "$0")/common.sh"
ROGUE=${IMP_ROGUE:-$IMP_BIN/tests/security/imp-rogue}
[ -x "$ROGUE" ] || fail "missing $ROGUE (build target imp-rogue)"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "domain $DOMAIN: generator, worker w1, the rogue's silent readers, then the learner"
start_generator gen
start_worker w1 1
start_bg rogue 150 "$ROGUE" --domain "$DOMAIN" --name silent silent-readers --seconds 140
sleep 2
start_learner learner "$TMP/dist" --budget "$BUDGET"

check "the learner completes with the embedded run's best next to readers that never acknowledge"
wait_exit learner
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "next to silent readers"
expect_same_best "$DIST" "$EMB" "next to silent readers"

check "nothing failed to send"
for s in learner w1; do
  if grep -q "could not send" "$TMP/$s.log"; then
    fail "$s failed to send $(grep -c 'could not send' "$TMP/$s.log") time(s): $(grep -m1 'could not send' "$TMP/$s.log")"
  fi
done

check "the worker stops on SIGTERM within 10 s while the stuck readers are still there"
wpid=$(service_pid w1)
kill -TERM "$wpid"
deadline=$((SECONDS + 10))
while kill -0 "$wpid" 2>/dev/null; do
  [ $SECONDS -lt $deadline ] || fail "imp-physics w1 did not exit within 10 s of SIGTERM next to the stuck readers"
  sleep 0.1
done
grep -q "w1 stopped" "$TMP/w1.log" || fail "w1 exited without its 'stopped' line: $(tail -n 3 "$TMP/w1.log")"

check "the rogue's readers matched the learner's and the worker's writers"
kill -TERM "${PID_OF[rogue]}" 2>/dev/null || true
wait "${PID_OF[rogue]}" 2>/dev/null || true
matched=$(grep -o '"matched_writers":[0-9]*' "$TMP/rogue.out" | grep -o '[0-9]*$' || true)
[ "${matched:-0}" -ge 2 ] || fail "the rogue's readers matched ${matched:-no} writers: $(cat "$TMP/rogue.out")"
say "PASS"
