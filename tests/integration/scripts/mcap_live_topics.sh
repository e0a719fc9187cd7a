#!/usr/bin/env bash
# The live contract in the recording: imp-physics --role live (the simulated OpenMANIPULATOR-X,
# real time) publishes imp/arm/state every control cycle and imp/arm/status; imp-logger records
# them to MCAP. Checks: @foxglove/omgidl-serialization decodes every message against the
# schemas from idl/live.idl (bounded strings and sequences); the counts per topic equal the
# logger's own; `imp log-read` prints as many arm states as the Node readers read, with the
# arm's id and its joint angles.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=mcap_live_topics
DOMAIN=${IMP_TEST_DOMAIN:-39}
source "$(dirname "$0")/common.sh"
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
NODE_DIR=$REPO_ROOT/tests/node
command -v node >/dev/null || { say "SKIP: node is not installed (deploy/setup.sh installs it)"; exit 77; }
[ -d "$NODE_DIR/node_modules/@mcap/core" ] || { say "SKIP: $NODE_DIR/node_modules missing (deploy/setup.sh runs npm ci there)"; exit 77; }
SCENE=$REPO_ROOT/deploy/scenes/openmanipulator-x.json
ARM_CONFIG=$REPO_ROOT/services/arm_bridge/bridge/config/openmanipulator-x.json

start_bg logger 60 "$LOGGER_BIN" --id logger --domain "$DOMAIN" --dir "$TMP/rec" --chunk-ms 200 --log-level info
sleep 1
start_bg live 30 "$PHYS_BIN" --role live --scene "$SCENE" --arm-config "$ARM_CONFIG" --domain "$DOMAIN" --log-level info
sleep 4
kill -TERM "$(service_pid live)"
wait "${PID_OF[live]}" || true
sleep 0.5
kill -TERM "$(service_pid logger)"
rc=0; wait "${PID_OF[logger]}" || rc=$?
[ "$rc" = 0 ] || fail "imp-logger exited $rc on SIGTERM"
rec=$(ls "$TMP"/rec/*.mcap | head -n1)

check "the Node readers decode every message, live types included"
node "$NODE_DIR/read_mcap.js" "$rec" >"$TMP/node.json" 2>&1 || { cat "$TMP/node.json" >&2; fail "the Node readers found problems"; }
line=$(grep '^imp-logger: recorded .* records per topic: ' "$TMP/logger.log") || fail "the logger printed no count"
states=$(node -e '
  const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  if (!r.complete || r.decoded !== r.messages) throw new Error("not all decoded");
  if (!r.schemas.includes("imp::msg::ArmState (omgidl)")) throw new Error("no ArmState schema");
  if (!(r.counts["imp/arm/state"] > 10) || !(r.counts["imp/arm/status"] > 0)) throw new Error("no live samples");
  const logged = Object.fromEntries(process.argv[2].replace(/.*per topic: /, "").split(", ").map((p) => {
    const i = p.lastIndexOf(" "); return [p.slice(0, i), Number(p.slice(i + 1))]; }));
  for (const [t, n] of Object.entries(logged))
    if ((r.counts[t] ?? 0) !== n) throw new Error(`${t}: logger ${n}, readers ${r.counts[t] ?? 0}`);
  console.log(r.counts["imp/arm/state"]);
' "$TMP/node.json" "$line") || fail "the recording's live topics are not what was published"

check "imp log-read prints every arm state, with the arm's id and its joint angles"
"$CLI_BIN" log-read "$rec" --topic imp/arm/state >"$TMP/states.out" 2>"$TMP/log-read.log" || fail "imp log-read failed"
got=$(grep -c ' imp/arm/state {' "$TMP/states.out" || true)
[ "$got" = "$states" ] || fail "imp log-read printed $got arm states, the Node readers $states"
grep -q '"arm_id":"omx"' "$TMP/states.out" || fail "no arm_id omx: $(head -c 300 "$TMP/states.out")"
grep -Eq '"q":\[-?[0-9][^]]*\]' "$TMP/states.out" || fail "no joint angles: $(head -c 300 "$TMP/states.out")"
say "PASS ($states arm states recorded and decoded)"
