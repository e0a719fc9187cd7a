#!/usr/bin/env bash
# Benchmark (not a test): a learning run next to a request flood (issue 10 item 1, target
# <= 1.5x; docs/security.md, "Floods"). Two runs of the same experiment, one after the other,
# each on a domain of its own, loopback only: imp-generator + one imp-physics worker (--slots, default 1) +
# imp-learner
#   1. alone;
#   2. while a rogue participant (tests/security/rogue.cpp flood-requests) sends RATE episode
#      requests/s to the worker, copies of the learner's own first request (real scene, policy,
#      trajectory and weights: each costs a real episode), under K spoofed learner ids.
# Prints both wall times, the ratio, what the rogue managed (requests written, rate achieved)
# and the worker's counts (episodes completed, queue refusals). FLOOD_TO=ID addresses the flood
# to another worker id (a control: the same traffic, which the worker reads and ignores);
# FLOOD_KEEP=1 keeps the logs.
#   tests/bench/flood_fairness.sh [--budget N] [--rate R] [--learner-ids K] [--experiment FILE]
#                                 [--slots N] [--bin BUILD_DIR] [--domain D]   (uses D and D+1)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
budget=600 rate=10000 ids=50 experiment="$here/deploy/experiments/config1-kp.json"
bin="$here/build" domain=194 slots=1
while [ $# -gt 0 ]; do
  case "$1" in
    --budget) budget=${2:?}; shift ;;
    --rate) rate=${2:?}; shift ;;
    --learner-ids) ids=${2:?}; shift ;;
    --experiment) experiment=${2:?}; shift ;;
    --bin) bin=${2:?}; shift ;;
    --domain) domain=${2:?}; shift ;;
    --slots) slots=${2:?}; shift ;;
    -h|--help) sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "flood_fairness.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
case $budget$rate$ids$domain$slots in *[!0-9]*) echo "flood_fairness.sh: --budget, --rate, --learner-ids, --slots and --domain are integers" >&2; exit 2 ;; esac
[ "$domain" -le 231 ] || { echo "flood_fairness.sh: --domain at most 231 (it uses D and D+1)" >&2; exit 2; }
[ -f "$experiment" ] || { echo "flood_fairness.sh: no experiment file $experiment" >&2; exit 2; }
for b in services/learner/imp-learner services/physics/imp-physics services/generator/imp-generator \
         tests/security/imp-rogue; do
  [ -x "$bin/$b" ] || { echo "flood_fairness.sh: $bin/$b missing (build it)" >&2; exit 2; }
done
tmp=$(mktemp -d)
pids=()
stop_all() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; pids=(); }
cleanup() { stop_all; if [ -n "${FLOOD_KEEP:-}" ]; then echo "kept $tmp" >&2; else rm -rf "$tmp"; fi; }
trap cleanup EXIT
now() { date +%s.%N; }

# run TAG DOMAIN FLOOD(0/1): the learner's wall time in s goes to $tmp/TAG.time. Not run in a
# subshell, so that the EXIT trap knows every process it started.
run() {
  local tag=$1 d=$2 flood=$3
  timeout -k 5 600 "$bin/services/generator/imp-generator" --id gen --domain "$d" --log-level warn 2>"$tmp/$tag-gen.log" & pids+=($!)
  timeout -k 5 600 "$bin/services/physics/imp-physics" --id w1 --slots "$slots" --domain "$d" --log-level info 2>"$tmp/$tag-w1.log" & pids+=($!)
  if [ "$flood" = 1 ]; then
    timeout -k 5 620 "$bin/tests/security/imp-rogue" --domain "$d" --name flooder flood-requests \
      --rate "$rate" --learner-ids "$ids" --to "${FLOOD_TO:-w1}" --seconds 600 >"$tmp/$tag-rogue.out" 2>"$tmp/$tag-rogue.log" & pids+=($!)
  fi
  sleep 2
  local t0 rc=0
  t0=$(now)
  timeout -k 5 600 "$bin/services/learner/imp-learner" "$experiment" --id learner --budget "$budget" \
    --domain "$d" --out "$tmp/$tag" --log-level warn >"$tmp/$tag.json" 2>"$tmp/$tag.log" || rc=$?
  awk -v a="$t0" -v b="$(now)" 'BEGIN { printf "%.2f\n", b - a }' >"$tmp/$tag.time"
  stop_all
  [ "$rc" = 0 ] || { echo "flood_fairness.sh: the $tag learner exited $rc: $(tail -n3 "$tmp/$tag.log")" >&2; exit 1; }
}
best() { grep -m1 '"value"' "$1"/*/best.json | sed 's/.*: *//; s/,$//'; }
# The learner's time from its first request on (its summary: committed episodes / the rate
# after the first request): the wall time without the start-up's discovery settling, which
# varies by 0.5 s or more from run to run.
after_first() {
  python3 -c 'import json, sys
j = json.load(open(sys.argv[1])); r = j.get("evaluations_per_s_after_first_request", 0)
print("%.2f" % (j["evaluations_per_s_last_process"] * j["elapsed_s"] / r) if r else "-")' "$1"
}

echo "flood_fairness: $(basename "$experiment"), budget $budget, 1 worker with $slots slot(s); flood $rate requests/s under $ids learner ids"
run alone "$domain" 0
run flooded $((domain + 1)) 1
alone=$(cat "$tmp/alone.time") flooded=$(cat "$tmp/flooded.time")
report=$(tail -n1 "$tmp/flooded-rogue.out")
alone_a=$(after_first "$tmp/alone.json") flooded_a=$(after_first "$tmp/flooded.json")
echo "| run | wall s | s after the first request | best |"
echo "|---|---|---|---|"
echo "| alone | $alone | $alone_a | $(best "$tmp/alone") |"
echo "| next to the flood | $flooded | $flooded_a | $(best "$tmp/flooded") |"
awk -v a="$alone" -v b="$flooded" 'BEGIN { printf "ratio flooded / alone: %.2f (target <= 1.5)\n", b / a }'
awk -v a="$alone_a" -v b="$flooded_a" 'BEGIN { if (a > 0) printf "ratio after the first request: %.2f\n", b / a }'
echo "rogue: $report"
echo "worker (flooded run): $(grep -E "stopping: finishing" "$tmp/flooded-w1.log" | tail -n1)"
