#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the paper's configuration-1
# experiment (learning the joints' kp with Dynamic Hill Climbing, learner and physics in one
# process), then plots it. Prints the run's summary (JSON) and the paths of the plots.
#   deploy/main-job.sh [--experiment FILE] [--out DIR]
#   defaults: deploy/experiments/config1-kp.json, runs/
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
experiment="$here/deploy/experiments/config1-kp.json"
out="$here/runs"
while [ $# -gt 0 ]; do
  case "$1" in
    --experiment) experiment=${2:?--experiment needs a value}; shift ;;
    --out) out=${2:?--out needs a value}; shift ;;
    -h|--help) sed -n '2,6p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "main-job.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
"$here/deploy/setup.sh"
imp="$here/build/services/cli/imp"
mkdir -p "$out"
before=$(ls -1d "$out"/*/ 2>/dev/null | sort || true)
"$imp" learn "$experiment" --out "$out"
run=$(comm -13 <(echo "$before") <(ls -1d "$out"/*/ | sort) | tail -n 1)
run=${run%/}
echo "main-job.sh: plots:" >&2
"$imp" plot "$run"
