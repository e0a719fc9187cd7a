#!/usr/bin/env bash
# The real imp-logger's CPU per message and bytes per episode, MCAP vs JSON lines: the same
# learning run (imp-generator, one imp-physics, imp-learner; loopback, domain 37) recorded
# once per format, the logger's user+system CPU read from /proc before it stops. Runs are
# not identical (the learner's speculation depends on timing), so the per-message and
# per-episode figures are compared, not the totals. docs/benchmarks.md, "Recording formats".
#   IMP_BIN=build tests/bench/logger_cpu.sh [BUDGET]
set -euo pipefail
case ${1:-} in -h | --help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
# shellcheck disable=SC2034,SC1091
TEST_NAME=logger_cpu
DOMAIN=${IMP_TEST_DOMAIN:-37}
BUDGET=${1:-600}
source "$(dirname "$0")/../integration/scripts/common.sh"
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
tick=$(getconf CLK_TCK)

declare -A CPU BYTES MSGS EPIS
for format in jsonl mcap; do
  start_bg "logger-$format" "$SERVICE_LIMIT" "$LOGGER_BIN" --id "logger-$format" --domain "$DOMAIN" \
    --dir "$TMP/rec-$format" --format "$format" --log-level info
  start_generator "gen-$format"
  start_worker "w-$format" 2
  sleep 1
  start_learner "learner-$format" "$TMP/dist-$format" --budget "$BUDGET"
  wait_exit "learner-$format"
  sleep 1
  pid=$(service_pid "logger-$format")
  read -r ut st < <(awk '{print $14, $15}' "/proc/$pid/stat")
  kill -TERM "$pid" "$(service_pid "gen-$format")" "$(service_pid "w-$format")"
  wait "${PID_OF[logger-$format]}" || true
  line=$(grep '^imp-logger: recorded ' "$TMP/logger-$format.log")
  MSGS[$format]=$(echo "$line" | awk '{print $3}')
  EPIS[$format]=$(echo "$line" | grep -o 'imp/episode/result [0-9]*' | awk '{print $2}')
  CPU[$format]=$(awk -v u="$ut" -v s="$st" -v t="$tick" 'BEGIN { print (u + s) / t }')
  BYTES[$format]=$(cat "$TMP/rec-$format"/* | wc -c)
  wait "${PID_OF[gen-$format]}" "${PID_OF[w-$format]}" 2>/dev/null || true
done
printf '%-32s %14s %14s %10s\n' "" "JSON lines" "MCAP+zstd" "JSON/MCAP"
printf '%-32s %14s %14s\n' "messages recorded" "${MSGS[jsonl]}" "${MSGS[mcap]}"
printf '%-32s %14s %14s\n' "episode results recorded" "${EPIS[jsonl]}" "${EPIS[mcap]}"
awk -v a="${BYTES[jsonl]}" -v b="${BYTES[mcap]}" -v ea="${EPIS[jsonl]}" -v eb="${EPIS[mcap]}" \
  'BEGIN { printf "%-32s %14.0f %14.0f %10.2f\n", "bytes per episode", a / ea, b / eb, (a / ea) / (b / eb) }'
awk -v a="${CPU[jsonl]}" -v b="${CPU[mcap]}" -v ma="${MSGS[jsonl]}" -v mb="${MSGS[mcap]}" \
  'BEGIN { printf "%-32s %14.1f %14.1f %10.2f\n", "logger CPU per message (us)", a / ma * 1e6, b / mb * 1e6, (a / ma) / (b / mb) }'
echo "(logger CPU: user+system from /proc, whole process: DDS receive threads, status, recording; clock ticks of 1/$tick s)"
