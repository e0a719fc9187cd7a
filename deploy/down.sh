#!/usr/bin/env bash
# Stops the services deploy/up.sh started: SIGTERM (checkpoints are written, logs flushed),
# then SIGKILL for any still running after the grace period.
#   deploy/down.sh [--stack DIR] [--grace S]     (defaults: runs/stack, 10 s)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
stack="$here/runs/stack" grace=10
while [ $# -gt 0 ]; do
  case "$1" in
    --stack) stack=${2:?}; shift ;;
    --grace) grace=${2:?}; shift ;;
    -h|--help) sed -n '2,4p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "down.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
shopt -s nullglob
pids=()
for f in "$stack"/pids/*.pid; do
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then kill -TERM "$pid" && pids+=("$pid"); fi
  rm -f "$f"
done
deadline=$((SECONDS + grace))
for pid in "${pids[@]}"; do
  while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.1; done
  if kill -0 "$pid" 2>/dev/null; then
    echo "down.sh: pid $pid ignored SIGTERM for ${grace}s: SIGKILL" >&2
    kill -KILL "$pid" 2>/dev/null || true
  fi
done
echo "down.sh: stopped ${#pids[@]} service(s)" >&2
