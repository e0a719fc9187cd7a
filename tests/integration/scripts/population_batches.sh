#!/usr/bin/env bash
# A population method (CMA-ES, 7 candidates per generation) on generator + two 1-slot workers
# + learner versus `imp learn`: the best must be bit-identical, and each generation must leave
# in one request per worker (the dispatcher's set_generation), not a candidate or two at a time
# (what a sequential pipeline of slots + round trip would send): fewer than one request per
# two evaluations (216 for 280 before; best checks add a few), and each request answered in
# one result sample (EpisodeRequest.answer_whole): fewer samples than half the evaluations
# (302 before set_generation, 182 before answer_whole).
set -euo pipefail
# shellcheck disable=SC2034,SC2046,SC1091  # TEST_NAME/DOMAIN/EXPERIMENT* are read by common.sh
TEST_NAME=population_batches
DOMAIN=${IMP_TEST_DOMAIN:-48}
BUDGET=280
IMP_EXPERIMENT="$(cd "$(dirname "$0")/../../assets/experiments" && pwd)/tiny-config1-cmaes.json"
source "$(dirname "$0")/common.sh"
EXPERIMENT_NAME=tiny-config1-cmaes

run_two_workers_against_embedded

requests=$(sed -n 's/.*"requests_sent": *\([0-9][0-9]*\).*/\1/p' "$TMP/learner.out")
samples=$(sed -n 's/.*"result_samples": *\([0-9][0-9]*\).*/\1/p' "$TMP/learner.out")
check "the learner's summary counts its messages: $requests requests, $samples result samples for $BUDGET evaluations"
[ -n "$requests" ] && [ -n "$samples" ] || fail "no messages.requests_sent / result_samples in the learner's summary"
check "a generation leaves in one request per worker: $requests requests < $BUDGET / 2"
[ "$requests" -lt $((BUDGET / 2)) ] || fail "$requests requests for $BUDGET evaluations: generations were not sent at once"
check "a request's answers come back in one sample: $samples result samples < $BUDGET / 2"
[ "$samples" -lt $((BUDGET / 2)) ] || fail "$samples result samples for $BUDGET evaluations: a population's answers were split"
say "PASS ($requests requests, $samples result samples, $BUDGET evaluations)"
