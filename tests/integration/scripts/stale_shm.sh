#!/usr/bin/env bash
# Stale Fast DDS shared-memory files are removed by deploy/up.sh, and only stale ones: two
# workers run (shared memory on: loopback default); one is killed with SIGKILL, which leaves its
# segment files in /dev/shm (the defect: they piled up). `up.sh --workers-only --sims 1` must
# remove the dead worker's files, keep the live worker's (their lock is held), and the live
# worker must still be listed by imp ps.
set -euo pipefail
# shellcheck disable=SC2034,SC1091
TEST_NAME=stale_shm
DOMAIN=${IMP_TEST_DOMAIN:-17}
source "$(dirname "$0")/common.sh"
export IMP_BUILD_DIR=$IMP_BIN
STACK=$TMP/stack
trap 'rc=$?; "$REPO_ROOT/deploy/down.sh" --stack "$STACK" --grace 5 >/dev/null 2>&1; (exit $rc); cleanup' EXIT
[ -d /dev/shm ] || { echo "[$TEST_NAME] SKIP: no /dev/shm"; exit 77; }

shm_files_of() {  # PID: the /dev/shm/fastrtps_* segment files it maps, one per line
  grep -o '/dev/shm/fastrtps_[0-9a-z]*' "/proc/$1/maps" 2>/dev/null | grep -v '_port' | sort -u || true
}
start_worker live 1
start_worker victim 1
live_pid=$(service_pid live) victim_pid=$(service_pid victim)
check "both workers map shared-memory segments (within 10 s)"
deadline=$((SECONDS + 10))
until [ -n "$(shm_files_of "$live_pid")" ] && [ -n "$(shm_files_of "$victim_pid")" ]; do
  [ $SECONDS -lt $deadline ] || fail "no fastrtps segment mapped by the workers"
  sleep 0.1
done
sleep 1  # let them discover each other (each maps the other's port segment too)
live_files=$(shm_files_of "$live_pid")
victim_own=$(comm -23 <(shm_files_of "$victim_pid") <(echo "$live_files"))
[ -n "$victim_own" ] || fail "the victim maps no segment of its own"
kill -KILL "$victim_pid"
{ wait "${PID_OF[victim]}"; } 2>/dev/null || true
check "after SIGKILL the victim's segments are left behind in /dev/shm"
for f in $victim_own; do [ -e "$f" ] || fail "$f vanished by itself (nothing to clean: test premise wrong)"; done
say "  left behind: $(echo $victim_own)"

check "deploy/up.sh --workers-only --sims 1 removes them and keeps the live worker's"
"$REPO_ROOT/deploy/up.sh" --workers-only --sims 1 --stack "$STACK" --runs "$TMP/runs" --domain "$DOMAIN" --wait 30 >"$TMP/up.log" 2>&1 ||
  fail "up.sh exited $?: $(tail -n 3 "$TMP/up.log")"
for f in $victim_own; do [ ! -e "$f" ] || fail "stale $f is still there"; done
for f in $live_files; do [ -e "$f" ] || fail "the live worker's $f was removed"; done
check "the live worker is still listed by imp ps"
"$CLI_BIN" ps --domain "$DOMAIN" >"$TMP/ps.out" 2>&1 || fail "imp ps exited $?: $(cat "$TMP/ps.out")"
grep -q '^physics  *live ' "$TMP/ps.out" || fail "imp ps does not list the live worker: $(cat "$TMP/ps.out")"
say "PASS"
