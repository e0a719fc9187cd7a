#!/usr/bin/env bash
# A flood under a new learner id per request (issue 10; docs/security.md "Floods"): a rogue
# (tests/security/rogue_hostile.cpp flood-requests) copies the real learner's first request and
# sends 2000 copies a second to worker w1, each under a learner id never used before, so that
# the worker's queue share for the rogue fills at once and every further request is over it.
# Before the fix, refusals went out one result per request, each under a new instance of the
# result writer (256 at most, freed by Fast DDS only when unregistered): after a few seconds the
# worker could answer no new learner at all, also once the rogue had gone.
# Checks: the learner running next to the flood completes; a learner started after the rogue
# left completes with the embedded run's best; the worker never failed to send a result, said
# (rate-limited) that the rogue was over its share, and freed the rogue's items once it left.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=flood_learner_ids
DOMAIN=${IMP_TEST_DOMAIN:-42}
BUDGET=200
FLOOD_S=8
source "$(dirname "$0")/common.sh"
ROGUE=${IMP_ROGUE:-$IMP_BIN/tests/security/imp-rogue}
[ -x "$ROGUE" ] || fail "missing $ROGUE (build target imp-rogue)"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "domain $DOMAIN: generator, worker w1; the rogue (2000 requests/s, a new learner id each) and a learner"
start_generator gen
start_worker w1 1
start_bg rogue $((FLOOD_S + 60)) "$ROGUE" --domain "$DOMAIN" --name flooder flood-requests \
  --rate 2000 --learner-ids 100000 --to w1 --seconds "$FLOOD_S"
start_learner during "$TMP/during" --budget "$BUDGET"

check "the learner next to the flood completes"
wait_exit during
expect_completed "$(run_dir "$TMP/during")" "$BUDGET" "next to the flood"

check "the rogue flooded (it saw a request to copy and wrote its copies)"
wait_exit rogue
written=$(grep -o '"written":[0-9]*' "$TMP/rogue.out" | grep -o '[0-9]*$' || true)
[ "${written:-0}" -ge 1000 ] || fail "the rogue wrote ${written:-no} requests: $(cat "$TMP/rogue.out")"
say "  the rogue wrote $written requests"

check "the worker frees the rogue's items once it left"
deadline=$((SECONDS + 20))
until grep -q "left: dropped its queued items" "$TMP/w1.log"; do
  [ $SECONDS -lt $deadline ] || fail "the worker did not drop the rogue's items within 20 s of its leaving"
  sleep 0.2
done

say "a learner started after the rogue left"
start_learner after "$TMP/after" --budget "$BUDGET"
check "it completes with the embedded run's best"
wait_exit after
AFTER=$(run_dir "$TMP/after")
expect_completed "$AFTER" "$BUDGET" "after the flood"
expect_same_best "$AFTER" "$EMB" "after the flood"

check "the worker never failed to send a result and said the rogue was over its share"
if grep -q "could not send" "$TMP/w1.log"; then
  fail "the worker failed to send $(grep -c 'could not send' "$TMP/w1.log") result(s): $(grep -m1 'could not send' "$TMP/w1.log")"
fi
grep -q "is over its share of the queue" "$TMP/w1.log" || fail "the worker did not report the rogue over its share"
warnings=$(grep -c "is over its share of the queue" "$TMP/w1.log")
[ "$warnings" -le $((FLOOD_S / 10 + 2)) ] || fail "$warnings over-share warnings in ${FLOOD_S} s (rate-limited to one per 10 s)"
say "PASS"
