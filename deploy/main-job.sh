#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the paper's configuration 1
# (one episode of the arm, spring-coupled to a body on a lemniscate, with the scene's
# default impedance), printing the episode summary as JSON and writing its record as CSV.
#   deploy/main-job.sh [--csv FILE]     (default runs/main-job/episode.csv)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
csv="$here/runs/main-job/episode.csv"
while [ $# -gt 0 ]; do
  case "$1" in
    --csv) csv=${2:?--csv needs a value}; shift ;;
    -h|--help) sed -n '2,5p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "main-job.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
"$here/deploy/setup.sh"
mkdir -p "$(dirname "$csv")"
"$here/build/services/cli/imp" episode \
  --scene "$here/deploy/scenes/paper-config1.json" \
  --trajectory "$here/deploy/trajectories/paper-config1.json" \
  --csv "$csv"
echo "main-job.sh: per-step record written to $csv" >&2
