#!/usr/bin/env bash
# The main job: installs what is missing, builds, starts the services on this host
# (imp-generator, N imp-physics workers, imp-logger; deploy/up.sh), runs an impedance-matching
# experiment on the paper's arm (match-3link: learn J0's kp and kd with Dynamic Hill Climbing
# to maximise the power absorbed from a partner; its optimum is known) to the end with
# imp-learner, prints the learned gains next to the analytic and grid optimum
# (tools/match_report.py), the plots' paths (learning curve, tracking, objective landscape),
# and stops the services (deploy/down.sh).
#   deploy/main-job.sh [--experiment FILE] [--sims N] [--domain D] [--runs N] [--parallel]
#                      [--embedded] [--out DIR] [--no-setup]
#   defaults: deploy/experiments/match-3link.json, 2 workers, domain 0, 1 run, out runs/;
#   --embedded: one process per run, no DDS. --runs N: N runs on the same services, with the
#   experiment's seed, seed+1, ..., seed+N-1 (each its own run directory and plots), one after
#   the other, or with --parallel all at once (they share the workers; on a slow link this
#   hides the round trips that one run waits for). --no-setup: skip deploy/setup.sh (a
#   machine already set up and built).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
experiment="$here/deploy/experiments/match-3link.json"
sims=2 embedded=0 domain=0 nruns=1 parallel=0 setup=1 runs="$here/runs"
while [ $# -gt 0 ]; do
  case "$1" in
    --experiment) experiment=${2:?--experiment needs a value}; shift ;;
    --sims) sims=${2:?--sims needs a value}; shift ;;
    --domain) domain=${2:?--domain needs a value}; shift ;;
    --runs) nruns=${2:?--runs needs a value}; shift ;;
    --embedded) embedded=1 ;;
    --parallel) parallel=1 ;;
    --out) runs=${2:?--out needs a value}; shift ;;
    --no-setup) setup=0 ;;
    -h|--help) sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "main-job.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || { echo "main-job.sh: --domain expects 0..232, got '$domain'" >&2; exit 2; }
[[ "$nruns" =~ ^[0-9]+$ ]] && [ "$nruns" -ge 1 ] || { echo "main-job.sh: --runs expects a number >= 1, got '$nruns'" >&2; exit 2; }
[[ "$sims" =~ ^[0-9]+$ ]] && [ "$sims" -ge 1 ] || { echo "main-job.sh: --sims expects a number >= 1, got '$sims'" >&2; exit 2; }
[ -f "$experiment" ] || { echo "main-job.sh: experiment file '$experiment' not found" >&2; exit 2; }
[ "$setup" -eq 0 ] || "$here/deploy/setup.sh"
imp="${IMP_BUILD_DIR:-$here/build}/services/cli/imp"
[ -x "$imp" ] || { echo "main-job.sh: $imp is missing: run deploy/setup.sh (or drop --no-setup)" >&2; exit 2; }
mkdir -p "$runs"
runs=$(cd "$runs" && pwd)
# The experiment's own seed (a plain integer field), the first run's.
seed0=$(sed -n 's/^ *"seed": *\([0-9][0-9]*\).*/\1/p' "$experiment" | head -n1)
seed0=${seed0:-0}

new_run_dirs() {  # the run directories created since BEFORE (a listing), without the slash
  comm -13 <(echo "$1") <(ls -1d "$runs"/*/ | sort) | grep -v '/stack/$\|/logs/$' | sed 's|/$||' || true
}
report() {  # report K DIR: the run's summary, plots and the learned gains against the optimum
  [ -n "$2" ] && [ -f "$2/summary.json" ] || { echo "main-job.sh: run $1 left no summary (see $runs/stack/logs)" >&2; exit 1; }
  cat "$2/summary.json"
  echo "main-job.sh: plots of run $1:" >&2
  "$imp" plot "$2"
  python3 "$here/tools/match_report.py" --imp "$imp" "$2"  # learned vs analytic optimum, landscape.png
}
progress() {  # each learner's committed evaluations so far, from imp ps (one line)
  local line
  line=$("$imp" ps --json --wait 2 --domain "$domain" 2>/dev/null | grep -o '"learners":\[.*\]' |
    grep -o '"evaluations":[0-9]*,"evaluations_per_s":[0-9.e+-]*' | tr '\n' ' ' || true)
  [ -z "$line" ] || echo "main-job.sh: $line" >&2
}
wait_learners() {  # wait_learners PID...: until none runs (started by up.sh: not our children)
  local pid alive=1
  while [ "$alive" = 1 ]; do
    alive=0
    for pid in "$@"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ "$alive" = 1 ] || break
    sleep 2
    progress
  done
}

if [ "$embedded" -eq 0 ]; then
  stack="$runs/stack"
  trap '"$here/deploy/down.sh" --stack "$stack"' EXIT
  "$here/deploy/up.sh" --sims "$sims" --stack "$stack" --runs "$runs" --domain "$domain"
fi
if [ "$parallel" -eq 1 ]; then
  before=$(ls -1d "$runs"/*/ 2>/dev/null | sort || true)
  echo "main-job.sh: $nruns run(s) at once (seeds $seed0..$((seed0 + nruns - 1)))" >&2
  pids=()
  if [ "$embedded" -eq 1 ]; then
    for k in $(seq 1 "$nruns"); do
      "$imp" learn "$experiment" --out "$runs" --seed $((seed0 + k - 1)) >/dev/null &
      pids+=($!)
    done
  else
    "$here/deploy/up.sh" --no-generator --no-logger --sims 0 --experiment "$experiment" \
      --seed "$seed0" --learners "$nruns" --stack "$stack" --runs "$runs" --domain "$domain"
    for k in $(seq 1 "$nruns"); do
      f="$stack/pids/$(hostname)/learner.pid"
      [ "$nruns" -gt 1 ] && f="$stack/pids/$(hostname)/learner-$k.pid"
      pids+=("$(cat "$f")")
    done
    echo "main-job.sh: learning (follow the logs with: $imp tail --domain $domain)" >&2
  fi
  failed=0
  if [ "$embedded" -eq 1 ]; then
    for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
  else
    wait_learners "${pids[@]}"
  fi
  [ "$failed" = 0 ] || { echo "main-job.sh: a run failed (see its output above)" >&2; exit 1; }
  # In the order of their seeds (each run directory's experiment.json holds its own).
  made=$(new_run_dirs "$before")
  k=0
  while read -r seed dir; do  # dir: the rest of the line, spaces included
    k=$((k + 1))
    echo "main-job.sh: run $k of $nruns (seed $seed): $dir" >&2
    report "$k" "$dir"
  done < <(while IFS= read -r d; do
             [ -n "$d" ] || continue
             echo "$(sed -n 's/^ *"seed": *\([0-9][0-9]*\).*/\1/p' "$d/experiment.json" | head -n1) $d"
           done <<<"$made" | sort -n)
  [ "$k" = "$nruns" ] || { echo "main-job.sh: $nruns runs started, $k run directories found in $runs" >&2; exit 1; }
  exit 0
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
    wait_learners "$pid"
  fi
  report "$k" "$(new_run_dirs "$before" | tail -n 1)"
done
