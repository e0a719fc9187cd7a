#!/usr/bin/env bash
# The main job: installs what is missing, builds, starts the services on this host
# (imp-generator, N imp-physics workers, imp-logger; deploy/up.sh), runs an impedance-matching
# experiment on the paper's arm (match-3link: learn J0's kp and kd with Dynamic Hill Climbing
# to maximise the power absorbed from a partner; its optimum is known) to the end with
# imp-learner, prints the learned gains next to the analytic and grid optimum
# (tools/match_report.py), the plots' paths (learning curve, tracking, objective landscape),
# and stops the services (deploy/down.sh).
#   deploy/main-job.sh [--experiment FILE] [--sims N] [--domain D] [--runs N] [--embedded]
#   defaults: deploy/experiments/match-3link.json, 2 workers, domain 0, 1 run; --embedded: one
#   process, no DDS. --runs N: N runs one after the other on the same services, with the
#   experiment's seed, seed+1, ..., seed+N-1 (each its own run directory and plots).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
experiment="$here/deploy/experiments/match-3link.json"
sims=2 embedded=0 domain=0 nruns=1
while [ $# -gt 0 ]; do
  case "$1" in
    --experiment) experiment=${2:?--experiment needs a value}; shift ;;
    --sims) sims=${2:?--sims needs a value}; shift ;;
    --domain) domain=${2:?--domain needs a value}; shift ;;
    --runs) nruns=${2:?--runs needs a value}; shift ;;
    --embedded) embedded=1 ;;
    -h|--help) sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "main-job.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || { echo "main-job.sh: --domain expects 0..232, got '$domain'" >&2; exit 2; }
[[ "$nruns" =~ ^[0-9]+$ ]] && [ "$nruns" -ge 1 ] || { echo "main-job.sh: --runs expects a number >= 1, got '$nruns'" >&2; exit 2; }
[ -f "$experiment" ] || { echo "main-job.sh: experiment file '$experiment' not found" >&2; exit 2; }
"$here/deploy/setup.sh"
imp="$here/build/services/cli/imp"
runs="$here/runs"
mkdir -p "$runs"
# The experiment's own seed (a plain integer field), the first run's.
seed0=$(sed -n 's/^ *"seed": *\([0-9][0-9]*\).*/\1/p' "$experiment" | head -n1)
seed0=${seed0:-0}

new_run_dir() {  # the run directory created since BEFORE (a listing)
  comm -13 <(echo "$1") <(ls -1d "$runs"/*/ | sort) | grep -v '/stack/$\|/logs/$' | tail -n 1
}

if [ "$embedded" -eq 0 ]; then
  stack="$runs/stack"
  trap '"$here/deploy/down.sh" --stack "$stack"' EXIT
  "$here/deploy/up.sh" --sims "$sims" --stack "$stack" --runs "$runs" --domain "$domain"
fi
for k in $(seq 1 "$nruns"); do
  seed=$((seed0 + k - 1))
  before=$(ls -1d "$runs"/*/ 2>/dev/null | sort || true)
  if [ "$embedded" -eq 1 ]; then
    "$imp" learn "$experiment" --out "$runs" --seed "$seed"
  else
    "$here/deploy/up.sh" --no-generator --no-logger --sims 0 --experiment "$experiment" \
      --seed "$seed" --stack "$stack" --runs "$runs" --domain "$domain"
    pid=$(cat "$stack/pids/$(hostname)/learner.pid")
    echo "main-job.sh: run $k of $nruns (seed $seed) learning (follow the logs with: $imp tail --domain $domain)" >&2
    while kill -0 "$pid" 2>/dev/null; do
      sleep 2
      "$imp" ps --json --wait 2 --domain "$domain" 2>/dev/null |
        grep -o '"learners":\[.*\]' | grep -o '"evaluations":[0-9]*,"evaluations_per_s":[0-9.e+-]*' | head -1 >&2 || true
    done
  fi
  run=$(new_run_dir "$before")
  run=${run%/}
  [ -n "$run" ] && [ -f "$run/summary.json" ] || { echo "main-job.sh: run $k left no summary (see $runs/stack/logs)" >&2; exit 1; }
  cat "$run/summary.json"
  echo "main-job.sh: plots of run $k:" >&2
  "$imp" plot "$run"
  python3 "$here/tools/match_report.py" --imp "$imp" "$run"  # learned vs analytic optimum, landscape.png
done
