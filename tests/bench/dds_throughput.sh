#!/usr/bin/env bash
# Benchmark (not a test): committed episodes per second of a learning run through the
# services with 1 and 2 imp-physics workers, against the embedded run (imp learn, one
# process), same experiment and budget, side by side; the learner's dispatch cost (its CPU
# time and its threads' context switches per committed episode); and the learner alone against
# a stub worker that answers at once (tests/bench/stub_worker.cpp). Every rate counts
# committed evaluations only.
# Targets (issue 7): 1 worker >= 0.95x embedded, 2 workers >= 1.7x, learner CPU <= 10 us per
# committed episode, stub >= 20k episodes/s. By default it runs five experiments: configuration
# 1 with DHC (a sequential method: its speculative asks are partly discarded), with DHC as 32
# independent runs (tests/bench/experiments/config1-kp-dhc-32runs.json: a different search,
# docs/experiment-file.md), with CMA-ES
# (`deploy/experiments/config1-kp-cmaes.json`, the default population of 7 for 3 variables:
# a generation leaves in one request per worker and comes back in one sample each), with
# CMA-ES of population 8 (tests/bench/experiments/config1-kp-cmaes-8.json: on 2 workers a
# generation of 7 splits 4/3, so one worker idles an episode in every four, a ceiling of 1.75x
# that no transport removes; 8 splits evenly) and of population 96 (the fewest messages per
# episode).
# The embedded run goes first and last; ratios are against the mean of the two, and the drift
# between them is printed (this machine's speed moves by up to 25 % within an hour).
# Each services row shows the whole run and the rate and CPU from the learner's first request
# on (its summary's *_after_first_request), with the start-up before it apart (participant,
# discovery and its 0.5 s settling wait, the trajectory: a fixed cost per learner start, which
# a run of a few seconds spreads over its episodes). The throughput targets are about the
# steady state, so they are judged from the first request on; the start-up is the price of a
# recording that holds the run from its first request (docs/services.md, rule 2).
#   tests/bench/dds_throughput.sh [--budget N] [--experiment FILE] [--bin BUILD_DIR] [--domain D]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
budget=1500 bin="$here/build" domain=44
experiments=("$here/deploy/experiments/config1-kp.json" "$here/tests/bench/experiments/config1-kp-dhc-32runs.json"
             "$here/deploy/experiments/config1-kp-cmaes.json" "$here/tests/bench/experiments/config1-kp-cmaes-8.json"
             "$here/tests/bench/experiments/config1-kp-cmaes-96.json")
while [ $# -gt 0 ]; do
  case "$1" in
    --budget) budget=${2:?}; shift ;;
    --experiment) experiments=("${2:?}"); shift ;;
    --bin) bin=${2:?}; shift ;;
    --domain) domain=${2:?}; shift ;;
    -h|--help) sed -n '2,27p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "dds_throughput.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
field() { grep "\"$1\"" "$2" | head -1 | sed 's/.*: *//; s/,$//'; }

bench_one() {  # bench_one EXPERIMENT: the table for one experiment
local experiment=$1 out
out="$tmp/$(basename "$experiment" .json)"
mkdir -p "$out"
embedded_rate() {  # embedded_rate TAG: one embedded run's committed episodes/s
  "$bin/services/cli/imp" learn "$experiment" --budget "$budget" --out "$out/$1" --quiet > "$out/$1.json" 2>/dev/null
  field evaluations_per_s_last_process "$out/$1.json"
}
# The embedded run before and after the services runs: this machine's speed moves by up to
# 25 % within an hour, so the ratios are taken against the mean of the two and the drift
# between them is printed (a ratio is no more exact than that drift).
embedded_before=$(embedded_rate embedded-before)

run_stack() {  # run_stack WORKERS [WORKER_BINARY [BUDGET [LEARNER_FLAG]]] -> "rate cpu_us resent rows rate_after cpu_after start_s"
  local n=$1 worker=${2:-$bin/services/physics/imp-physics} b=${3:-$budget} flag=${4:-}
  local d=$((domain + n + ${#worker} % 7 + ${#flag} % 5))
  local tag=dist$n-$(basename "$worker")${flag:+-$(echo "$flag" | tr -dc 'a-z-')}
  pids=()
  timeout -k 5 300 "$bin/services/generator/imp-generator" --domain $d --log-level warn 2>/dev/null & pids+=($!)
  for i in $(seq 1 "$n"); do
    timeout -k 5 300 "$worker" --domain $d --id "w$i" --log-level warn 2>/dev/null & pids+=($!)
  done
  sleep 1
  timeout -k 5 300 "$bin/services/learner/imp-learner" "$experiment" --budget "$b" --domain $d \
    --out "$out/$tag" --log-level warn ${flag:+$flag} > "$out/$tag.json" 2>"$out/$tag.log"
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  local rows
  rows=$(($(wc -l < "$(ls -d "$out/$tag"/*/ | head -1)evaluations.csv") - 1))
  local j="$out/$tag.json"
  echo "$(field evaluations_per_s_last_process "$j") $(field learner_cpu_us_per_evaluation "$j") $(field sent_again "$j") $rows" \
       "$(field evaluations_per_s_after_first_request "$j") $(field learner_cpu_us_per_evaluation_after_first_request "$j") $(field start_up_s "$j")" \
       "$(field learner_context_switches_per_evaluation_after_first_request "$j")"
}
read -r one cpu1 resent1 rows1 one_a cpu1_a start1 sw1 <<<"$(run_stack 1)"
read -r two cpu2 resent2 rows2 two_a cpu2_a start2 sw2 <<<"$(run_stack 2)"
# The same without the learner's best checks (docs/services.md rule 8: every new best is run
# again on the other worker before the optimizer may use it): what they cost.
read -r twon cpu2n resent2n rows2n twon_a cpu2n_a start2n sw2n <<<"$(run_stack 2 "$bin/services/physics/imp-physics" "$budget" --no-verify-best)"
# The same with the learner in Linux's default scheduling class instead of its default 'batch'
# (docs/services-measurements.md): what not preempting on every wake-up saves.
read -r twos cpu2s resent2s rows2s twos_a cpu2s_a start2s sw2s <<<"$(run_stack 2 "$bin/services/physics/imp-physics" "$budget" "--cpu-scheduling normal")"
stub_budget=$((budget * 10))
read -r stub cpus resents rowss stub_a cpus_a starts sws <<<"$(run_stack 1 "$bin/tests/bench/stub_worker" "$stub_budget")"

embedded_after=$(embedded_rate embedded-after)
embedded=$(awk -v a="$embedded_before" -v b="$embedded_after" 'BEGIN { printf "%.3f", (a + b) / 2 }')
episode_us=$(awk -v r="$embedded" 'BEGIN { printf "%.0f", 1e6 / r }')
printf '%s, budget %s, %s\n\n' "$(basename "$experiment")" "$budget" "$(nproc) cores"
printf '| run | from the first request: committed episodes/s, ratio to embedded | learner CPU (us) and context switches per committed episode, from the first request | whole run: committed episodes/s, ratio, CPU (us) | episodes run / committed | start-up (s) |\n|---|---|---|---|---|---|\n'
awk -v m="$embedded" -v a="$embedded_before" -v b="$embedded_after" \
  'BEGIN { printf "| embedded (imp learn), mean of a run before (%.1f) and after (%.1f) the others | %.1f, 1.00 | - | - | 1.00 | - |\n", a, b, m }'
row() {  # row LABEL RATE CPU ROWS BUDGET RATE_AFTER CPU_AFTER START SWITCHES_AFTER [stub]
  awk -v e="$embedded" -v l="$1" -v r="$2" -v c="$3" -v n="$4" -v b="$5" -v ra="$6" -v ca="$7" -v s="$8" -v sw="$9" -v stub="${10:-}" \
    'BEGIN { if (stub == "") printf "| %s | %.1f, %.2f | %.1f us, %.2f | %.1f, %.2f, %.0f | %.2f | %.2f |\n", l, ra, ra / e, ca, sw, r, r / e, c, n / b, s;
             else printf "| %s | %.1f | %.1f us, %.2f | %.1f, -, %.0f | %.2f | %.2f |\n", l, ra, ca, sw, r, c, n / b, s }'
}
row "services, 1 worker (target >= 0.95)" "$one" "$cpu1" "$rows1" "$budget" "$one_a" "$cpu1_a" "$start1" "$sw1"
row "services, 2 workers (target >= 1.7)" "$two" "$cpu2" "$rows2" "$budget" "$two_a" "$cpu2_a" "$start2" "$sw2"
row "services, 2 workers, best checks off (--no-verify-best)" "$twon" "$cpu2n" "$rows2n" "$budget" "$twon_a" "$cpu2n_a" "$start2n" "$sw2n"
row "services, 2 workers, learner --cpu-scheduling normal" "$twos" "$cpu2s" "$rows2s" "$budget" "$twos_a" "$cpu2s_a" "$start2s" "$sw2s"
# No ratio to the embedded run for instant episodes.
row "learner + stub worker, budget $stub_budget (target >= 20000/s, 10 us)" "$stub" "$cpus" "$rowss" "$stub_budget" "$stub_a" "$cpus_a" "$starts" "$sws" stub
awk -v ep="$episode_us" -v c="$cpu2_a" 'BEGIN { printf "\nan episode takes about %d us here; one learner could keep about %.0f workers busy (episode time / learner CPU per episode with 2 workers; fewer in fact: a request reaches every worker, so its cost grows with them, docs/services-measurements.md)\n", ep, ep / c }'
echo "requests sent again: $resent1 (1 worker), $resent2 (2 workers)"
awk -v a="$embedded_before" -v b="$embedded_after" \
  'BEGIN { d = (b - a) / a * 100; printf "the machine drifted %+.1f %% between the embedded runs (before -> after)%s\n", d, (d > 5 || d < -5) ? ": ratios uncertain by that much, run again" : "" }'
}

for e in "${experiments[@]}"; do
  bench_one "$e"
  echo
done
