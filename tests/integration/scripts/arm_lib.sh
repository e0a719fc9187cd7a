#!/usr/bin/env bash
# arm_lib.sh: the arm helpers shared by common.sh and viewer_lib.sh (not a test itself). Both
# libraries provide what these use: IMP_BIN, REPO_ROOT, TMP, fail and start_bg NAME LIMIT CMD
# (output in $TMP/NAME.out).

# require_arm_binaries: sets BRIDGE_BIN and EMU_BIN (imp-arm-bridge, imp-arm-emulator); fails
# unless both are built.
require_arm_binaries() {
  BRIDGE_BIN=$IMP_BIN/services/arm_bridge/bridge/imp-arm-bridge
  EMU_BIN=$IMP_BIN/services/arm_bridge/emulator/imp-arm-emulator
  local b
  for b in "$BRIDGE_BIN" "$EMU_BIN"; do
    [ -x "$b" ] || fail "missing binary $b (build targets imp-arm-bridge imp-arm-emulator)"
  done
}
# start_arm_emulator NAME LIMIT ARGS...: imp-arm-emulator (EMU_BIN) on a pty under start_bg;
# sets EMU_PTY to the pty it prints first (fails if none within 5 s).
start_arm_emulator() {
  local name=$1 limit=$2
  shift 2
  start_bg "$name" "$limit" "$EMU_BIN" "$@"
  EMU_PTY=""
  for _ in $(seq 100); do
    [ -s "$TMP/$name.out" ] && EMU_PTY=$(head -n 1 "$TMP/$name.out") && break
    sleep 0.05
  done
  [ -n "$EMU_PTY" ] || fail "the emulator printed no pty"
}
# loaded_machine_arm_config OUT: the shipped bridge configuration with the link-loss and Bus
# Watchdog margins of the tests on this shared, loaded machine (a stalled test process must not
# read as a lost link), written to OUT.
loaded_machine_arm_config() {
  sed -e 's/"lost_link_reads": 5/"lost_link_reads": 20/' -e 's/"bus_watchdog_s": 0.1,/"bus_watchdog_s": 0.5,/' \
    "$REPO_ROOT/services/arm_bridge/bridge/config/openmanipulator-x.json" >"$1"
  grep -q '"lost_link_reads": 20' "$1" || fail "could not adapt the bridge configuration"
}
