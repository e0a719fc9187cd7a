#!/usr/bin/env bash
# Benchmark (not a test): committed episodes per second of a learning run through the
# services with 1 and 2 imp-physics workers, against the embedded run (imp learn, one
# process), same experiment and budget, side by side; and the learner's dispatch cost (its
# CPU time per evaluation). Targets: 1 worker >= 0.9x embedded, 2 workers >= 1.6x.
#   tests/bench/dds_throughput.sh [--budget N] [--experiment FILE] [--bin BUILD_DIR] [--domain D]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
budget=1500 experiment="$here/deploy/experiments/config1-kp.json" bin="$here/build" domain=44
while [ $# -gt 0 ]; do
  case "$1" in
    --budget) budget=${2:?}; shift ;;
    --experiment) experiment=${2:?}; shift ;;
    --bin) bin=${2:?}; shift ;;
    --domain) domain=${2:?}; shift ;;
    -h|--help) sed -n '2,6p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "dds_throughput.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
field() { grep "\"$1\"" "$2" | head -1 | sed 's/.*: *//; s/,$//'; }

"$bin/services/cli/imp" learn "$experiment" --budget "$budget" --out "$tmp/embedded" --quiet > "$tmp/embedded.json" 2>/dev/null
embedded=$(field evaluations_per_s_last_process "$tmp/embedded.json")

run_stack() {  # run_stack WORKERS -> prints "rate cpu_us resent"
  local n=$1
  local d=$((domain + n))
  pids=()
  timeout 300 "$bin/services/generator/imp-generator" --domain $d --log-level warn 2>/dev/null & pids+=($!)
  for i in $(seq 1 "$n"); do
    timeout 300 "$bin/services/physics/imp-physics" --domain $d --id "w$i" --log-level warn 2>/dev/null & pids+=($!)
  done
  sleep 1
  timeout 300 "$bin/services/learner/imp-learner" "$experiment" --budget "$budget" --domain $d \
    --out "$tmp/dist$n" --log-level warn > "$tmp/dist$n.json" 2>"$tmp/dist$n.log"
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  echo "$(field evaluations_per_s_last_process "$tmp/dist$n.json") $(field learner_cpu_us_per_evaluation "$tmp/dist$n.json") $(field sent_again "$tmp/dist$n.json")"
}
read -r one cpu1 resent1 <<<"$(run_stack 1)"
read -r two cpu2 resent2 <<<"$(run_stack 2)"

episode_us=$(awk -v r="$embedded" 'BEGIN { printf "%.0f", 1e6 / r }')
printf '%s, budget %s, %s\n\n' "$(basename "$experiment")" "$budget" "$(nproc) cores"
printf '| run | committed episodes/s | ratio to embedded | learner CPU per episode (us) |\n|---|---|---|---|\n'
printf '| embedded (imp learn) | %.1f | 1.00 | - |\n' "$embedded"
awk -v e="$embedded" -v r="$one" -v c="$cpu1" 'BEGIN { printf "| services, 1 worker | %.1f | %.2f | %.0f |\n", r, r / e, c }'
awk -v e="$embedded" -v r="$two" -v c="$cpu2" 'BEGIN { printf "| services, 2 workers | %.1f | %.2f | %.0f |\n", r, r / e, c }'
awk -v ep="$episode_us" -v c="$cpu2" 'BEGIN { printf "\nan episode takes about %d us here; one learner could keep about %.0f workers busy (episode time / learner CPU per episode)\n", ep, ep / c }'
echo "requests sent again: $resent1 (1 worker), $resent2 (2 workers)"
