# shellcheck shell=bash disable=SC2046
# common.sh: helpers sourced by the integration scripts in this directory (not a test itself).
#
# Each script sets DOMAIN (a DDS domain of its own) and TEST_NAME, then sources this file.
# Provides: a temp dir ($TMP), a trap that stops every process started with start_bg (TERM,
# then KILL, children included) and removes $TMP, also on failure, printing the services' logs
# when the script fails; bounded waits; the embedded reference run; best.json comparison.
# Binaries: $IMP_BIN/services/... (ctest sets IMP_BIN=<build dir>); default: <repo>/build.
# IMP_TEST_KEEP=1 keeps the temp dir (logs, run directories) for inspection.
set -euo pipefail

SCRIPT_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO_ROOT=$(cd "$SCRIPT_DIR/../../.." && pwd)
IMP_BIN=${IMP_BIN:-$SCRIPT_DIR/../../../build}
EXPERIMENT=${IMP_EXPERIMENT:-$REPO_ROOT/tests/assets/experiments/tiny-config1.json}
EXPERIMENT_NAME=tiny-config1

GEN_BIN=$IMP_BIN/services/generator/imp-generator
PHYS_BIN=$IMP_BIN/services/physics/imp-physics
LEARNER_BIN=$IMP_BIN/services/learner/imp-learner
CLI_BIN=$IMP_BIN/services/cli/imp

# Upper bounds (seconds) on every service; the ctest TIMEOUT is 180.
SERVICE_LIMIT=${SERVICE_LIMIT:-150}
LEARNER_LIMIT=${LEARNER_LIMIT:-120}
EMBEDDED_LIMIT=${EMBEDDED_LIMIT:-60}

PIDS=()
declare -A PID_OF=()
TMP=$(mktemp -d "${TMPDIR:-/tmp}/imp-${TEST_NAME:-it}.XXXXXX")
FAILED_MSG=""

say() { echo "[$TEST_NAME] $*"; }
check() { echo "[$TEST_NAME] CHECK: $*"; }
fail() {
  FAILED_MSG="$*"
  echo "[$TEST_NAME] FAIL: $*" >&2
  exit 1
}
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }

# Children of a pid (the service under its `timeout` wrapper).
children_of() { pgrep -P "$1" 2>/dev/null || true; }

cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  local pid
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  # Bounded: up to 10 s for a graceful stop, then KILL (the wrapper and its child).
  local deadline=$((SECONDS + 10)) alive
  while :; do
    alive=0
    for pid in "${PIDS[@]}"; do
      if kill -0 "$pid" 2>/dev/null && [ "$(ps -o stat= -p "$pid" 2>/dev/null | cut -c1)" != Z ]; then
        alive=1
      fi
    done
    [ "$alive" = 0 ] && break
    if [ $SECONDS -ge $deadline ]; then
      for pid in "${PIDS[@]}"; do
        kill -KILL $(children_of "$pid") "$pid" 2>/dev/null
      done
      break
    fi
    sleep 0.1
  done
  wait 2>/dev/null
  if [ "$rc" != 0 ] && [ "$rc" != 77 ]; then
    echo "[$TEST_NAME] ---- failed (exit $rc): logs from $TMP ----" >&2
    local f
    for f in "$TMP"/*.log "$TMP"/*.out; do
      [ -s "$f" ] || continue
      local n=60
      case $f in *.out) n=20 ;; esac
      echo "==== $(basename "$f") (last $n lines) ====" >&2
      tail -n "$n" "$f" >&2
    done
    [ -n "$FAILED_MSG" ] && echo "[$TEST_NAME] FAIL: $FAILED_MSG" >&2
  fi
  if [ -n "${IMP_TEST_KEEP:-}" ]; then
    echo "[$TEST_NAME] kept $TMP (IMP_TEST_KEEP set)" >&2
  else
    rm -rf "$TMP"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

for b in "$GEN_BIN" "$PHYS_BIN" "$LEARNER_BIN" "$CLI_BIN"; do
  [ -x "$b" ] || fail "missing binary $b (set IMP_BIN to the build directory; build targets imp imp-physics imp-generator imp-learner)"
done
[ -f "$EXPERIMENT" ] || fail "missing experiment file $EXPERIMENT"

# start_bg NAME LIMIT CMD...: runs CMD under `timeout LIMIT` in the background; stderr goes to
# $TMP/NAME.log, stdout to $TMP/NAME.out; the wrapper's pid is in PID_OF[NAME].
start_bg() {
  local name=$1 limit=$2
  shift 2
  timeout -k 5 "$limit" "$@" >"$TMP/$name.out" 2>"$TMP/$name.log" &
  local pid=$!
  PIDS+=("$pid")
  PID_OF[$name]=$pid
}
source "$(dirname "${BASH_SOURCE[0]}")/arm_lib.sh"
start_generator() { # NAME
  start_bg "$1" "$SERVICE_LIMIT" "$GEN_BIN" --id "$1" --domain "$DOMAIN" --log-level info
}
start_worker() { # NAME SLOTS
  start_bg "$1" "$SERVICE_LIMIT" "$PHYS_BIN" --id "$1" --domain "$DOMAIN" --slots "$2" --log-level info
}
start_learner() { # NAME OUTDIR ARGS...
  local name=$1 out=$2
  shift 2
  mkdir -p "$out"
  start_bg "$name" "$LEARNER_LIMIT" "$LEARNER_BIN" "$EXPERIMENT" --id "$name" --domain "$DOMAIN" \
    --out "$out" --log-level info "$@"
}

# service_pid NAME: the pid of the service itself (the child of its timeout wrapper).
service_pid() {
  local wrapper=${PID_OF[$1]} deadline=$((SECONDS + 5)) kid
  while [ $SECONDS -lt $deadline ]; do
    kid=$(children_of "$wrapper" | head -n1)
    [ -n "$kid" ] && { echo "$kid"; return 0; }
    sleep 0.05
  done
  return 1
}
is_running() { # NAME
  local pid=${PID_OF[$1]}
  kill -0 "$pid" 2>/dev/null && [ "$(ps -o stat= -p "$pid" 2>/dev/null | cut -c1)" != Z ]
}

# wait_exit NAME: waits for the service (bounded by its timeout wrapper); fails unless it exits 0.
wait_exit() {
  local name=$1 rc=0
  wait "${PID_OF[$name]}" || rc=$?
  case $rc in
    0) ;;
    124 | 137) fail "$name did not finish within its time limit (timeout, exit $rc): hang?" ;;
    *) fail "$name exited with status $rc" ;;
  esac
}

# expect_only_own_requests WORKER...: stops each worker (SIGINT) and checks that its stop line
# counts no request for another worker (its request reader's content filter drops them).
expect_only_own_requests() {
  local w
  check "each worker got only its own requests (its stop line counts the others' that reached it)"
  for w in "$@"; do
    kill -INT "$(service_pid "$w")"
    wait "${PID_OF[$w]}" || fail "$w did not stop cleanly on SIGINT"
    grep -q 'stopping: .* 0 request(s) for other workers reached this one' "$TMP/$w.log" ||
      fail "$w: $(grep -o '[0-9]* request(s) for other workers reached this one' "$TMP/$w.log" || echo 'no stop line')"
  done
}

# run_dir OUTDIR: the single run directory the learner created under OUTDIR (empty if none yet).
run_dir() {
  local d
  for d in "$1/$EXPERIMENT_NAME"-*; do
    [ -d "$d" ] && { echo "$d"; return 0; }
  done
  return 0
}
# data_rows CSV: data rows written so far (0 if the file does not exist yet).
data_rows() {
  if [ -f "$1" ]; then
    local n
    n=$(wc -l <"$1")
    [ "$n" -gt 0 ] && echo $((n - 1)) || echo 0
  else
    echo 0
  fi
}

# run_embedded OUTDIR ARGS...: the reference (`imp learn`, one process, no DDS); prints its run dir.
run_embedded() {
  local out=$1 rc=0
  shift
  mkdir -p "$out"
  timeout -k 5 "$EMBEDDED_LIMIT" "$CLI_BIN" learn "$EXPERIMENT" --out "$out" --quiet "$@" \
    >"$TMP/embedded-$(basename "$out").out" 2>"$TMP/embedded-$(basename "$out").log" || rc=$?
  [ "$rc" = 0 ] || fail "embedded run (imp learn $* ) exited with status $rc"
  local d
  d=$(run_dir "$out")
  [ -n "$d" ] && [ -f "$d/best.json" ] || fail "embedded run wrote no best.json under $out"
  echo "$d"
}

# best_signature BEST_JSON: the "weights" array and the "value" line, as text (nlohmann writes
# doubles with round-trip precision, so equal text means bit-identical doubles).
best_signature() {
  local f=$1
  [ -f "$f" ] || { echo "MISSING $f"; return 0; }
  [ "$(grep -c '"value":' "$f")" = 1 ] || echo "EXPECTED ONE \"value\" LINE IN $f"
  grep -A200 '"weights"' "$f" | sed '/]/q'
  grep '"value":' "$f"
}
# expect_same_best DIST_RUN_DIR EMB_RUN_DIR LABEL
expect_same_best() {
  local a=$1/best.json b=$2/best.json label=$3
  [ -f "$a" ] || fail "$label: distributed run wrote no best.json ($a)"
  best_signature "$a" >"$TMP/sig-dist"
  best_signature "$b" >"$TMP/sig-emb"
  local n
  n=$(grep -c '^ *-\{0,1\}[0-9]' "$TMP/sig-emb" || true)
  check "$label: best weights ($n numbers) and value bit-identical to embedded: $(grep '"value":' "$b" | tr -d ' ,')"
  if ! diff "$TMP/sig-emb" "$TMP/sig-dist" >"$TMP/sig-diff"; then
    echo "--- embedded $b / +++ distributed $a" >&2
    cat "$TMP/sig-diff" >&2
    fail "$label: distributed best differs from embedded"
  fi
  say "  ok (best evaluation: distributed $(grep -m1 '"evaluation":' "$a" | tr -dc 0-9), embedded $(grep -m1 '"evaluation":' "$b" | tr -dc 0-9))"
}
# committed_rows CSV: the rows the optimizer committed, by evaluation number, all columns but the
# candidate id (speculation numbers candidates differently) and what follows `committed`.
committed_rows() { awk -F, 'NR > 1 && $13 == "1"' "$1" | sort -t, -k1,1n -s | cut -d, -f1,3-12; }
# expect_same_rows RUN_DIR EMBEDDED_DIR LABEL: the committed rows of evaluations.csv are the
# embedded run's, in order: evaluation number, value, status, every summary field and the best
# so far (not the candidate id, which speculation numbers differently), and best.json names the
# same evaluation. Results are told in ask order whatever order workers answer in.
expect_same_rows() {
  local a=$1/evaluations.csv b=$2/evaluations.csv label=$3
  check "$label: committed rows of evaluations.csv identical to embedded ($(($(wc -l <"$b") - 1)) rows there)"
  [ -f "$a" ] || fail "$label: no evaluations.csv in $1"
  if ! diff <(committed_rows "$b") <(committed_rows "$a") >"$TMP/rows-diff"; then
    echo "--- embedded $b / +++ distributed $a (first differences)" >&2
    head -n 8 "$TMP/rows-diff" >&2
    fail "$label: committed rows differ from the embedded run's"
  fi
  local ea eb
  ea=$(grep -m1 '"evaluation":' "$1/best.json" | tr -dc 0-9)
  eb=$(grep -m1 '"evaluation":' "$2/best.json" | tr -dc 0-9)
  [ "$ea" = "$eb" ] || fail "$label: best.json names evaluation $ea, the embedded run's $eb"
  say "  ok"
}
# expect_run_matches_embedded NAME OUTDIR LABEL: the learner NAME exits 0, and its run under
# OUTDIR (set as DIST) completed BUDGET evaluations with the best and the committed rows of the
# embedded run in EMB.
expect_run_matches_embedded() {
  local name=$1 out=$2 label=$3
  check "$name exits 0"
  wait_exit "$name"
  DIST=$(run_dir "$out")
  [ -n "$DIST" ] || fail "$name created no run directory under $out"
  expect_completed "$DIST" "$BUDGET" "$label"
  expect_same_best "$DIST" "$EMB" "$label"
  expect_same_rows "$DIST" "$EMB" "$label"
}
# run_two_workers_against_embedded: the embedded reference (EMB), then generator + 2 one-slot
# workers + learner on DOMAIN, budget BUDGET; the learner's run (DIST) must match EMB.
run_two_workers_against_embedded() {
  say "embedded reference: imp learn --budget $BUDGET"
  EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")
  say "distributed on DDS domain $DOMAIN: generator + 2 workers (1 slot each) + learner"
  start_generator gen
  start_worker w1 1
  start_worker w2 1
  start_learner learner "$TMP/dist" --budget "$BUDGET"
  expect_run_matches_embedded learner "$TMP/dist" "distributed"
}
# expect_completed RUN_DIR BUDGET LABEL: summary.json says completed with BUDGET evaluations.
expect_completed() {
  local s=$1/summary.json budget=$2 label=$3
  check "$label: summary.json status completed, evaluations $budget"
  [ -f "$s" ] || fail "$label: no summary.json in $1"
  grep -q '"status": "completed"' "$s" || fail "$label: summary status is not completed: $(grep '"status"' "$s" | tail -n1)"
  grep -q "^  \"evaluations\": $budget,\?\$" "$s" || fail "$label: summary evaluations is not $budget: $(grep '^  "evaluations"' "$s")"
}
# wait_rows OUTDIR ROWS LIMIT_S: until the learner's evaluations.csv has ROWS data rows.
wait_rows() {
  local out=$1 want=$2 deadline=$((SECONDS + $3)) rows=0 d
  while :; do
    d=$(run_dir "$out")
    [ -n "$d" ] && rows=$(data_rows "$d/evaluations.csv")
    [ "$rows" -ge "$want" ] && return 0
    is_running "${WAIT_ROWS_LEARNER:-learner}" || fail "learner ended before evaluations.csv had $want rows (had $rows)"
    [ $SECONDS -lt $deadline ] || fail "evaluations.csv has $rows rows after $3 s (wanted $want)"
    sleep 0.05
  done
}
# resent_count NAME: candidates sent again (worker lost + deadline passed) from the learner's
# final log line ("sent again: L lost, D deadline, H handed over").
resent_count() {
  sed -n 's/.*sent again: \([0-9][0-9]*\) lost, \([0-9][0-9]*\) deadline.*/\1 \2/p' "$TMP/$1.log" |
    tail -n1 | awk '{ print $1 + $2 }'
}
# handover_count NAME: candidates handed over by workers that stopped gracefully.
handover_count() {
  sed -n 's/.*deadline, \([0-9][0-9]*\) handed over.*/\1/p' "$TMP/$1.log" | tail -n1
}

# start_capture NAME IFACE FILTER [NETNS]: tcpdump in the background (inside network namespace
# NETNS when given) into $TMP/NAME.pcap; waits (bounded) until it listens, else returns 1.
start_capture() {
  local name=$1 iface=$2 filter=$3 ns=${4:-}
  start_bg "$name" "$SERVICE_LIMIT" ${ns:+ip netns exec "$ns"} \
    tcpdump -i "$iface" -n -p -U -w "$TMP/$name.pcap" "$filter"
  local deadline=$((SECONDS + 10))
  until grep -q 'listening on' "$TMP/$name.log" 2>/dev/null; do
    if ! is_running "$name"; then
      return 1
    fi
    [ $SECONDS -lt $deadline ] || return 1
    sleep 0.1
  done
}
stop_capture() { # NAME: SIGINT (tcpdump flushes and exits), bounded wait.
  local pid=${PID_OF[$1]}
  # shellcheck disable=SC2046  # word splitting wanted: one pid per word
  kill -INT $(children_of "$pid") 2>/dev/null || true
  local deadline=$((SECONDS + 10))
  while is_running "$1" && [ $SECONDS -lt $deadline ]; do sleep 0.1; done
  wait "$pid" 2>/dev/null || true
}
count_packets() { # PCAP
  tcpdump -r "$1" -n 2>/dev/null | wc -l
}
