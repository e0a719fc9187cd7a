#!/usr/bin/env bash
# The arm bridge's one-command demo (docs/arm-bridge.md): the emulated OpenMANIPULATOR-X
# servos on a pseudo-terminal, imp-arm-bridge on that pty, and `imp live` printing the state
# stream; or, with --sim, imp-physics --role live in place of emulator + bridge (the same
# topics: `imp live` cannot tell the difference). Everything stops on Ctrl-C or after
# --duration seconds; every process started here is stopped (SIGTERM) and reaped.
#   deploy/arm-demo.sh [--sim] [--mode servo_pd|host_torque] [--duration S] [--domain D]
#                      [--activate] [--rate N] [--learn [EXPERIMENT]]
#   --activate   also send an activation and a target (imp live --activate ...) so the arm moves
#   --learn      learn on the emulated arm: imp-arm-bridge --worker + imp-generator + imp-learner
#                with EXPERIMENT (default deploy/experiments/real-arm-short.json); with --sim
#                on imp-physics instead; prints the learner's summary (runs in runs/)
# The build tree is build/ (IMP_BUILD_DIR overrides it).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="${IMP_BUILD_DIR:-$here/build}"
sim=0 mode=servo_pd duration=20 domain=0 activate=0 rate=20 learn=0
experiment="$here/deploy/experiments/real-arm-short.json"
while [ $# -gt 0 ]; do
  case "$1" in
    --sim) sim=1 ;;
    --mode) mode=${2:?}; shift ;;
    --duration) duration=${2:?}; shift ;;
    --domain) domain=${2:?}; shift ;;
    --activate) activate=1 ;;
    --rate) rate=${2:?}; shift ;;
    --learn) learn=1
             if [ $# -gt 1 ] && [ "${2#--}" = "$2" ]; then experiment=$2; shift; fi ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "arm-demo.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
case "$mode" in
  servo_pd) config="$here/services/arm_bridge/bridge/config/openmanipulator-x.json" ;;
  host_torque) config="$here/services/arm_bridge/bridge/config/openmanipulator-x-host-torque.json" ;;
  *) echo "arm-demo.sh: --mode must be servo_pd or host_torque" >&2; exit 2 ;;
esac
scene="$here/deploy/scenes/openmanipulator-x.json"
exes=(services/cli/imp services/physics/imp-physics services/arm_bridge/bridge/imp-arm-bridge
      services/arm_bridge/emulator/imp-arm-emulator)
[ "$learn" = 1 ] && exes+=(services/generator/imp-generator services/learner/imp-learner)
[ "$learn" = 1 ] && [ ! -f "$experiment" ] && { echo "arm-demo.sh: no experiment $experiment" >&2; exit 2; }
for exe in "${exes[@]}"; do
  [ -x "$bin/$exe" ] || { echo "arm-demo.sh: $bin/$exe is not built" >&2; exit 1; }
done

work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

if [ "$learn" = 1 ]; then
  # Learning: the learner sends candidates to whichever episode worker it finds on the domain.
  if [ "$sim" = 1 ]; then
    "$bin/services/physics/imp-physics" --domain "$domain" --log-level info 2> "$work/sim.log" &
    pids+=($!)
    echo "arm-demo: imp-physics (episode worker), log $work/sim.log"
  else
    "$bin/services/arm_bridge/emulator/imp-arm-emulator" --scene "$scene" --ids 1,2,3 \
      --return-delay-us 0 > "$work/emulator.out" 2> "$work/emulator.log" &
    pids+=($!)
    for _ in $(seq 100); do [ -s "$work/emulator.out" ] && break; sleep 0.05; done
    pty=$(head -n 1 "$work/emulator.out")
    [ -n "$pty" ] || { echo "arm-demo.sh: the emulator printed no pty" >&2; cat "$work/emulator.log" >&2; exit 1; }
    echo "arm-demo: emulator on $pty"
    "$bin/services/arm_bridge/bridge/imp-arm-bridge" --arm-config "$config" --device "$pty" \
      --worker --scene "$scene" --domain "$domain" --log-level info 2> "$work/bridge.log" &
    pids+=($!)
    echo "arm-demo: imp-arm-bridge --worker ($mode), log $work/bridge.log"
  fi
  "$bin/services/generator/imp-generator" --domain "$domain" 2> "$work/generator.log" &
  pids+=($!)
  echo "arm-demo: learning $experiment (imp-learner; progress every 2 s)"
  rc=0
  "$bin/services/learner/imp-learner" "$experiment" --domain "$domain" --queue-ahead 0 \
    --log-level info 2> >(grep --line-buffered -E "evaluations|completed|error" >&2) || rc=$?
  [ "$sim" = 1 ] || grep -E "candidate [0-9]+ of" "$work/bridge.log" | sed 's/^/arm-demo: bridge: /' | tail -n 20
  exit "$rc"
fi

if [ "$sim" = 1 ]; then
  "$bin/services/physics/imp-physics" --role live --scene "$scene" --arm-config "$config" \
    --domain "$domain" --log-level info 2> "$work/sim.log" &
  pids+=($!)
  echo "arm-demo: imp-physics --role live ($mode), log $work/sim.log"
else
  "$bin/services/arm_bridge/emulator/imp-arm-emulator" --scene "$scene" --ids 1,2,3 \
    --return-delay-us 0 > "$work/emulator.out" 2> "$work/emulator.log" &
  pids+=($!)
  for _ in $(seq 100); do [ -s "$work/emulator.out" ] && break; sleep 0.05; done
  pty=$(head -n 1 "$work/emulator.out")
  [ -n "$pty" ] || { echo "arm-demo.sh: the emulator printed no pty" >&2; cat "$work/emulator.log" >&2; exit 1; }
  echo "arm-demo: emulator on $pty"
  "$bin/services/arm_bridge/bridge/imp-arm-bridge" --arm-config "$config" --device "$pty" \
    --domain "$domain" --log-level info 2> "$work/bridge.log" &
  pids+=($!)
  echo "arm-demo: imp-arm-bridge ($mode), log $work/bridge.log"
fi

extra=()
if [ "$activate" = 1 ]; then
  extra=(--activate --kp 3 --kd 0.03 --torque-limit 1 --target 0.4,-0.3,0.2)
fi
"$bin/services/cli/imp" live --domain "$domain" --arm omx --rate "$rate" --duration "$duration" \
  "${extra[@]}" || true
