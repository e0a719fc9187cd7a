#!/usr/bin/env bash
# A logger that falls behind must say what its recording misses. The stream writers keep the
# last 64 samples per instance (a stuck reader never blocks them), so a reader that does not
# acknowledge for longer loses the older ones: against the stub worker, a learner sent 7804
# requests at 245k episodes/s and the recording held 7798, with nothing said. Here the logger
# is stopped (SIGSTOP) for 1.5 s while a learner sends thousands of requests a second to the
# stub worker, then continued. The logger must warn while it runs, and its final count of lost
# samples must equal the request batches missing from the recording (imp log-read), and be
# above zero (else the pause did not test anything).
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN/EXPERIMENT are read by common.sh
TEST_NAME=logger_losses
DOMAIN=${IMP_TEST_DOMAIN:-58}
IMP_EXPERIMENT="$(cd "$(dirname "$0")/../../assets/experiments" && pwd)/tiny-config1-cmaes.json"
source "$(dirname "$0")/common.sh"
# shellcheck disable=SC2034  # read by common.sh (run_dir)
EXPERIMENT_NAME=tiny-config1-cmaes
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
STUB_BIN=$IMP_BIN/tests/bench/stub_worker
[ -x "$STUB_BIN" ] || fail "missing $STUB_BIN (build target stub_worker)"
BUDGET=2000000

# One file (no rotation), so that the count below reads the whole recording.
start_bg logger "$SERVICE_LIMIT" "$LOGGER_BIN" --id logger --domain "$DOMAIN" --dir "$TMP/rec" \
  --max-bytes 2000000000 --log-level info
start_generator gen
start_bg stub "$SERVICE_LIMIT" "$STUB_BIN" --id stub --domain "$DOMAIN" --slots 1
sleep 1
start_learner learner "$TMP/run" --budget "$BUDGET" --no-verify-best
wait_rows "$TMP/run" 2000 30
LOGGER_PID=$(service_pid logger)
say "the logger stopped for 1.5 s while the learner runs"
kill -STOP "$LOGGER_PID"
sleep 1.5
kill -CONT "$LOGGER_PID"
check "learner exits 0"
wait_exit learner
sleep 1
kill -TERM "$LOGGER_PID"
{ wait "${PID_OF[logger]}"; } 2>/dev/null || true
rec=$(find "$TMP/rec" -name "*.mcap" | head -n1)
[ "$(find "$TMP/rec" -name "*.mcap" | wc -l)" = 1 ] || fail "the recording was rotated: $(ls "$TMP/rec")"
[ -n "$rec" ] || fail "no recording in $TMP/rec"

# lost_on TOPIC: the logger's final count of samples lost on TOPIC (0 when none).
lost_on() {
  local line
  line=$(grep '^imp-logger: [0-9]* sample(s) lost on the way, never recorded: ' "$TMP/logger.log" | tail -n1 || true)
  echo "$line" | grep -o "$1 [0-9]*" | awk '{ print $2 }' | grep . || echo 0
}
grep -q '^imp-logger: \(no sample of any topic\|[0-9]* sample(s)\) lost on the way' "$TMP/logger.log" ||
  fail "the logger printed no count of lost samples ($(tail -n3 "$TMP/logger.log"))"
sent=$(sed -n 's/.*"requests_sent": *\([0-9][0-9]*\).*/\1/p' "$TMP/learner.out")
answered=$(sed -n 's/.*"result_samples": *\([0-9][0-9]*\).*/\1/p' "$TMP/learner.out")
{ [ -n "$sent" ] && [ -n "$answered" ]; } || fail "no messages.requests_sent / result_samples in the learner's summary"
requests=$("$CLI_BIN" log-read "$rec" --topic imp/episode/request | grep -o '"batch":[0-9]*' | cut -d: -f2 | sort -n | uniq | wc -l)
results=$("$CLI_BIN" log-read "$rec" --topic imp/episode/result | wc -l)
missing=$((sent - requests))
missing_results=$((answered - results))
lost=$(lost_on imp/episode/request)
lost_results=$(lost_on imp/episode/result)
check "requests: the logger reported $lost lost, the recording misses $missing ($sent sent, $requests recorded)"
[ "$missing" -gt 0 ] || fail "no request is missing from the recording: the pause did not make the logger lose samples"
[ "$lost" = "$missing" ] || fail "the logger reported $lost lost requests, the recording misses $missing"
check "results: the logger reported $lost_results lost, the recording misses $missing_results ($answered received by the learner, $results recorded)"
[ "$lost_results" = "$missing_results" ] || fail "the logger reported $lost_results lost results, the recording misses $missing_results"
check "it warned while it ran"
grep -q 'sample(s) lost since the last report' "$TMP/logger.log" || fail "no warning about lost samples in the logger's log"
say "PASS ($missing of $sent requests and $missing_results of $answered results missing from the recording, all reported)"
