#!/usr/bin/env bash
# A log flood (issue 10; docs/security.md "The logger under a log flood"): a rogue
# (tests/security/rogue.cpp flood-logs) writes ~10000 records/s on imp/log for 10 s under 8 fake
# service ids while a generator, a worker and a short learner run and imp-logger records.
# Before imp/log was keyed, every sender shared one keep-last-1000 history in the logger's
# reader: the flood pushed the real services' records out before they were taken, silently
# (measured: 49538 of 187687 records kept, none of the real learner's 23).
# Now LogRecord is keyed by service_id (a keep-last history per sender) and carries a per-sender
# seq (1, 2, 3...); the logger counts the gaps in each sender's seq and says what it lost.
# Checks: every record each real service logged (its stderr lines, the same spdlog records) is in
# the recording, with seq 1..N and no gap; the rogue's flood reached the logger; the losses the
# logger reports name rogue ids only and equal the gaps of the rogue's seq in the recording.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=log_flood
DOMAIN=${IMP_TEST_DOMAIN:-44}
BUDGET=${LOG_FLOOD_BUDGET:-300}
RATE=${LOG_FLOOD_RATE:-10000}
source "$(dirname "$0")/common.sh"
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
ROGUE=${IMP_ROGUE:-$IMP_BIN/tests/security/imp-rogue}
[ -x "$ROGUE" ] || fail "missing $ROGUE (build target imp-rogue)"
[ -x "$LOGGER_BIN" ] || fail "missing $LOGGER_BIN (build target imp-logger)"
command -v jq >/dev/null || { echo "SKIP: jq not installed"; exit 77; }

say "domain $DOMAIN: logger (JSON lines), generator, worker, the rogue's log flood, then a learner"
start_bg logger "$SERVICE_LIMIT" "$LOGGER_BIN" --id logger --domain "$DOMAIN" --format jsonl \
  --dir "$TMP/rec" --max-bytes 1073741824 --log-level info
start_generator gen
start_worker w1 1
sleep 1
start_bg rogue 45 "$ROGUE" --domain "$DOMAIN" --name flood flood-logs --rate "$RATE" --ids "${LOG_FLOOD_IDS:-8}" --message-bytes "${LOG_FLOOD_BYTES:-100}" --seconds 10
sleep 1
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "the learner completes next to the flood"
wait_exit learner
wait "${PID_OF[rogue]}" 2>/dev/null || true
# The real services stop (their last records: "stopped"), then the logger.
for s in gen w1; do kill -TERM "$(service_pid "$s")" 2>/dev/null || true; done
for s in gen w1; do wait "${PID_OF[$s]}" 2>/dev/null || true; done
sleep 1
kill -TERM "$(service_pid logger)"
{ wait "${PID_OF[logger]}"; } 2>/dev/null || true
rec=$(ls "$TMP"/rec/*.jsonl | head -n1)
[ -n "$rec" ] || fail "no recording in $TMP/rec"
grep -q '^imp-logger: recorded' "$TMP/logger.log" || fail "the logger did not print its stop summary"

# Per service id: records, distinct seq, smallest and largest seq (one jq pass).
jq -r 'select(.topic == "imp/log") | .sample | "\(.service_id) \(.seq // 0)"' "$rec" |
  awk '{ n[$1]++; if (!(($1, $2) in seen)) { seen[$1, $2] = 1; d[$1]++ }
         if (!($1 in lo) || $2 < lo[$1]) lo[$1] = $2; if ($2 > hi[$1]) hi[$1] = $2 }
       END { for (k in n) print k, n[k], d[k], lo[k], hi[k] }' | sort >"$TMP/per_sender.txt"
rogue_sent=$(grep -o '"written":[0-9]*' "$TMP/rogue.out" | grep -o '[0-9]*$' || echo 0)
rogue_kept=$(awk '$1 ~ /^rogue-log-/ { s += $2 } END { print s + 0 }' "$TMP/per_sender.txt")
say "rogue: $rogue_kept of $rogue_sent records recorded"

check "every record each real service logged is in the recording, seq 1..N without a gap"
for s in gen w1 learner; do
  logged=$(grep -c '^\[[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9] ' "$TMP/$s.log" || true)
  read -r _ kept distinct lo hi < <(awk -v id="$s" '$1 == id' "$TMP/per_sender.txt"; echo "$s 0 0 0 0") || true
  say "$s: $kept of $logged records recorded (seq $lo..$hi, $distinct distinct)"
  [ "$logged" -gt 0 ] || fail "$s logged nothing on stderr"
  [ "$kept" = "$logged" ] || fail "$s: $kept of its $logged records reached the recording"
  [ "$distinct" = "$kept" ] && [ "$lo" = 1 ] && [ "$hi" = "$logged" ] ||
    fail "$s: recorded seq $lo..$hi ($distinct distinct of $kept records), expected 1..$logged"
done

check "the flood reached the logger"
[ "$rogue_sent" -ge $((RATE * 5)) ] || fail "the rogue wrote only $rogue_sent records: $(cat "$TMP/rogue.out")"
[ "$rogue_kept" -gt 0 ] || fail "none of the rogue's records was recorded: did it match the logger?"

check "the losses the logger reports are the rogue's, and equal the gaps in its recorded seq"
summary=$(grep '^imp-logger: lost ' "$TMP/logger.log" | tail -n1)
[ -n "$summary" ] || fail "the logger printed no 'lost' summary on stopping"
say "logger: ${summary#imp-logger: }"
reported=$(sed -n 's/^imp-logger: lost \([0-9]*\) .*/\1/p' <<<"$summary")
[ -n "$reported" ] || fail "cannot read the count from: $summary"
# The senders it names: "..., gaps in their seq): ID N, ID N" (or "lost 0 ...": none).
named=$(sed -n 's/^[^:]*: [^:]*: //p' <<<"$summary" | tr ',' '\n' | awk 'NF >= 2 { print $1 }')
for id in $named; do
  case $id in rogue-log-*) ;; *) fail "the logger reports lost records of $id, a real service: $summary" ;; esac
done
gaps=$(awk '$1 ~ /^rogue-log-/ { s += $5 - $4 + 1 - $3 } END { print s + 0 }' "$TMP/per_sender.txt")
[ "$reported" = "$gaps" ] || fail "the logger reports $reported lost, the recording's rogue seq have $gaps gaps"
if [ "$reported" -gt 0 ]; then
  grep -q 'lost .* imp/log record.* of rogue-log-' "$TMP/logger.log" ||
    fail "the logger lost $reported records but warned about none while running"
fi
say "PASS (real services complete; rogue $rogue_kept of $rogue_sent recorded, $reported reported lost)"
