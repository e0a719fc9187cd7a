#!/usr/bin/env bash
# Hostile samples on every topic to every service (issue 10 item 1; docs/security.md): a stack
# of imp-generator, imp-physics (worker w1), imp-logger, imp-physics --role live (the simulated
# arm) and imp-learner learns while two rogues (tests/security/rogue_hostile.cpp) attack it,
# five rounds a second, from before the learner starts until it has finished:
#   hostile-fields: typed samples on every topic of idl/imp.idl and idl/live.idl with keys and
#     ids over their bounds (and over the 255 of the generated key code), too many candidates,
#     weights, results and request writers, documents over 1 MiB, numbers out of double range,
#     200000 levels of nesting, non-finite trajectories and weights, steps out of range, a
#     request under the real learner's id with the largest incarnation, forged results, terminal
#     control characters, non-finite arm commands from a commander nobody allowed, a forged
#     arm state, and a fake worker announcing 100000 slots stamped INT64_MAX that never
#     confirms the handshake (--fake-worker: it used to hold every new best's check for 3 s,
#     about 100x slower learning; now one check waits for it, docs/security.md);
#   hostile-raw: payloads no encoder writes (truncated, a 4 GB string, counts of 2^31, random
#     bytes, over 1 MiB) under every topic's type name.
# Checks: the learner completes with the embedded run's best (weights and value bit-identical);
# every service is still running afterwards and still announces its status (`imp ps --json`);
# the worker, the generator and the logger count rejected samples in their status (the REJECTED
# of imp ps) and say so in a rate-limited warning; the logger still records the real learner's
# log records after the attack; the rogues' samples were written (the attack was tried).
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=hostile_fields
DOMAIN=${IMP_TEST_DOMAIN:-193}
BUDGET=300
ROGUE_S=100  # an upper bound: they are stopped (SIGTERM) once the learner has finished
source "$(dirname "$0")/common.sh"
ROGUE=${IMP_ROGUE:-$IMP_BIN/tests/security/imp-rogue}
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
[ -x "$ROGUE" ] || fail "missing $ROGUE (build target imp-rogue)"
[ -x "$LOGGER_BIN" ] || fail "missing $LOGGER_BIN (build target imp-logger)"
SCENE=$REPO_ROOT/deploy/scenes/openmanipulator-x.json
ARM_CONFIG=$REPO_ROOT/services/arm_bridge/bridge/config/openmanipulator-x.json

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "stack on domain $DOMAIN: generator, worker w1, logger, live role; rogues; then the learner"
start_generator gen
start_worker w1 1
start_bg logger "$SERVICE_LIMIT" "$LOGGER_BIN" --id logger --domain "$DOMAIN" --dir "$TMP/rec" --chunk-ms 200 --log-level info
start_bg live "$SERVICE_LIMIT" "$PHYS_BIN" --role live --id live --scene "$SCENE" --arm-config "$ARM_CONFIG" --domain "$DOMAIN" --log-level info
sleep 2
start_bg fields $((ROGUE_S + 20)) "$ROGUE" --domain "$DOMAIN" --name rogue-fields hostile-fields --fake-worker --seconds "$ROGUE_S"
start_bg raw $((ROGUE_S + 20)) "$ROGUE" --domain "$DOMAIN" --name rogue-raw hostile-raw --seconds "$ROGUE_S"
sleep 3
start_learner learner "$TMP/dist" --budget "$BUDGET"

check "learner exits 0 with the embedded run's best, under attack"
wait_exit learner
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "under attack"
expect_same_best "$DIST" "$EMB" "under attack"

# While the rogues still run: every service announces its status, with its rejected count.
check "every service still runs and announces its status (imp ps --json), with rejected counts"
for s in gen w1 logger live; do is_running "$s" || fail "$s is no longer running"; done
ps_ok=0
for _ in 1 2 3 4 5; do
  "$CLI_BIN" ps --domain "$DOMAIN" --json >"$TMP/ps.json" 2>"$TMP/ps.err" || true
  if python3 - "$TMP/ps.json" <<'EOF'
import json, sys
services = {s["id"]: s for s in json.load(open(sys.argv[1]))["services"]}
missing = [i for i in ("gen", "w1", "logger", "live") if i not in services]
stale = [i for i in ("gen", "w1", "logger", "live") if i in services and services[i]["age_s"] > 5]
unrejected = [i for i in ("gen", "w1", "logger") if i in services and not services[i].get("rejected", 0) > 0]
if missing or stale or unrejected:
    print("missing", missing, "stale", stale, "no rejected count", unrejected, file=sys.stderr)
    sys.exit(1)
print(" ".join(f"{i}:{services[i]['rejected']}" for i in ("gen", "w1", "logger", "live")))
EOF
  then ps_ok=1; break; fi
  sleep 1
done
[ "$ps_ok" = 1 ] || fail "imp ps does not show every service with its rejected count: $(cat "$TMP/ps.json" "$TMP/ps.err")"
"$CLI_BIN" ps --domain "$DOMAIN" >"$TMP/ps.txt" 2>/dev/null || true
grep -q REJECTED "$TMP/ps.txt" || fail "imp ps has no REJECTED column: $(cat "$TMP/ps.txt")"
say "  rejected: $(python3 -c 'import json,sys; print(", ".join("%s %d" % (s["id"], s["rejected"]) for s in json.load(open(sys.argv[1]))["services"]))' "$TMP/ps.json")"

for r in fields raw; do kill -TERM "${PID_OF[$r]}" 2>/dev/null || true; done
for r in fields raw; do
  wait "${PID_OF[$r]}" 2>/dev/null || true
  tail -n1 "$TMP/$r.out" >"$TMP/$r.json"
  grep -q '^{' "$TMP/$r.json" || fail "rogue $r printed no report ($(tail -n3 "$TMP/$r.log"))"
done
check "the attack was tried: both rogues wrote, the typed one aimed at the worker and the learner"
python3 - "$TMP/fields.json" "$TMP/raw.json" <<'EOF' || fail "the rogues did not attack: $(cat "$TMP/fields.json" "$TMP/raw.json")"
import json, sys
f = json.load(open(sys.argv[1])); r = json.load(open(sys.argv[2]))
assert f["copied_a_request"], "the typed rogue saw no real request"
assert "w1" in f["workers_seen"] and "learner" in f["learners_seen"], f
for k in ("request.long_learner", "request.spoofed_incarnation", "result.forged", "scene.1e999",
          "status.long_key", "log.long_message", "arm_command.nonfinite_unknown_commander"):
    assert f["sent"].get(k, 0) > 0, k
assert r["writers"] == 14 and r["written"] > 0, r
print("typed rounds", f["rounds"], "raw samples", r["written"])
EOF
say "  fields: rounds $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["rounds"])' "$TMP/fields.json"), raw: $(cat "$TMP/raw.json")"

check "the services warned about the rejected samples (rate-limited: at most one line per 10 s)"
for s in gen w1 logger; do
  n=$(grep -c "sample(s) since start that broke the contract" "$TMP/$s.log" || true)
  [ "$n" -ge 1 ] || fail "$s did not warn about rejected samples"
  [ "$n" -le 15 ] || fail "$s warned $n times: not rate-limited"
done

check "after the attack every service still runs; the logger recorded the learner's last records"
sleep 1
for s in gen w1 logger live; do is_running "$s" || fail "$s is no longer running after the attack"; done
kill -TERM "$(service_pid logger)"
rc=0; wait "${PID_OF[logger]}" || rc=$?
[ "$rc" = 0 ] || fail "imp-logger exited $rc on SIGTERM"
rec=$(ls "$TMP"/rec/*.mcap | head -n1)
"$CLI_BIN" log-read "$rec" --topic imp/log >"$TMP/logs.txt" 2>"$TMP/logread.err" || fail "imp log-read failed: $(cat "$TMP/logread.err")"
grep -q "learner stopped" "$TMP/logs.txt" || fail "the recording lacks the learner's last record ('learner stopped')"
say "  recorded $(grep -c 'learner' "$TMP/logs.txt") line(s) naming the learner"
say "PASS"
