#!/usr/bin/env bash
# shellcheck disable=SC2034,SC1091  # TEST_NAME, DOMAIN, EXPERIMENT*, EMB are read by common.sh
# Long episodes in deep queues: CMA-ES with a population of 96 on generator + two 1-slot
# workers, on the paper's scene with 80 times its steps (~140 ms episodes here), one
# generation: each worker's share of 48 takes several seconds, longer than the learner's 3 s
# --deadline. The run must match `imp learn`, send nothing twice (a candidate waiting its turn
# at a worker that finishes episodes is a queue, not a loss), and check far fewer bests than
# candidates (a result behind a better one under check waits for that check). Before: with
# 50 times the steps, 147 of 288 candidates were sent twice and 97 bests checked.
set -euo pipefail
TEST_NAME=long_episodes
DOMAIN=${IMP_TEST_DOMAIN:-52}
BUDGET=96
REPO=$(cd "$(dirname "$0")/../../.." && pwd)
# common.sh wants an experiment that exists; the one used is written below, into $TMP.
IMP_EXPERIMENT=$REPO/tests/assets/experiments/tiny-config1-cmaes.json
source "$(dirname "$0")/common.sh"
EXPERIMENT_NAME=long-config1-cmaes-96

say "a scene of 80 times the paper's steps, an experiment of population $BUDGET"
python3 - "$REPO" "$TMP" <<'EOF'
import json, sys
repo, tmp = sys.argv[1], sys.argv[2]
scene = json.load(open(f"{repo}/deploy/scenes/paper-config1.json"))
scene["name"] = "paper-config1-long"
scene["timing"]["steps"] *= 80
json.dump(scene, open(f"{tmp}/long-scene.json", "w"))
experiment = json.load(open(f"{repo}/tests/assets/experiments/tiny-config1-cmaes.json"))
experiment.update(name="long-config1-cmaes-96", scene=f"{tmp}/long-scene.json",
                  trajectory=f"{repo}/deploy/trajectories/paper-config1.json", budget=96)
experiment["optimizer"]["parameters"] = {"population": 96}
json.dump(experiment, open(f"{tmp}/long-experiment.json", "w"))
EOF
EXPERIMENT=$TMP/long-experiment.json

run_two_workers_against_embedded

resent=$(resent_count learner)
check "nothing sent twice: $resent candidate(s) sent again (lost or past the deadline)"
[ "$resent" = 0 ] || fail "$resent candidate(s) sent again: a queue was taken for a loss"
checks=$(python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['best_checks']['episodes'])" \
  "$TMP/learner.out" 2>/dev/null || echo "")
[ -n "$checks" ] || fail "no best_checks.episodes in the learner's summary ($TMP/learner.out)"
check "few best checks: $checks for $BUDGET candidates (< 12)"
[ "$checks" -lt 12 ] || fail "$checks best checks for $BUDGET candidates: results behind a better one under check were checked too"
say "PASS (nothing sent twice, $checks best checks)"
