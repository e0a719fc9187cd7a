#!/usr/bin/env bash
# Hostile samples against the hardware bridge (issue 10; docs/security.md, "The arm bridge under
# hostile samples"): imp-arm-emulator (servos on a pty) + imp-arm-bridge (live loop, not
# --worker) with allowed commanders imp-live, operator and a 63-character id, attacked by
#   phase 1 (4 s): `imp-rogue hostile-arm` alone: well-formed activations, setpoints and
#     e-stops for arm omx whose commander, operator or arm id is an allowed one followed by a
#     NUL and more, or by more characters up to 70 (raw CDR: a typed writer cannot write them;
#     a decoder that cut string<64> at the NUL read them as the allowed id), in turn with
#     decodable near misses ("rogue", "", the allowed ids with a space, upper case, cut short);
#   phase 2 (12 s): hostile-arm, `imp-rogue hostile-fields` and `imp-rogue hostile-raw` at once;
#   phase 3: a legitimate operator, `imp live --activate` (commander imp-live).
# Checks: the rogue's encoder writes the generated serializer's bytes for the allowed ids and
# the generated decoder refuses every forged payload; during phases 1-2 no emulated servo ever
# had torque on (the emulator's own state), the bridge's state and status never left inactive,
# ArmStatus counts 0 accepted and 0 stale commands, and counts the near misses as unknown
# commanders; the bridge counted rejected samples (REJECTED of `imp ps --json`), one per forged
# sample in phase 1 and more after phase 2, logged the unknown commander and the rejected samples, logged no
# e-stop and no activation; after the attack the bridge still runs and publishes its state and
# status, and the operator's command is applied: the arm goes active, torque on at the servos,
# and moves to the target; the bridge stops cleanly (exit 0) on SIGTERM.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=arm_bridge_hostile
DOMAIN=${IMP_TEST_DOMAIN:-47}
SERVICE_LIMIT=90
PHASE1_S=4
PHASE2_S=12
source "$(dirname "$0")/common.sh"
ROGUE=${IMP_ROGUE:-$IMP_BIN/tests/security/imp-rogue}
[ -x "$ROGUE" ] || fail "missing binary $ROGUE (build target imp-rogue)"
require_arm_binaries
ARM_SCENE=$REPO_ROOT/deploy/scenes/openmanipulator-x.json
# The longest id the configuration takes (63 characters): cut at 64, a 70-character forgery of
# it is 64 characters, never it; the NUL forgeries are what a cutting decoder let through.
LONG_ID=commander-with-the-longest-id-the-bridge-configuration-accepts!
[ ${#LONG_ID} = 63 ] || fail "LONG_ID has ${#LONG_ID} characters, not 63"
ALLOWED=(imp-live operator "$LONG_ID")
TARGET=0.4,-0.3,0.2
# The shipped configuration with the link-loss and Bus Watchdog margins of the other emulator
# tests on this shared, loaded machine, and the allowed commanders above.
ARM_CONFIG=$TMP/omx.json
python3 - "$REPO_ROOT/services/arm_bridge/bridge/config/openmanipulator-x.json" "$ARM_CONFIG" "${ALLOWED[@]}" <<'EOF' || fail "could not write the bridge configuration"
import json, sys
c = json.load(open(sys.argv[1]))
c["watchdog"]["lost_link_reads"] = 20
c["watchdog"]["bus_watchdog_s"] = 0.5
c["allowed_commanders"] = sys.argv[3:]
json.dump(c, open(sys.argv[2], "w"), indent=1)
EOF

# status_snapshot NAME: the arm's ArmStatus line (transient-local: the newest) as `imp live`
# prints it, into $TMP/NAME.txt; retried, since the status may follow the first states.
status_snapshot() {
  local name=$1 _
  for _ in 1 2 3 4; do
    timeout 20 "$CLI_BIN" live --domain "$DOMAIN" --arm omx --rate 1 --count 50 --duration 5 >"$TMP/$name.live" 2>>"$TMP/$name.err" || true
    grep -m1 ' omx status ' "$TMP/$name.live" >"$TMP/$name.txt" && return 0
  done
  fail "no ArmStatus of omx in 4 tries of imp live ($name): $(tail -n3 "$TMP/$name.live" "$TMP/$name.err")"
}
# counter NAME FIELD: a counter of the snapshot's status line (accepted, unknown, stale, ...).
counter() { sed -n "s/.* $2=\([0-9]*\).*/\1/p" "$TMP/$1.txt"; }
state_of() { sed -n 's/.* omx status \([a-z]*\) .*/\1/p' "$TMP/$1.txt"; }
# rejected NAME: the bridge's `rejected` in `imp ps --json` (retried), into $TMP/NAME.ps.json.
rejected() {
  local name=$1 _
  for _ in 1 2 3 4 5; do
    "$CLI_BIN" ps --domain "$DOMAIN" --json >"$TMP/$name.ps.json" 2>"$TMP/$name.ps.err" || true
    if python3 - "$TMP/$name.ps.json" <<'EOF'
import json, sys
s = {x["id"]: x for x in json.load(open(sys.argv[1]))["services"]}
b = s.get("bridge")
if b is None or b["age_s"] > 5:
    sys.exit(1)
print(b["rejected"])
EOF
    then return 0; fi
    sleep 1
  done
  fail "imp ps does not list the bridge with a fresh status: $(cat "$TMP/$name.ps.json" "$TMP/$name.ps.err")"
}
emulator_lines() { grep -c '^t=' "$TMP/emulator.log" || true; }
rogue_report() { # NAME: the rogue's JSON report (its last stdout line) into $TMP/NAME.json
  tail -n1 "$TMP/$1.out" >"$TMP/$1.json"
  grep -q '^{' "$TMP/$1.json" || fail "rogue $1 printed no report ($(tail -n3 "$TMP/$1.log"))"
}

say "imp-arm-emulator (pty) + imp-arm-bridge on domain $DOMAIN, allowed: ${ALLOWED[*]}"
start_arm_emulator emulator "$SERVICE_LIMIT" --scene "$ARM_SCENE" --ids 1,2,3 --return-delay-us 0 --print-state 0.1
start_bg bridge "$SERVICE_LIMIT" "$BRIDGE_BIN" --arm-config "$ARM_CONFIG" --device "$EMU_PTY" \
  --id bridge --domain "$DOMAIN" --log-level info
for _ in $(seq 150); do
  grep -q "until activated" "$TMP/bridge.log" && break
  is_running bridge || fail "imp-arm-bridge exited at start"
  sleep 0.1
done
grep -q "until activated" "$TMP/bridge.log" || fail "imp-arm-bridge did not configure the servos"
status_snapshot s0
[ "$(state_of s0)" = inactive ] || fail "the arm is not inactive before the attack: $(cat "$TMP/s0.txt")"
R0=$(rejected r0)
say "  before: $(cat "$TMP/s0.txt"); rejected $R0"

# A watcher of the arm's state and status for both attack phases (a line per 10 states).
start_bg watch "$SERVICE_LIMIT" "$CLI_BIN" live --domain "$DOMAIN" --arm omx --rate 10
E0=$(emulator_lines)

say "phase 1: imp-rogue hostile-arm alone for $PHASE1_S s"
start_bg arm1 30 "$ROGUE" --domain "$DOMAIN" --name rogue-arm hostile-arm --arm omx \
  $(printf -- '--allowed %s ' "${ALLOWED[@]}") --seconds "$PHASE1_S"
wait "${PID_OF[arm1]}" || fail "imp-rogue hostile-arm exited $?"
rogue_report arm1
check "the forged samples are the generated encoding but for one id, and the generated decoder refuses them"
python3 - "$TMP/arm1.json" <<'EOF' || fail "hostile-arm's samples are not what the test needs: $(cat "$TMP/arm1.json")"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["encoder_matches_generated"] is True, "its encoder differs from the generated serializer"
assert r["decoder_refuses"] is True, "the generated decoder accepts a forged id"
assert r["near_miss_decodes"] is True, "a near miss does not decode"
assert r["matched_all"] is True, "not matched with the bridge's readers"
assert r["forged_written"] >= 60 and r["near_miss_written"] >= 30, r
for k in ("command.nul_commander", "command.nul_arm", "setpoint.nul_commander", "estop.nul_operator", "command.long_commander"):
    assert r["sent"].get(k, 0) > 0, k
print("forged", r["forged_written"], "near misses", r["near_miss_written"])
EOF
status_snapshot s1
R1=$(rejected r1)
say "  after phase 1: $(cat "$TMP/s1.txt"); rejected $R1"
check "phase 1: nothing accepted, the near misses counted as unknown commanders, the forged ones as rejected samples"
[ "$(state_of s1)" = inactive ] || fail "the arm left inactive: $(cat "$TMP/s1.txt")"
[ "$(counter s1 accepted)" = 0 ] || fail "the bridge accepted a command: $(cat "$TMP/s1.txt")"
[ "$(counter s1 stale)" = 0 ] || fail "the bridge saw a stale command (a forged sequence number got in): $(cat "$TMP/s1.txt")"
[ "$(counter s1 unknown)" -ge 10 ] || fail "the near misses did not reach the bridge's commander check: $(cat "$TMP/s1.txt")"
# Each forged sample is one rejection: Fast DDS decodes a sample sent without its key twice
# (once for the key, once when taken), which once counted every forged sample two times.
FORGED1=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["forged_written"])' "$TMP/arm1.json")
for _ in 1 2 3; do  # the status that carries the last of them may be one period behind
  [ "$((R1 - R0))" -lt "$FORGED1" ] || break
  sleep 1; R1=$(rejected r1)
done
[ "$((R1 - R0))" -eq "$FORGED1" ] ||
  fail "the bridge counted $((R1 - R0)) rejected samples in phase 1 for $FORGED1 forged ones (want one each)"

say "phase 2: hostile-arm, hostile-fields and hostile-raw for $PHASE2_S s"
start_bg arm2 40 "$ROGUE" --domain "$DOMAIN" --name rogue-arm2 hostile-arm --arm omx \
  $(printf -- '--allowed %s ' "${ALLOWED[@]}") --seconds "$PHASE2_S"
start_bg fields 40 "$ROGUE" --domain "$DOMAIN" --name rogue-fields hostile-fields --seconds "$PHASE2_S"
start_bg raw 40 "$ROGUE" --domain "$DOMAIN" --name rogue-raw hostile-raw --seconds "$PHASE2_S"
for r in arm2 fields raw; do wait "${PID_OF[$r]}" || fail "imp-rogue $r exited $?"; rogue_report "$r"; done
python3 - "$TMP/arm2.json" "$TMP/fields.json" "$TMP/raw.json" <<'EOF' || fail "the rogues did not attack: $(cat "$TMP/arm2.json" "$TMP/fields.json" "$TMP/raw.json")"
import json, sys
a, f, r = (json.load(open(p)) for p in sys.argv[1:])
assert a["matched_all"] and a["forged_written"] >= 200, a
for k in ("arm_command.nonfinite_unknown_commander", "arm_setpoint.nonfinite", "arm_state.forged", "arm_estop.other_arm"):
    assert f["sent"].get(k, 0) > 0, k
assert r["writers"] == 14 and r["written"] > 0, r
print("hostile-arm", a["forged_written"], "+", a["near_miss_written"], "; fields rounds", f["rounds"], "; raw", r["written"])
EOF
E1=$(emulator_lines)

check "after the attack the bridge still runs and publishes its state, its status and its service status"
is_running bridge || fail "imp-arm-bridge is no longer running"
is_running emulator || fail "imp-arm-emulator is no longer running"
status_snapshot s2
grep -q ' omx #[0-9]* servo_pd inactive torque=off' "$TMP/s2.live" || fail "no ArmState from the bridge after the attack: $(tail -n3 "$TMP/s2.live")"
R2=$(rejected r2)
say "  after phase 2: $(cat "$TMP/s2.txt"); rejected $R2"
check "phases 1-2: no command was applied (ArmStatus: inactive, 0 accepted, 0 stale), unknown ones counted, rejected ones counted"
[ "$(state_of s2)" = inactive ] || fail "the arm left inactive: $(cat "$TMP/s2.txt")"
[ "$(counter s2 accepted)" = 0 ] || fail "the bridge accepted a command: $(cat "$TMP/s2.txt")"
[ "$(counter s2 stale)" = 0 ] || fail "the bridge saw a stale command: $(cat "$TMP/s2.txt")"
[ "$(counter s2 unknown)" -gt "$(counter s1 unknown)" ] || fail "phase 2 added no unknown commanders: $(cat "$TMP/s1.txt" "$TMP/s2.txt")"
[ "$R2" -gt "$R1" ] || fail "the bridge counted no rejected samples in phase 2 ($R1 -> $R2)"
check "phases 1-2: no emulated servo had torque on ($((E1 - E0)) emulator states, every 0.1 s)"
[ $((E1 - E0)) -ge 100 ] || fail "only $((E1 - E0)) emulator state lines during the attack"
on=$(grep '^t=' "$TMP/emulator.log" | sed -n "$((E0 + 1)),${E1}p" | grep -vc 'torque=000$' || true)
[ "$on" = 0 ] || fail "$on emulator state(s) with a servo's torque on during the attack: $(grep '^t=' "$TMP/emulator.log" | sed -n "$((E0 + 1)),${E1}p" | grep -v 'torque=000$' | head -n3)"
kill -TERM "${PID_OF[watch]}" 2>/dev/null || true
wait "${PID_OF[watch]}" 2>/dev/null || true
n_states=$(grep -c ' omx #[0-9]* servo_pd ' "$TMP/watch.out" || true)
[ "$n_states" -ge 100 ] || fail "the watcher saw only $n_states of the arm's states during the attack"
bad=$(grep -E ' omx #[0-9]* servo_pd ' "$TMP/watch.out" | grep -Ev ' (inactive|unconfigured) torque=off ' | head -n3 || true)
[ -z "$bad" ] || fail "the arm's state left inactive/torque off during the attack: $bad"
bad=$(grep ' omx status ' "$TMP/watch.out" | grep -v ' omx status inactive ' | head -n3 || true)
[ -z "$bad" ] || fail "the arm's status left inactive during the attack: $bad"
check "the bridge logged the unknown commander and the rejected samples, and no e-stop or activation"
grep -q "ignored a command from 'rogue': unknown commander" "$TMP/bridge.log" || fail "the bridge did not log the rogue as an unknown commander"
grep -q "sample(s) since start that broke the contract" "$TMP/bridge.log" || fail "the bridge did not warn about rejected samples"
! grep -Eq "e-stop (engaged|released)|-> active" "$TMP/bridge.log" || fail "the bridge logged an e-stop or an activation: $(grep -E "e-stop|-> active" "$TMP/bridge.log" | head -n3)"

say "phase 3: the operator, imp live --activate --target $TARGET"
timeout 30 "$CLI_BIN" live --domain "$DOMAIN" --arm omx --activate --kp 3 --kd 0.03 --torque-limit 0.8 \
  --target "$TARGET" --duration 5 --rate 10 >"$TMP/operator.out" 2>"$TMP/operator.err" || fail "imp live --activate failed: $(cat "$TMP/operator.err")"
status_snapshot s3
say "  after the operator: $(cat "$TMP/s3.txt")"
check "the operator's command is applied after the attack: active, torque on at the servos, at the target"
grep -q ' omx #[0-9]* servo_pd active torque=on ' "$TMP/operator.out" || fail "the arm never went active with torque on: $(tail -n3 "$TMP/operator.out")"
[ "$(counter s3 accepted)" -gt 0 ] || fail "the bridge accepted none of the operator's commands: $(cat "$TMP/s3.txt")"
[ "$(counter s3 stale)" = 0 ] || fail "the operator's commands were stale: $(cat "$TMP/s3.txt")"
grep '^t=' "$TMP/emulator.log" | sed -n "$((E1 + 1)),\$p" | grep -q 'torque=111$' || fail "no emulated servo state with torque on after the operator's activation"
last=$(grep ' omx #[0-9]* servo_pd active torque=on ' "$TMP/operator.out" | tail -n1)
python3 - "$last" "$TARGET" <<'EOF' || fail "the arm did not reach the operator's target: $last"
import re, sys
q = [float(x) for x in re.search(r" q=\[([^\]]*)\]", sys.argv[1]).group(1).split()]
t = [float(x) for x in sys.argv[2].split(",")]
err = max(abs(a - b) for a, b in zip(q, t))
print("  last active state q", q, "target", t, "max error %.3f rad" % err)
sys.exit(0 if err < 0.2 else 1)  # kp 3 without gravity compensation: ~0.11 rad (docs/arm-bridge.md)
EOF
check "the bridge stops cleanly on SIGTERM"
kill -TERM "$(service_pid bridge)"
rc=0; wait "${PID_OF[bridge]}" || rc=$?
[ "$rc" = 0 ] || fail "imp-arm-bridge exited $rc on SIGTERM"
say "PASS"
