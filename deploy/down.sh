#!/usr/bin/env bash
# Stops the services deploy/up.sh started: SIGTERM (checkpoints are written, logs flushed),
# then SIGKILL for any still running after the grace period. Pid files are per host
# (STACK/pids/HOST/NAME.pid); a host that is neither this one nor a network namespace is
# reached with ssh.
#   deploy/down.sh [--stack DIR] [--host H] [--grace S]     (defaults: runs/stack, all hosts, 10 s)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
stack="$here/runs/stack" grace=10 only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --stack) stack=${2:?}; shift ;;
    --host) only=${2:?}; shift ;;
    --grace) grace=${2:?}; shift ;;
    -h|--help) sed -n '2,6p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "down.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$grace" =~ ^[0-9]+$ ]] || { echo "down.sh: --grace expects whole seconds, got '$grace'" >&2; exit 2; }
shopt -s nullglob
remote_of() {  # the ssh host for a pid directory, "" when its processes are local
  local h=$1
  if [ "$h" = "$(hostname)" ] || ip netns list 2>/dev/null | awk '{print $1}' | grep -qx -- "$h"; then
    echo ""
  else
    echo "$h"
  fi
}
pids=() stopped=0
for dir in "$stack"/pids/*/ "$stack/pids/"; do
  h=$(basename "$dir")
  [ "$dir" = "$stack/pids/" ] && h=$(hostname)  # pid files of an older up.sh, one level up
  [ -n "$only" ] && [ "$h" != "$only" ] && continue
  remote=$(remote_of "$h")
  for f in "$dir"*.pid; do
    pid=$(cat "$f")
    if [ -n "$remote" ]; then
      ssh -o BatchMode=yes "$remote" "kill -TERM $pid 2>/dev/null; for i in \$(seq $((grace * 10))); do kill -0 $pid 2>/dev/null || exit 0; sleep 0.1; done; kill -KILL $pid 2>/dev/null" || true
      stopped=$((stopped + 1))
    elif kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" && pids+=("$pid")
    fi
    rm -f "$f"
  done
done
deadline=$((SECONDS + grace))
for pid in "${pids[@]}"; do
  while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.1; done
  if kill -0 "$pid" 2>/dev/null; then
    echo "down.sh: pid $pid ignored SIGTERM for ${grace}s: SIGKILL" >&2
    kill -KILL "$pid" 2>/dev/null || true
  fi
done
echo "down.sh: stopped $((${#pids[@]} + stopped)) service(s)" >&2
