# shellcheck shell=bash
# viewer_lib.sh: helpers sourced by the viewer_*.sh and ros2_*.sh scripts (not a test itself).
# Each script sets DOMAIN and TEST_NAME, then sources this file. Provides $TMP, start_bg (a
# process under `timeout`, killed with its children by the EXIT trap, logs printed on failure),
# start_live (imp-physics --role live on the OpenMANIPULATOR-X scene; --trajectory
# $LEMNISCATE gives it its partner), start_viewer (imp-viewer
# on a free loopback port, $VIEWER_PORT), need_node_packages (exit 77 when npm ci was not run).
# Binaries: $IMP_BIN/services/... (ctest sets IMP_BIN to the build directory).
set -euo pipefail

SCRIPT_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO_ROOT=$(cd "$SCRIPT_DIR/../../.." && pwd)
IMP_BIN=${IMP_BIN:-$REPO_ROOT/build}
NODE_DIR=$REPO_ROOT/tests/node-viewer
PHYS_BIN=${IMP_PHYS_BIN:-$IMP_BIN/services/physics/imp-physics}
VIEWER_BIN=$IMP_BIN/services/viewer/imp-viewer
DUMP_BIN=$IMP_BIN/services/viewer/imp-arm-state-dump
PROBE_BIN=$IMP_BIN/services/viewer/imp-ros2-probe
# The OpenMANIPULATOR-X scene started bent, without joint damping and with wide limits: torque
# off, it swings as a triple pendulum for as long as the test runs (an upright arm would balance).
SCENE=$NODE_DIR/omx-swinging.json
ARM_CONFIG=$REPO_ROOT/services/arm_bridge/bridge/config/openmanipulator-x.json
# The partner's lemniscate in front of the arm, for the live role and the viewer.
LEMNISCATE=$NODE_DIR/omx-lemniscate.json

PIDS=()
TMP=$(mktemp -d "${TMPDIR:-/tmp}/imp-${TEST_NAME:-viewer}.XXXXXX")
say() { echo "[$TEST_NAME] $*"; }
fail() { echo "[$TEST_NAME] FAIL: $*" >&2; exit 1; }
skip() { echo "[$TEST_NAME] SKIP: $*"; exit 77; }

cleanup() {
  local rc=$? pid
  set +e
  trap - EXIT INT TERM
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  local deadline=$((SECONDS + 10))
  for pid in "${PIDS[@]}"; do
    while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  done
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for f in "$TMP"/*.log; do
      [ -s "$f" ] || continue
      echo "----- $(basename "$f") (last 30 lines)" >&2
      tail -n 30 "$f" >&2
    done
  fi
  [ "${IMP_TEST_KEEP:-0}" = 1 ] && echo "[$TEST_NAME] kept $TMP" || rm -rf "$TMP"
  exit "$rc"
}
trap cleanup EXIT INT TERM

for b in "$PHYS_BIN" "$VIEWER_BIN" "$DUMP_BIN"; do
  [ -x "$b" ] || fail "missing binary $b (set IMP_BIN to the build directory; build imp-physics imp-viewer imp-arm-state-dump imp-ros2-probe)"
done

need_node_packages() {
  command -v node >/dev/null 2>&1 || skip "node is not installed (deploy/setup.sh installs it)"
  for p in "$@"; do
    [ -d "$NODE_DIR/node_modules/$p" ] || skip "$NODE_DIR/node_modules/$p missing: run deploy/setup.sh (npm ci in tests/node-viewer)"
  done
}

# start_bg NAME LIMIT CMD...: CMD under `timeout LIMIT`; stdout $TMP/NAME.out, stderr $TMP/NAME.log.
start_bg() {
  local name=$1 limit=$2
  shift 2
  timeout -k 5 "$limit" "$@" >"$TMP/$name.out" 2>"$TMP/$name.log" &
  PIDS+=("$!")
  LAST_PID=$!
}
source "$SCRIPT_DIR/arm_lib.sh"

# start_live [EXTRA ARGS...]: the simulated arm in real time, inactive (torque off) until
# activated: it falls under gravity and swings, so its joint angles change from cycle to cycle.
start_live() {
  start_bg live 100 "$PHYS_BIN" --role live --scene "$SCENE" --arm-config "$ARM_CONFIG" \
    --domain "$DOMAIN" --log-level info "$@"
}

# start_viewer [EXTRA ARGS...]: sets VIEWER_PORT once the viewer printed its URL.
start_viewer() {
  start_bg viewer 100 "$VIEWER_BIN" --scene "$SCENE" --port 0 --domain "$DOMAIN" --log-level info "$@"
  local i
  for i in $(seq 100); do
    VIEWER_PORT=$(sed -n 's|^imp-viewer: http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$TMP/viewer.out" 2>/dev/null | head -n 1)
    [ -n "$VIEWER_PORT" ] && return 0
    kill -0 "$LAST_PID" 2>/dev/null || fail "imp-viewer exited at start"
    sleep 0.1
  done
  fail "imp-viewer printed no URL in 10 s"
}

# start_dump COUNT SECONDS [EXTRA ARGS...]: a plain DDS subscriber's view of imp/arm/state, in
# $TMP/dump.out (one flushed line per sample, so stopping it early loses nothing); e.g.
# --partner-out FILE for imp/arm/partner too.
start_dump() {
  local count=$1 seconds=$2
  shift 2
  start_bg dump $((seconds + 10)) "$DUMP_BIN" --domain "$DOMAIN" --count "$count" --duration "$seconds" "$@"
  DUMP_PID=$LAST_PID
}
