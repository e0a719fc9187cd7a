#!/usr/bin/env bash
# deploy/main-job.sh --runs 2 --parallel on services of this host (its own --out, --domain, no
# setup): both runs learn at once on the same two workers (their windows from first request to
# end overlap), each run's best equals the embedded run with its seed (the experiment's seed
# and the next), the job reports them in the order of their seeds, and it stops its services.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=main_job_parallel
DOMAIN=${IMP_TEST_DOMAIN:-18}
source "$(dirname "$0")/common.sh"

seed0=$(sed -n 's/^ *"seed": *\([0-9][0-9]*\).*/\1/p' "$EXPERIMENT" | head -n1)
budget=$(sed -n 's/^ *"budget": *\([0-9][0-9]*\).*/\1/p' "$EXPERIMENT" | head -n1)
[ -n "$seed0" ] && [ -n "$budget" ] || fail "$EXPERIMENT: no plain \"seed\" or \"budget\" field"
declare -A EMB=()
for seed in "$seed0" $((seed0 + 1)); do
  say "embedded reference: imp learn --seed $seed"
  EMB[$seed]=$(run_embedded "$TMP/embedded-$seed" --seed "$seed")
done

say "deploy/main-job.sh --runs 2 --parallel --sims 2 on domain $DOMAIN"
out="$TMP/runs"
rc=0
IMP_BUILD_DIR=$IMP_BIN timeout -k 10 150 "$REPO_ROOT/deploy/main-job.sh" --no-setup \
  --experiment "$EXPERIMENT" --runs 2 --parallel --sims 2 --domain "$DOMAIN" --out "$out" \
  >"$TMP/job.out" 2>"$TMP/job.log" || rc=$?
check "main-job.sh exits 0"
[ "$rc" = 0 ] || { tail -n 30 "$TMP/job.log" >&2; fail "main-job.sh exited with status $rc"; }

check "it reports run 1 with seed $seed0 and run 2 with seed $((seed0 + 1)), each with its own run directory"
r1=$(sed -n "s|^main-job.sh: run 1 of 2 (seed $seed0): ||p" "$TMP/job.log")
r2=$(sed -n "s|^main-job.sh: run 2 of 2 (seed $((seed0 + 1))): ||p" "$TMP/job.log")
[ -n "$r1" ] && [ -n "$r2" ] && [ "$r1" != "$r2" ] || fail "no 'run K of 2 (seed S): DIR' lines for both seeds in the job's output"
expect_completed "$r1" "$budget" "run 1"
expect_completed "$r2" "$budget" "run 2"
expect_same_best "$r1" "${EMB[$seed0]}" "run 1 (seed $seed0)"
expect_same_best "$r2" "${EMB[$((seed0 + 1))]}" "run 2 (seed $((seed0 + 1)))"

check "the two learners ran at once (each one's window from first request to end overlaps the other's)"
window() {  # the learner's [first request, end] on the wall clock, from its summary in its log
  local log=$out/stack/logs/$(hostname).learner-$1.log
  [ -f "$log" ] || fail "no log $log"
  echo "$(grep -o '"first_request_unix_s": *[0-9.]*' "$log" | tail -n1 | grep -o '[0-9.]*$')" \
       "$(grep -o '"ended_unix_s": *[0-9.]*' "$log" | tail -n1 | grep -o '[0-9.]*$')"
}
read -r a0 a1 < <(window 1)
read -r b0 b1 < <(window 2)
[ -n "$a1" ] && [ -n "$b1" ] || fail "a learner's summary has no first_request_unix_s / ended_unix_s"
awk -v a0="$a0" -v a1="$a1" -v b0="$b0" -v b1="$b1" 'BEGIN { exit !(a0 < b1 && b0 < a1) }' ||
  fail "the runs did not overlap: learner 1 [$a0, $a1], learner 2 [$b0, $b1]"

check "the job stopped the services it started (no imp-physics left on domain $DOMAIN)"
if pgrep -f "imp-physics .*--domain $DOMAIN( |$)" >/dev/null; then
  fail "imp-physics still running on domain $DOMAIN after the job: $(pgrep -af "imp-physics .*--domain $DOMAIN( |$)")"
fi
say "PASS (learner 1 [$a0, $a1], learner 2 [$b0, $b1])"
