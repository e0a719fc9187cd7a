#!/usr/bin/env bash
# The defect: the logger missed a new learner's first 1.5-1.9 s of requests (178 of 2060). Now
# the logger's status lists the request writers it has matched, and a learner waits (at most
# 3 s) for every known recorder before its first request: the recording must hold every
# request batch of the run from batch 1, and every committed candidate's result.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=logger_first_request
DOMAIN=${IMP_TEST_DOMAIN:-28}
BUDGET=300
source "$(dirname "$0")/common.sh"
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger

start_bg logger "$SERVICE_LIMIT" "$LOGGER_BIN" --id logger --domain "$DOMAIN" --dir "$TMP/rec" --log-level info
start_generator gen
start_worker w1 1
sleep 1
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "learner exits 0"
wait_exit learner
sleep 1
kill -TERM "$(service_pid logger)"
{ wait "${PID_OF[logger]}"; } 2>/dev/null || true
rec=$(ls "$TMP"/rec/* | head -n1)
[ -n "$rec" ] || fail "no recording in $TMP/rec"
check "the recording holds the learner's request batches 1..N without a gap"
batches=$("$CLI_BIN" log-read "$rec" --topic imp/episode/request | grep -o '"batch":[0-9]*' | cut -d: -f2 | sort -n | uniq)
first=$(echo "$batches" | head -n1)
count=$(echo "$batches" | wc -l)
last=$(echo "$batches" | tail -n1)
[ "$first" = 1 ] || fail "the first recorded request batch is $first, not 1"
[ "$count" = "$last" ] || fail "recorded $count distinct batches of 1..$last"
say "PASS (batches 1..$last recorded)"
