#!/usr/bin/env bash
# imp-logger killed with SIGKILL in the middle of a run: its MCAP file has no summary and no
# footer, and the readers must still read it up to its last complete chunk. Checks: `imp
# log-read` exits 0, warns that the file was not finished, and prints exactly as many
# messages as Node's @mcap/core stream reader finds (each decoded by
# @foxglove/omgidl-serialization); every recorded result has its evaluations.csv value; the
# file cut in the middle (inside a chunk) is still read up to the chunk before.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=mcap_kill9
DOMAIN=${IMP_TEST_DOMAIN:-32}
BUDGET=80
source "$(dirname "$0")/common.sh"
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
NODE_DIR=$REPO_ROOT/tests/node
command -v node >/dev/null || { say "SKIP: node is not installed (deploy/setup.sh installs it)"; exit 77; }
[ -d "$NODE_DIR/node_modules/@mcap/core" ] || { say "SKIP: $NODE_DIR/node_modules missing (deploy/setup.sh runs npm ci there)"; exit 77; }

start_bg logger "$SERVICE_LIMIT" "$LOGGER_BIN" --id logger --domain "$DOMAIN" --dir "$TMP/rec" --chunk-ms 100 --log-level info
start_generator gen
start_worker w1 2
sleep 1
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "kill -9 of the logger once the run has results and a closed chunk holds one"
# A chunk is closed once it is --chunk-ms old, by the logger's own thread: on a loaded machine
# that can come after the whole (short) run, so the kill waits for a result that a reader can
# already see in the file, not only for rows in evaluations.csv.
deadline=$((SECONDS + 60))
until [ "$(data_rows "$(run_dir "$TMP/dist")/evaluations.csv")" -ge 20 ] &&
      live=$(ls "$TMP"/rec/*.mcap 2>/dev/null | head -n1) && [ -n "$live" ] &&
      { "$CLI_BIN" log-read "$live" >"$TMP/live.out" 2>/dev/null || true; } &&
      grep -q ' imp/episode/result {' "$TMP/live.out"; do
  [ $SECONDS -lt $deadline ] || fail "no 20 evaluations, or no result in a closed chunk of the recording, in 60 s"
  sleep 0.2
done
kill -KILL "$(service_pid logger)"
{ wait "${PID_OF[logger]}"; } 2>/dev/null || true
wait_exit learner
rec=$(ls "$TMP"/rec/*.mcap | head -n1)
[ -n "$rec" ] || fail "no .mcap recording in $TMP/rec"
run=$(run_dir "$TMP/dist")

# read FILE LABEL: both readers on FILE; they must agree on the number of messages.
read_both() {
  local file=$1 label=$2 rc=0
  "$CLI_BIN" log-read "$file" >"$TMP/$label.out" 2>"$TMP/$label.err" || rc=$?
  [ "$rc" = 0 ] || fail "$label: imp log-read exited $rc"
  grep -q 'warning: .*\(without Data End\|cut short\|record header\)' "$TMP/$label.err" \
    || fail "$label: imp log-read did not warn that the file is unfinished: $(cat "$TMP/$label.err")"
  node "$NODE_DIR/read_mcap.js" "$file" --evaluations "$run/evaluations.csv" --only-recorded \
    >"$TMP/$label.json" 2>&1 || { cat "$TMP/$label.json" >&2; fail "$label: the Node readers found problems"; }
  local ours theirs results
  ours=$(wc -l <"$TMP/$label.out")
  theirs=$(node -e 'const r = JSON.parse(require("fs").readFileSync(process.argv[1]));
    if (r.complete) throw new Error("complete?"); if (r.decoded !== r.messages) throw new Error("undecoded");
    console.log(r.messages)' "$TMP/$label.json") || fail "$label: reader summary"
  [ "$ours" = "$theirs" ] || fail "$label: imp log-read printed $ours messages, @mcap/core read $theirs"
  results=$(grep -c ' imp/episode/result {' "$TMP/$label.out" || true)
  say "  $label: $ours messages, $results results" >&2
  echo "$ours $results"
}
check "the killed recording is read by imp log-read and by @mcap/core alike"
read -r m_full n_full < <(read_both "$rec" killed | tail -n1)
[ "$n_full" -ge 1 ] || fail "no result in the killed recording"

check "the same file cut in the middle (inside a chunk) is read up to the chunk before"
size=$(stat -c %s "$rec")
head -c $((size / 2)) "$rec" >"$TMP/cut.mcap"
read -r m_cut n_cut < <(read_both "$TMP/cut.mcap" cut | tail -n1)
[ "$m_cut" -ge 1 ] && [ "$m_cut" -lt "$m_full" ] || fail "the half file has $m_cut messages (whole: $m_full)"
[ "$n_cut" -le "$n_full" ] || fail "the half file has more results ($n_cut) than the whole ($n_full)"
say "PASS (killed: $m_full messages, $n_full results readable; cut in half: $m_cut messages)"
