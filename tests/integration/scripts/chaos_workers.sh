#!/usr/bin/env bash
# Faults at random while a learner runs on three 1-slot workers: every 0.2-1.0 s one worker,
# picked at random, is paused for 2.5 s (longer than the 2 s loss deadline, then resumed in
# the background, so that the faults go on meanwhile; a paused worker is not picked again),
# killed with SIGKILL and started again, or stopped with SIGTERM and started again. Its
# candidates are re-sent and answered out of order; the run must still be the embedded run:
# the same best (weights, value, evaluation) and the same committed rows of evaluations.csv.
# Once with DHC (speculation chains), once with CMA-ES (generations). The fault sequence is
# drawn from a fixed seed and printed; which candidates it hits depends on timing, which is
# the point: the assertions hold whatever the order of answers.
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN/EXPERIMENT* are read by common.sh
TEST_NAME=chaos_workers
DOMAIN=${IMP_TEST_DOMAIN:-72}
# Budgets for runs of ~4-6 s, long enough for several faults also when restarts are quick:
# CMA-ES on three workers runs ~1.6x as many episodes per second as DHC.
declare -A BUDGET_OF=([tiny-config1]=1800 [tiny-config1-cmaes]=3600)
source "$(dirname "$0")/common.sh"
ASSETS="$REPO_ROOT/tests/assets/experiments"
RANDOM=${IMP_CHAOS_SEED:-7}

faults_while_learning() {  # LEARNER: until it exits; prints what it did
  local learner=$1 n=0 w pid
  local -A resumer=()  # worker -> the background job that resumes it
  while is_running "$learner"; do
    sleep "0.$((RANDOM % 9 + 2))"
    is_running "$learner" || break
    w=w$((RANDOM % 3 + 1))
    local fault=$((RANDOM % 3))
    if [ -n "${resumer[$w]:-}" ] && kill -0 "${resumer[$w]}" 2>/dev/null; then
      continue  # still paused: a second fault on it would test nothing new
    fi
    pid=$(service_pid "$w") || continue
    n=$((n + 1))
    case $fault in
      0) say "  fault $n: $w paused 2.5 s"
         kill -STOP "$pid" 2>/dev/null || true
         (sleep 2.5; kill -CONT "$pid" 2>/dev/null || true) &
         resumer[$w]=$! ;;
      1) say "  fault $n: $w killed (SIGKILL) and started again"
         kill -KILL "$pid" 2>/dev/null || true
         start_worker "$w" 1 ;;
      2) say "  fault $n: $w stopped (SIGTERM) and started again"
         kill -TERM "$pid" 2>/dev/null || true
         sleep 0.3
         start_worker "$w" 1 ;;
    esac
  done
  for w in "${!resumer[@]}"; do wait "${resumer[$w]}" 2>/dev/null || true; done
  FAULTS=$n
}

for experiment in tiny-config1 tiny-config1-cmaes; do
  EXPERIMENT="$ASSETS/$experiment.json"
  EXPERIMENT_NAME=$experiment
  BUDGET=${BUDGET_OF[$experiment]}
  say "$experiment: embedded reference, imp learn --budget $BUDGET"
  EMB=$(run_embedded "$TMP/embedded-$experiment" --budget "$BUDGET")
  start_generator "gen-$experiment"
  for w in w1 w2 w3; do start_worker "$w" 1; done
  start_learner "learner-$experiment" "$TMP/dist-$experiment" --budget "$BUDGET"
  FAULTS=0
  faults_while_learning "learner-$experiment"
  check "$experiment: learner exits 0 after $FAULTS faults"
  [ "$FAULTS" -ge 2 ] || fail "$experiment: the run ended after $FAULTS fault(s): too short to test anything"
  wait_exit "learner-$experiment"
  DIST=$(run_dir "$TMP/dist-$experiment")
  expect_completed "$DIST" "$BUDGET" "$experiment under faults"
  expect_same_best "$DIST" "$EMB" "$experiment under faults"
  expect_same_rows "$DIST" "$EMB" "$experiment under faults"
  say "  $(resent_count "learner-$experiment") sent again, $(handover_count "learner-$experiment") handed over"
  for w in w1 w2 w3; do
    pid=$(service_pid "$w") && kill -TERM "$pid" 2>/dev/null || true
  done
done
say "PASS"
