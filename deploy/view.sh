#!/usr/bin/env bash
# Watch the arm in a browser: starts the simulated arm in real time (imp-physics --role live)
# and imp-viewer, prints the page's URL and runs until Ctrl-C.
#   deploy/view.sh [--port N] [--address A] [--domain D] [--scene FILE] [--trajectory FILE]
#                  [--activate] [--ros2] [--no-sim]
# --activate moves the arm to a target with `imp live` (when built); without it the arm is
# inactive (torque off) and hangs under gravity. --no-sim starts only the viewer (for an
# imp-arm-bridge or a live role already running on the domain). --ros2 also publishes the
# state as ROS 2 sensor_msgs/JointState on /joint_states (docs/ros2.md). --trajectory gives
# the simulated arm its partner (the scene's spring to the trajectory's lemniscate: the page
# draws the body, the spring and the path) and the viewer the path to draw.
# Binaries from $IMP_BUILD_DIR (default build/).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="${IMP_BUILD_DIR:-$here/build}"
port=8765 address=127.0.0.1 domain=${IMP_DOMAIN:-0} activate=0 sim=1 ros2=()
scene="$here/deploy/scenes/openmanipulator-x.json"
trajectory=""
config="$here/services/arm_bridge/bridge/config/openmanipulator-x.json"
while [ $# -gt 0 ]; do
  case "$1" in
    --port) port=${2:?--port needs a value}; shift ;;
    --address) address=${2:?--address needs a value}; shift ;;
    --domain) domain=${2:?--domain needs a value}; shift ;;
    --scene) scene=${2:?--scene needs a file}; shift ;;
    --trajectory) trajectory=${2:?--trajectory needs a file}; shift ;;
    --activate) activate=1 ;;
    --ros2) ros2=(--ros2) ;;
    --no-sim) sim=0 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "view.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[ -x "$bin/services/viewer/imp-viewer" ] || { echo "view.sh: $bin/services/viewer/imp-viewer is not built (deploy/setup.sh)" >&2; exit 1; }
[ -d "$here/tests/node-viewer/node_modules/three" ] ||
  echo "view.sh: three.js is missing (deploy/setup.sh runs npm ci in tests/node-viewer): the page will not draw" >&2

work=$(mktemp -d)
pids=()
cleanup() {
  trap - EXIT INT TERM
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

if [ "$sim" = 1 ]; then
  sim_args=(--role live --scene "$scene" --arm-config "$config" --domain "$domain" --log-level info)
  # With a trajectory the simulated arm also has its partner (a spring to the lemniscate's
  # point, imp/arm/partner), which the page draws.
  [ -n "$trajectory" ] && sim_args+=(--trajectory "$trajectory")
  "$bin/services/physics/imp-physics" "${sim_args[@]}" "${ros2[@]}" 2> "$work/sim.log" &
  pids+=($!)
fi
viewer_args=(--scene "$scene" --address "$address" --port "$port" --domain "$domain")
[ -n "$trajectory" ] && viewer_args+=(--trajectory "$trajectory")
"$bin/services/viewer/imp-viewer" "${viewer_args[@]}" > "$work/viewer.out" 2> "$work/viewer.log" &
pids+=($!)
for _ in $(seq 100); do grep -q '^imp-viewer: http' "$work/viewer.out" 2>/dev/null && break; sleep 0.1; done
grep '^imp-viewer: http' "$work/viewer.out" || { echo "view.sh: imp-viewer did not start:" >&2; cat "$work/viewer.log" >&2; exit 1; }
echo "view.sh: open the URL above in a browser (Ctrl-C stops); logs in $work"
if [ "$activate" = 1 ]; then
  if [ -x "$bin/services/cli/imp" ]; then
    "$bin/services/cli/imp" live --domain "$domain" --arm omx --rate 100 --duration 100000 \
      --activate --kp 3 --kd 0.03 --torque-limit 1 --target 0.4,-0.3,0.2 > "$work/live.out" 2>&1 &
    pids+=($!)
  else
    echo "view.sh: $bin/services/cli/imp is not built: not activating" >&2
  fi
fi
wait "${pids[@]}"
