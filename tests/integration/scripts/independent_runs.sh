#!/usr/bin/env bash
# Three independent DHC runs in one learner (optimizer parameter independent_runs: 3) on two
# workers, against the embedded run of the same experiment: the runs' commits come back in
# whatever order two workers answer, and are reported in one fixed interleaving, so the best
# and every committed row of evaluations.csv must be the embedded run's; also after the
# learner is killed mid-run and resumed.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=independent_runs
DOMAIN=${IMP_TEST_DOMAIN:-19}
BUDGET=600
IMP_EXPERIMENT=${IMP_EXPERIMENT:-$(cd "$(dirname "$0")/../../assets/experiments" && pwd)/tiny-config1-3runs.json}
source "$(dirname "$0")/common.sh"
EXPERIMENT_NAME=tiny-config1-3runs

check "imp-learner refuses a bad independent_runs at once (exit 2, naming it), before any DDS"
python3 -c 'import json,sys; e=json.load(open(sys.argv[1])); e["optimizer"]["parameters"]["independent_runs"]=0; e["scene"]=sys.argv[2]+"/deploy/scenes/paper-config1.json"; e["trajectory"]=sys.argv[2]+"/deploy/trajectories/paper-config1.json"; json.dump(e,open(sys.argv[3],"w"))' \
  "$EXPERIMENT" "$REPO_ROOT" "$TMP/bad-runs.json"
rc=0
timeout -k 2 20 "$LEARNER_BIN" "$TMP/bad-runs.json" --domain "$DOMAIN" --out "$TMP/bad" 2>"$TMP/bad.err" || rc=$?
[ "$rc" = 2 ] || fail "imp-learner exited $rc on independent_runs 0 (wanted 2): $(head -c 300 "$TMP/bad.err")"
grep -q "independent_runs" "$TMP/bad.err" || fail "imp-learner's error does not name independent_runs: $(head -c 300 "$TMP/bad.err")"
say "  ok: $(head -c 160 "$TMP/bad.err")"

say "embedded reference: imp learn --budget $BUDGET (3 runs of 200)"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "distributed on DDS domain $DOMAIN: generator + 2 workers + learner --budget $BUDGET"
start_generator gen
start_worker w1 1
start_worker w2 1
start_learner learner "$TMP/dist" --budget "$BUDGET"
expect_run_matches_embedded learner "$TMP/dist" "distributed"
ROWS=$(data_rows "$DIST/evaluations.csv")

# Killed mid-run and resumed: a checkpoint can fall while some run is ahead of its turn (its
# commits held); the resumed learner asks those again and numbers them at their turn.
say "distributed again, the learner killed (SIGKILL) at >= 200 rows and resumed (--resume)"
start_learner learner2 "$TMP/dist2" --budget "$BUDGET" --checkpoint-interval 0.1
WAIT_ROWS_LEARNER=learner2 wait_rows "$TMP/dist2" 200 60
DIST2=$(run_dir "$TMP/dist2")
kill -KILL "$(service_pid learner2)"
wait "${PID_OF[learner2]}" 2>/dev/null || true
held=$(python3 -c 'import json,sys; print(sum(len(r["held"]) for r in json.load(open(sys.argv[1]))["optimizer"]["runs"]))' \
  "$DIST2/checkpoint.json" 2>/dev/null || echo "?")
say "  killed at $(data_rows "$DIST2/evaluations.csv") rows; the last checkpoint held $held commit(s) ahead of their turn"
start_bg learner2r "$LEARNER_LIMIT" "$LEARNER_BIN" --resume "$DIST2" --id learner2 --domain "$DOMAIN" \
  --log-level info
expect_run_matches_embedded learner2r "$TMP/dist2" "killed and resumed"
say "PASS ($(resent_count learner) sent again, $ROWS rows in evaluations.csv)"
