#!/usr/bin/env bash
# A short learning run (imp-generator, imp-physics, imp-learner on loopback) recorded by
# imp-logger as MCAP, then read by third-party readers: Node's @mcap/core reads every message
# (through the summary's indexes and record by record) and @foxglove/omgidl-serialization
# decodes each against the IDL schema in the file. Checks: counts per topic equal what the
# logger says it recorded and the file's statistics; every committed row of the run's
# evaluations.csv has its value in a recorded EpisodeResult; `imp log-read` prints the same
# number of results; `imp replay` of the file on another domain is recorded again with every
# result (domain DOMAIN+2).
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=mcap_third_party_readers
DOMAIN=${IMP_TEST_DOMAIN:-31}
BUDGET=${MCAP_TEST_BUDGET:-60}  # a longer run for the benchmark: MCAP_TEST_BUDGET=400 IMP_TEST_KEEP=1
source "$(dirname "$0")/common.sh"
LOGGER_BIN=$IMP_BIN/services/logger/imp-logger
NODE_DIR=$REPO_ROOT/tests/node
command -v node >/dev/null || { say "SKIP: node is not installed (deploy/setup.sh installs it)"; exit 77; }
[ -d "$NODE_DIR/node_modules/@mcap/core" ] || { say "SKIP: $NODE_DIR/node_modules missing (deploy/setup.sh runs npm ci there)"; exit 77; }

start_bg logger "$SERVICE_LIMIT" "$LOGGER_BIN" --id logger --domain "$DOMAIN" --dir "$TMP/rec" --chunk-ms 200 --log-level info
start_generator gen
start_worker w1 2
sleep 1
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "learner exits 0"
wait_exit learner
sleep 1
kill -TERM "$(service_pid logger)"
rc=0; wait "${PID_OF[logger]}" || rc=$?
[ "$rc" = 0 ] || fail "imp-logger exited $rc on SIGTERM"
rec=$(ls "$TMP"/rec/*.mcap | head -n1)
[ -n "$rec" ] || fail "no .mcap recording in $TMP/rec"
run=$(run_dir "$TMP/dist")
[ -f "$run/evaluations.csv" ] || fail "no evaluations.csv in $TMP/dist"

check "@mcap/core reads every message, @foxglove/omgidl-serialization decodes each, values match evaluations.csv"
node "$NODE_DIR/read_mcap.js" "$rec" --evaluations "$run/evaluations.csv" >"$TMP/node.json" 2>"$TMP/node.log" \
  || { cat "$TMP/node.json" >&2; fail "the Node readers found problems (failures above)"; }
node -e '
  const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  if (!r.complete) throw new Error("file not complete");
  if (r.decoded !== r.messages) throw new Error(`decoded ${r.decoded} of ${r.messages}`);
  for (const t of ["imp/log", "imp/service/status", "imp/scene", "imp/policy", "imp/trajectory", "imp/episode/request", "imp/episode/result", "imp/learner/progress"])
    if (!(r.counts[t] > 0)) throw new Error(`no messages on ${t}`);
  console.log(`${r.messages} messages in ${r.chunks} chunks, ${r.evaluations_checked} evaluations checked`);
' "$TMP/node.json" || fail "the readers' summary is not what a whole run records"

check "the counts per topic equal the logger's own count"
line=$(grep '^imp-logger: recorded .* records per topic: ' "$TMP/logger.log") || fail "the logger printed no count"
node -e '
  const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  const logged = Object.fromEntries(process.argv[2].replace(/.*per topic: /, "").split(", ").map((p) => {
    const i = p.lastIndexOf(" "); return [p.slice(0, i), Number(p.slice(i + 1))]; }));
  for (const [t, n] of Object.entries(logged)) {
    const got = r.counts[t] ?? 0;
    if (got !== n) throw new Error(`${t}: logger ${n}, readers ${got}`);
  }
' "$TMP/node.json" "$line" || fail "per-topic counts differ"

check "imp log-read decodes the same file"
"$CLI_BIN" log-read "$rec" >"$TMP/log-read.out" 2>"$TMP/log-read.log" || fail "imp log-read failed"
[ ! -s "$TMP/log-read.log" ] || fail "imp log-read warned: $(head -3 "$TMP/log-read.log")"
want=$(node -e 'console.log(JSON.parse(require("fs").readFileSync(process.argv[1])).counts["imp/episode/result"])' "$TMP/node.json")
got=$(grep -c ' imp/episode/result {' "$TMP/log-read.out" || true)
[ "$got" = "$want" ] || fail "imp log-read printed $got results, the readers $want"

check "imp replay republishes every result: a second logger on another domain records them all"
REPLAY_DOMAIN=$((DOMAIN + 2))
start_bg logger2 60 "$LOGGER_BIN" --id logger2 --domain "$REPLAY_DOMAIN" --dir "$TMP/rec2" --log-level info
timeout 60 "$CLI_BIN" replay "$rec" --domain "$REPLAY_DOMAIN" --speed 0 --discovery-wait 2 \
  >"$TMP/replay.out" 2>"$TMP/replay.log" || fail "imp replay failed: $(tail -3 "$TMP/replay.log")"
sleep 1
kill -TERM "$(service_pid logger2)"
rc=0; wait "${PID_OF[logger2]}" || rc=$?
[ "$rc" = 0 ] || fail "the second imp-logger exited $rc"
again=$("$CLI_BIN" log-read "$(ls "$TMP"/rec2/*.mcap | head -n1)" --topic imp/episode/result | grep -c ' imp/episode/result {' || true)
[ "$again" = "$want" ] || fail "replayed $want results, the second logger recorded $again"
say "PASS ($want results, $(wc -l <"$TMP/log-read.out") lines from imp log-read, $again results replayed)"
