#!/usr/bin/env bash
# Starts the services on this host in the background: imp-generator, N imp-physics workers,
# imp-logger and (with --experiment) imp-learner; one pid file and one log file per service in
# the stack directory; waits until they have discovered each other. deploy/down.sh stops them.
#   deploy/up.sh [--sims N] [--slots K] [--experiment FILE] [--budget N] [--stack DIR]
#                [--runs DIR] [--domain D] [--dds-profile FILE] [--no-logger] [--wait S]
#   defaults: 2 sims of 1 slot, no learner, stack runs/stack, runs runs/, domain 0
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="${IMP_BUILD_DIR:-$here/build}"  # the build tree (deploy/setup.sh builds into build/)
sims=2 slots=1 experiment="" budget="" stack="$here/runs/stack" runs="$here/runs"
domain=0 profile="" logger=1 wait_s=30
while [ $# -gt 0 ]; do
  case "$1" in
    --sims) sims=${2:?}; shift ;;
    --slots) slots=${2:?}; shift ;;
    --experiment) experiment=${2:?}; shift ;;
    --budget) budget=${2:?}; shift ;;
    --stack) stack=${2:?}; shift ;;
    --runs) runs=${2:?}; shift ;;
    --domain) domain=${2:?}; shift ;;
    --dds-profile) profile=${2:?}; shift ;;
    --no-logger) logger=0 ;;
    --wait) wait_s=${2:?}; shift ;;
    -h|--help) sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "up.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$sims" =~ ^[0-9]+$ ]] || { echo "up.sh: --sims expects a number, got '$sims'" >&2; exit 2; }
for exe in services/generator/imp-generator services/physics/imp-physics services/learner/imp-learner services/cli/imp; do
  [ -x "$bin/$exe" ] || { echo "up.sh: $bin/$exe is missing: run deploy/setup.sh first" >&2; exit 2; }
done
if [ -n "$experiment" ] && [ ! -f "$experiment" ]; then
  echo "up.sh: experiment file '$experiment' not found" >&2; exit 2
fi
mkdir -p "$stack/pids" "$stack/logs" "$runs"
common=(--domain "$domain")
[ -n "$profile" ] && common+=(--dds-profile "$profile")

start() {  # start NAME COMMAND...: background, pid file, log file
  local name=$1; shift
  if [ -f "$stack/pids/$name.pid" ] && kill -0 "$(cat "$stack/pids/$name.pid")" 2>/dev/null; then
    echo "up.sh: $name is already running (pid $(cat "$stack/pids/$name.pid"))" >&2; return 0
  fi
  nohup "$@" > "$stack/logs/$name.log" 2>&1 < /dev/null &
  echo $! > "$stack/pids/$name.pid"
  echo "up.sh: started $name (pid $!, log $stack/logs/$name.log)" >&2
}

start generator "$bin/services/generator/imp-generator" "${common[@]}" --id generator
for i in $(seq 1 "$sims"); do
  start "physics-$i" "$bin/services/physics/imp-physics" "${common[@]}" --id "physics-$(hostname)-$i" --slots "$slots"
done
if [ "$logger" -eq 1 ] && [ -x "$bin/services/logger/imp-logger" ]; then
  start logger "$bin/services/logger/imp-logger" "${common[@]}" --id logger --dir "$runs/logs"
fi

# Wait until imp ps sees the generator and every worker.
deadline=$((SECONDS + wait_s))
while :; do
  table=$("$bin/services/cli/imp" ps --wait 1 "${common[@]}" 2>/dev/null || true)
  workers=$(grep -c '^physics ' <<<"$table" || true)
  gens=$(grep -c '^generator ' <<<"$table" || true)
  if [ "$workers" -ge "$sims" ] && [ "$gens" -ge 1 ]; then break; fi
  if [ $SECONDS -ge $deadline ]; then
    echo "up.sh: after ${wait_s}s only $workers of $sims workers and $gens generator are visible; see $stack/logs" >&2
    exit 1
  fi
done
echo "up.sh: generator and $workers workers are up" >&2

if [ -n "$experiment" ]; then
  args=("$experiment" --out "$runs" --id learner)
  [ -n "$budget" ] && args+=(--budget "$budget")
  start learner "$bin/services/learner/imp-learner" "${common[@]}" "${args[@]}"
fi
