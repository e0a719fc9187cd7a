#!/usr/bin/env bash
# A queue deeper than the deadline on a hardware worker: two learners, each CMA-ES with a
# population of 8 (budget 8: one generation each), share one imp-arm-bridge --worker driving
# imp-arm-emulator's servos on a pty. A hardware episode takes 1.1-1.4 s in real time (homing,
# settling, 0.75 s of episode), so the 16 candidates queue for ~20 s, far past a candidate's
# deadline of 3 s + 2 episode times + the measured wait behind those queued ahead of it (the
# other learner's too, as the worker's status counts them). Both learners must complete without
# sending anything twice: past its deadline a candidate stays where it is while the worker's
# status shows it working through its queue (docs/services.md, episode protocol rule 4), and at
# least one learner must have kept candidates that way (else the queue was not deep enough to
# test the rule). Sent twice, a candidate would only lengthen the one queue there is.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN/EXPERIMENT are read by common.sh
TEST_NAME=hardware_queue
DOMAIN=${IMP_TEST_DOMAIN:-57}
LEARNER_LIMIT=70
SERVICE_LIMIT=80
source "$(dirname "$0")/common.sh"
require_arm_binaries
ARM_SCENE=$REPO_ROOT/deploy/scenes/openmanipulator-x.json
# The shipped experiment for the arm, with CMA-ES of population 8 instead of DHC.
EXPERIMENT=$TMP/real-arm-cmaes8.json
# shellcheck disable=SC2034  # read by common.sh (run_dir)
EXPERIMENT_NAME=real-arm-cmaes8
sed -e 's/"name": "real-arm-short"/"name": "real-arm-cmaes8"/' \
  -e 's/"optimizer": { "algorithm": "dhc" }/"optimizer": { "algorithm": "cmaes", "parameters": { "population": 8 } }/' \
  "$REPO_ROOT/deploy/experiments/real-arm-short.json" >"$EXPERIMENT"
grep -q '"population": 8' "$EXPERIMENT" || fail "could not adapt deploy/experiments/real-arm-short.json"
ARM_CONFIG=$TMP/openmanipulator-x.json
loaded_machine_arm_config "$ARM_CONFIG"

say "imp-arm-emulator (pty) + imp-arm-bridge --worker + imp-generator + 2 learners on domain $DOMAIN"
start_arm_emulator emulator "$SERVICE_LIMIT" --scene "$ARM_SCENE" --ids 1,2,3 --return-delay-us 0
start_bg bridge "$SERVICE_LIMIT" "$BRIDGE_BIN" --arm-config "$ARM_CONFIG" --device "$EMU_PTY" \
  --worker --scene "$ARM_SCENE" --id hw1 --domain "$DOMAIN" --log-level info
start_generator gen
start_learner la "$TMP/a" --budget 8
start_learner lb "$TMP/b" --budget 8
check "both learners exit 0"
wait_exit la
wait_exit lb
kept=0
for l in a b; do
  RUN=$(run_dir "$TMP/$l")
  [ -n "$RUN" ] || fail "learner l$l created no run directory"
  expect_completed "$RUN" 8 "learner l$l"
  resent=$(resent_count "l$l")
  check "learner l$l sent nothing twice: ${resent:-?} sent again"
  [ "${resent:-x}" = 0 ] || fail "learner l$l sent $resent candidate(s) again ($(grep -c 'sent again' "$TMP/l$l.log" || true) log lines)"
  kept=$((kept + $(grep -c 'past the deadline kept on hw1' "$TMP/l$l.log" || true)))
done
check "candidates past their deadline were kept on hw1 for its progress: $kept log line(s)"
[ "$kept" -ge 1 ] || fail "no candidate was kept past its deadline: the queue never got deeper than the deadline, so the rule was not tested"
EPISODES=$(grep -c "status 0, value" "$TMP/bridge.log" || true)
check "the hardware worker ran the 16 episodes, none twice: $EPISODES"
[ "$EPISODES" -eq 16 ] || fail "imp-arm-bridge ran $EPISODES episodes, expected 16"
say "PASS (16 hardware episodes for 2 learners, nothing sent twice, $kept keep(s) for progress)"
