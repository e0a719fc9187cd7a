#!/usr/bin/env bash
# imp-physics --role live --ros2 publishes sensor_msgs/JointState on rt/joint_states; a
# subscriber with the ROS 2 type name and QoS (imp-ros2-probe: a typed reader from the ROS 2
# IDL and a raw reader decoding Humble's CDR by hand) type-matches and receives the joint
# names of the arm configuration and positions equal to imp/arm/state's q, bit for bit.
# Also: without --ros2 nothing is published on rt/joint_states. Then the same for
# imp-arm-bridge --ros2 driving imp-arm-emulator's servos on a pty: the same option, the same
# code (arm_bridge::add_ros2_joint_states), the same check.
TEST_NAME=ros2_joint_states
DOMAIN=${IMP_TEST_DOMAIN:-63}
source "$(dirname "${BASH_SOURCE[0]}")/viewer_lib.sh"
[ -x "$PROBE_BIN" ] || fail "missing binary $PROBE_BIN"
require_arm_binaries

start_live --ros2
timeout 30 "$PROBE_BIN" --domain "$DOMAIN" --names joint2,joint3,joint4 --count 100 --duration 20 \
  > "$TMP/probe.out" 2> "$TMP/probe.log" || fail "the ROS 2 probe failed: $(tail -n 3 "$TMP/probe.log")"
cat "$TMP/probe.out"
grep -q "ROS 2: publishing sensor_msgs/JointState" "$TMP/live.log" || fail "the live role did not log its ROS 2 writer"

# The same probe against a live role without the option must see nothing.
kill -TERM "${PIDS[0]}"; wait "${PIDS[0]}" 2>/dev/null || true
start_live
if timeout 10 "$PROBE_BIN" --domain "$DOMAIN" --names joint2,joint3,joint4 --count 1 --duration 4 \
     > "$TMP/probe2.out" 2> "$TMP/probe2.log"; then
  fail "JointState samples arrived without --ros2"
fi
kill -TERM "${PIDS[1]}"; wait "${PIDS[1]}" 2>/dev/null || true

say "imp-arm-bridge --ros2 on imp-arm-emulator (pty)"
loaded_machine_arm_config "$TMP/bridge-config.json"
# The swinging scene: torque off, the emulated arm moves, so that equal positions mean the same
# cycle and not a resting arm.
start_arm_emulator emulator 60 --scene "$SCENE" --ids 1,2,3 --return-delay-us 0
start_bg bridge 60 "$BRIDGE_BIN" --arm-config "$TMP/bridge-config.json" --device "$EMU_PTY" --ros2 \
  --domain "$DOMAIN" --log-level info
timeout 30 "$PROBE_BIN" --domain "$DOMAIN" --names joint2,joint3,joint4 --count 100 --duration 20 \
  > "$TMP/probe3.out" 2> "$TMP/probe3.log" || fail "the ROS 2 probe failed against the bridge: $(tail -n 3 "$TMP/probe3.log")"
cat "$TMP/probe3.out"
seen=$(sed -n 's/.* \([0-9]*\) distinct).*/\1/p' "$TMP/probe3.out")
[ "${seen:-0}" -ge 20 ] || fail "the emulated arm took ${seen:-0} distinct states: not moving"
grep -q "ROS 2: publishing sensor_msgs/JointState" "$TMP/bridge.log" || fail "imp-arm-bridge did not log its ROS 2 writer"
say "PASS"
