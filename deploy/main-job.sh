#!/usr/bin/env bash
# The main job: installs what is missing, builds, starts the services on this host
# (imp-generator, N imp-physics workers, imp-logger, imp-learner; deploy/up.sh), runs the
# paper's configuration-1 experiment (learning the joints' kp with Dynamic Hill Climbing) to
# the end, prints the result and the plots' paths, and stops the services (deploy/down.sh).
#   deploy/main-job.sh [--experiment FILE] [--sims N] [--embedded]
#   defaults: deploy/experiments/config1-kp.json, 2 workers; --embedded: one process, no DDS
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
experiment="$here/deploy/experiments/config1-kp.json"
sims=2 embedded=0
while [ $# -gt 0 ]; do
  case "$1" in
    --experiment) experiment=${2:?--experiment needs a value}; shift ;;
    --sims) sims=${2:?--sims needs a value}; shift ;;
    --embedded) embedded=1 ;;
    -h|--help) sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "main-job.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
"$here/deploy/setup.sh"
imp="$here/build/services/cli/imp"
runs="$here/runs"
mkdir -p "$runs"
before=$(ls -1d "$runs"/*/ 2>/dev/null | sort || true)

if [ "$embedded" -eq 1 ]; then
  "$imp" learn "$experiment" --out "$runs"
else
  stack="$runs/stack"
  trap '"$here/deploy/down.sh" --stack "$stack"' EXIT
  "$here/deploy/up.sh" --sims "$sims" --experiment "$experiment" --stack "$stack" --runs "$runs"
  pid=$(cat "$stack/pids/learner.pid")
  echo "main-job.sh: learning (follow the logs with: $imp tail)" >&2
  while kill -0 "$pid" 2>/dev/null; do
    sleep 2
    "$imp" ps --wait 0.5 2>/dev/null | sed -n '/^LEARNER\|^ID /,$p' | tail -n +2 | head -3 >&2 || true
  done
fi

run=$(comm -13 <(echo "$before") <(ls -1d "$runs"/*/ | sort) | grep -v '/stack/$\|/logs/$' | tail -n 1)
run=${run%/}
[ -f "$run/summary.json" ] || { echo "main-job.sh: the run left no summary (see $runs/stack/logs)" >&2; exit 1; }
cat "$run/summary.json"
echo "main-job.sh: plots:" >&2
"$imp" plot "$run"
