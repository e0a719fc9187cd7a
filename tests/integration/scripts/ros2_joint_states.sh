#!/usr/bin/env bash
# imp-physics --role live --ros2 publishes sensor_msgs/JointState on rt/joint_states; a
# subscriber with the ROS 2 type name and QoS (imp-ros2-probe: a typed reader from the ROS 2
# IDL and a raw reader decoding Humble's CDR by hand) type-matches and receives the joint
# names of the arm configuration and positions equal to imp/arm/state's q, bit for bit.
# Also: without --ros2 nothing is published on rt/joint_states.
TEST_NAME=ros2_joint_states
DOMAIN=${IMP_TEST_DOMAIN:-63}
source "$(dirname "${BASH_SOURCE[0]}")/viewer_lib.sh"
[ -x "$PROBE_BIN" ] || fail "missing binary $PROBE_BIN"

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
say "PASS"
