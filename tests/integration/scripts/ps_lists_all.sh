#!/usr/bin/env bash
# `imp ps` tells the truth on a loaded machine: a stack of imp-generator, 2 imp-physics workers
# and imp-logger, while two CPU hogs and a repeating `imp learn` keep both cores busy (the load
# of `ctest -j2`); `imp ps` (default options) runs TRIES times, PARALLEL at once, and every
# run must exit 0 and list all four services. Then, with the stack stopped, `imp ps` must exit
# 1 with "no services" on stderr, and `--json` must be one JSON object.
# IMP_PS_TRIES / IMP_PS_PARALLEL change the counts (defaults 100 and 4).
set -euo pipefail
# shellcheck disable=SC2034,SC1091
TEST_NAME=ps_lists_all
DOMAIN=${IMP_TEST_DOMAIN:-16}
TRIES=${IMP_PS_TRIES:-100}
PARALLEL=${IMP_PS_PARALLEL:-4}
source "$(dirname "$0")/common.sh"
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
IDS=(gen w1 w2 logger-ps)

start_generator gen
start_worker w1 1
start_worker w2 1
start_bg logger-ps "$SERVICE_LIMIT" "$LOGGER_BIN" --id logger-ps --domain "$DOMAIN" --dir "$TMP/rec"
# Load: both cores busy for the whole test (bounded by timeout).
start_bg hog1 170 bash -c 'while :; do :; done'
start_bg hog2 170 bash -c 'while :; do :; done'
start_bg learn-loop 170 bash -c "while :; do '$CLI_BIN' learn '$EXPERIMENT' --out '$TMP/load-runs' --budget 300 --quiet >/dev/null 2>&1; rm -rf '$TMP/load-runs'; done"

lists_all() {  # FILE: the ps output lists every id
  local id
  for id in "${IDS[@]}"; do grep -q "^[a-z]* *$id " "$1" || return 1; done
}
check "the stack is up: imp ps lists ${IDS[*]} (within 30 s)"
deadline=$((SECONDS + 30))
until "$CLI_BIN" ps --domain "$DOMAIN" >"$TMP/ps-first.out" 2>"$TMP/ps-first.err" && lists_all "$TMP/ps-first.out"; do
  [ $SECONDS -lt $deadline ] || fail "imp ps never listed all services: $(cat "$TMP/ps-first.out" "$TMP/ps-first.err")"
  sleep 0.2
done

check "$TRIES runs of imp ps ($PARALLEL at a time, under load) each exit 0 and list all four"
t0=$(now)
one_try() {  # N: 0 when the run listed everyone
  local n=$1 rc=0
  "$CLI_BIN" ps --domain "$DOMAIN" >"$TMP/ps-$n.out" 2>"$TMP/ps-$n.err" || rc=$?
  [ "$rc" = 0 ] && lists_all "$TMP/ps-$n.out" && return 0
  echo "try $n: exit $rc" >>"$TMP/ps-failures.out"
  cat "$TMP/ps-$n.out" "$TMP/ps-$n.err" >>"$TMP/ps-failures.out"
  return 1
}
ok=0 bad=0 n=0
while [ "$n" -lt "$TRIES" ]; do
  batch=()
  for _ in $(seq 1 "$PARALLEL"); do
    [ "$n" -lt "$TRIES" ] || break
    n=$((n + 1))
    one_try "$n" &
    batch+=($!)
  done
  for pid in "${batch[@]}"; do
    if wait "$pid"; then ok=$((ok + 1)); else bad=$((bad + 1)); fi
  done
  for name in gen w1 w2 logger-ps; do is_running "$name" || fail "$name stopped during the test"; done
done
say "  $ok of $TRIES runs listed all four services ($(elapsed "$t0") s)"
[ "$bad" = 0 ] || { head -n 60 "$TMP/ps-failures.out" >&2; fail "$bad of $TRIES runs of imp ps missed a service"; }

check "imp ps --json is one JSON object listing the four"
"$CLI_BIN" ps --json --domain "$DOMAIN" >"$TMP/ps.json" || fail "imp ps --json exited $?"
[ "$(wc -l <"$TMP/ps.json")" = 1 ] || fail "imp ps --json printed more than one line"
for id in "${IDS[@]}"; do grep -q "\"id\":\"$id\"" "$TMP/ps.json" || fail "imp ps --json misses $id: $(cat "$TMP/ps.json")"; done

check "with nothing running on another domain, imp ps exits 1 and says 'no services' on stderr"
rc=0
"$CLI_BIN" ps --domain $((DOMAIN + 100)) --wait 3 >"$TMP/ps-none.out" 2>"$TMP/ps-none.err" || rc=$?
[ "$rc" = 1 ] || fail "imp ps with no services exited $rc, expected 1"
grep -q "no services" "$TMP/ps-none.err" || fail "stderr does not say 'no services': $(cat "$TMP/ps-none.err")"
say "PASS"
