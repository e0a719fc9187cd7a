#!/usr/bin/env bash
# Three independent DHC runs in one learner (optimizer parameter independent_runs: 3) on two
# workers, against the embedded run of the same experiment: the runs' commits come back in
# whatever order two workers answer, and are reported in one fixed interleaving, so the best
# and every committed row of evaluations.csv must be the embedded run's.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=independent_runs
DOMAIN=${IMP_TEST_DOMAIN:-19}
BUDGET=600
IMP_EXPERIMENT=${IMP_EXPERIMENT:-$(cd "$(dirname "$0")/../../assets/experiments" && pwd)/tiny-config1-3runs.json}
source "$(dirname "$0")/common.sh"
EXPERIMENT_NAME=tiny-config1-3runs

say "embedded reference: imp learn --budget $BUDGET (3 runs of 200)"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "distributed on DDS domain $DOMAIN: generator + 2 workers + learner --budget $BUDGET"
start_generator gen
start_worker w1 1
start_worker w2 1
start_learner learner "$TMP/dist" --budget "$BUDGET"
check "learner exits 0"
wait_exit learner
DIST=$(run_dir "$TMP/dist")
[ -n "$DIST" ] || fail "learner created no run directory under $TMP/dist"
expect_completed "$DIST" "$BUDGET" "distributed"
expect_same_best "$DIST" "$EMB" "distributed"
expect_same_rows "$DIST" "$EMB" "distributed"
say "PASS ($(resent_count learner) sent again, $(data_rows "$DIST/evaluations.csv") rows in evaluations.csv)"
