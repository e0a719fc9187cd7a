#!/usr/bin/env bash
# Generator + 2 workers (1 slot each) shared by two learners at once (seeds 1 and 2, budget 300
# each, own --id and --out): both complete and each matches the embedded run with its seed.
# The content filters keep each message to its addressee: no learner receives the other's
# results, no worker the other's requests (both counted by the services).
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=two_learners
DOMAIN=${IMP_TEST_DOMAIN:-14}
BUDGET=300
source "$(dirname "$0")/common.sh"

declare -A EMB=()
for seed in 1 2; do
  say "embedded reference: imp learn --budget $BUDGET --seed $seed"
  t0=$(now)
  EMB[$seed]=$(run_embedded "$TMP/embedded-$seed" --budget "$BUDGET" --seed "$seed")
  say "  embedded took $(elapsed "$t0") s"
done
[ "$(best_signature "${EMB[1]}/best.json")" != "$(best_signature "${EMB[2]}/best.json")" ] ||
  say "note: seeds 1 and 2 give the same best in the embedded runs (the test then shows less)"

say "distributed on DDS domain $DOMAIN: generator + 2 workers (--slots 1) + learners L1 (--seed 1) and L2 (--seed 2)"
t0=$(now)
start_generator gen
start_worker w1 1
start_worker w2 1
start_learner L1 "$TMP/dist-1" --budget "$BUDGET" --seed 1
start_learner L2 "$TMP/dist-2" --budget "$BUDGET" --seed 2
check "both learners exit 0"
wait_exit L1
T1=$(elapsed "$t0")
wait_exit L2
T2=$(elapsed "$t0")
for seed in 1 2; do
  DIST=$(run_dir "$TMP/dist-$seed")
  [ -n "$DIST" ] || fail "learner L$seed created no run directory"
  expect_completed "$DIST" "$BUDGET" "L$seed (seed $seed)"
  expect_same_best "$DIST" "${EMB[$seed]}" "L$seed (seed $seed)"
  expect_same_rows "$DIST" "${EMB[$seed]}" "L$seed (seed $seed)"
done
check "a speculation's success on one worker was told to the other (moot_notices in the summaries)"
notices=0
for l in L1 L2; do
  n=$(grep -o '"moot_notices": *[0-9]*' "$TMP/$l.out" | grep -o '[0-9]*$')
  notices=$((notices + ${n:-0}))
done
[ "$notices" -ge 1 ] || fail "no moot notice in either summary (DHC on two workers speculates across them)"
check "each learner read its results through its content filter, and got none of the other's"
for l in L1 L2; do
  grep -q '"results_filtered": *true' "$TMP/$l.out" || fail "$l's summary has no \"results_filtered\": true"
  others=$(grep -o '"others_result_samples": *[0-9]*' "$TMP/$l.out" | grep -o '[0-9]*$')
  [ "${others:-missing}" = 0 ] || fail "$l received ${others:-an unknown number of} result sample(s) for the other learner"
done
expect_only_own_requests w1 w2
say "PASS (L1 ${T1} s, L2 ${T2} s wall time; sent again: L1 $(resent_count L1), L2 $(resent_count L2))"
