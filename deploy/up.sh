#!/usr/bin/env bash
# Starts the services in the background on one host: imp-generator, N imp-physics workers,
# imp-logger and (with --experiment) imp-learner; one pid file and one log file per service
# under the stack directory (logs are appended to, never truncated); waits until `imp ps` sees
# what it started. deploy/down.sh stops them.
#   deploy/up.sh [--host H] [--sims N] [--slots K] [--experiment FILE] [--budget N]
#                [--learners K] [--workers-only] [--no-generator] [--no-logger] [--no-learner]
#                [--add-workers N] [--remove-workers N] [--hosts FILE]
#                [--stack DIR] [--runs DIR] [--domain D] [--dds-profile FILE]
#                [--dds-interface SPEC] [--wait S] [--bin DIR] [--seed S] [--secure DIR]
#   --host H          where: this host (default), a network namespace (ip netns exec, e.g. the
#                     test cluster of deploy/netns/) or another machine (ssh H; same paths)
#   --workers-only    only the N workers (join a stack whose generator and learner run elsewhere)
#   --add-workers N   start N more workers on H beside those running; --remove-workers N stops
#                     H's N newest workers (SIGTERM: they finish the episodes they run)
#   --learners K      with --experiment: K learners at once (ids learner-H-1..K, seeds S..S+K-1
#                     from --seed or the experiment's seed), each its own run directory
#   --hosts FILE      one line per host: "HOST [generator] [logger] [learner] [physics=N]"
#   ids include the host: generator-H, logger-H, learner-H, physics-H-I (unique across hosts)
#   --secure DIR      DDS-Security for every service: the keystore of
#                     deploy/security/make-keystore.sh (IMP_DDS_SECURITY; docs/security.md)
#   defaults: 2 sims of 1 slot, no learner, stack runs/stack, runs runs/, domain 0, wait 30 s
# Fast DDS shared-memory files of dead processes (/dev/shm/fastrtps_*) are removed first; those
# of running processes (their lock is held) are left alone.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="${IMP_BUILD_DIR:-$here/build}"  # the build tree (deploy/setup.sh builds into build/)
host="" sims=2 slots=1 experiment="" budget="" seed="" stack="$here/runs/stack" runs="$here/runs"
domain=0 profile="" wait_s=30 add=0 remove=0 hosts_file="" iface="" secure="" learners=1
want_gen=1 want_logger=1 want_learner=1
shared=()  # the options a --hosts line passes on
while [ $# -gt 0 ]; do
  case "$1" in
    --host) host=${2:?}; shift ;;
    --sims) sims=${2:?}; shift ;;
    --slots) slots=${2:?}; shared+=(--slots "$2"); shift ;;
    --experiment) experiment=${2:?}; shared+=(--experiment "$2"); shift ;;
    --budget) budget=${2:?}; shared+=(--budget "$2"); shift ;;
    --seed) seed=${2:?}; shared+=(--seed "$2"); shift ;;
    --learners) learners=${2:?}; shared+=(--learners "$2"); shift ;;
    --workers-only) want_gen=0 want_logger=0 want_learner=0 ;;
    --no-generator) want_gen=0 ;;
    --no-logger) want_logger=0 ;;
    --no-learner) want_learner=0 ;;
    --add-workers) add=${2:?}; shift ;;
    --remove-workers) remove=${2:?}; shift ;;
    --hosts) hosts_file=${2:?}; shift ;;
    --stack) stack=${2:?}; shared+=(--stack "$2"); shift ;;
    --runs) runs=${2:?}; shared+=(--runs "$2"); shift ;;
    --domain) domain=${2:?}; shared+=(--domain "$2"); shift ;;
    --dds-profile) profile=${2:?}; shared+=(--dds-profile "$2"); shift ;;
    --dds-interface) iface=${2:?}; shared+=(--dds-interface "$2"); shift ;;
    --wait) wait_s=${2:?}; shared+=(--wait "$2"); shift ;;
    --bin) bin=${2:?}; shared+=(--bin "$2"); shift ;;
    --secure) secure=${2:?}; shared+=(--secure "$2"); shift ;;
    -h|--help) sed -n '2,24p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "up.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
number() { [[ "$2" =~ ^[0-9]+$ ]] || { echo "up.sh: $1 expects a number, got '$2'" >&2; exit 2; }; }
number --sims "$sims"; number --slots "$slots"; number --add-workers "$add"
number --remove-workers "$remove"; number --domain "$domain"; number --wait "$wait_s"
number --learners "$learners"
[ "$learners" -ge 1 ] || { echo "up.sh: --learners expects a number >= 1, got '$learners'" >&2; exit 2; }
[ -z "$seed" ] || number --seed "$seed"

# --hosts FILE: this script once per line, with that line's services, in file order.
if [ -n "$hosts_file" ]; then
  [ -f "$hosts_file" ] || { echo "up.sh: hosts file '$hosts_file' not found" >&2; exit 2; }
  while read -r h roles || [ -n "$h" ]; do
    case "$h" in '' | '#'*) continue ;; esac
    g=0 l=0 le=0 n=0
    for r in $roles; do
      case "$r" in
        generator) g=1 ;;
        logger) l=1 ;;
        learner) le=1 ;;
        physics=*) n=${r#physics=} ;;
        *) echo "up.sh: $hosts_file: host $h: unknown role '$r' (generator, logger, learner, physics=N)" >&2; exit 2 ;;
      esac
    done
    clean=(--host "$h" --sims "$n")
    [ "$g" = 1 ] || clean+=(--no-generator)
    [ "$l" = 1 ] || clean+=(--no-logger)
    [ "$le" = 1 ] || clean+=(--no-learner)
    "${BASH_SOURCE[0]}" "${shared[@]}" "${clean[@]}" </dev/null || exit $?
  done <"$hosts_file"
  exit 0
fi

# Where the services run: kind and name of the host.
kind=local
if [ -z "$host" ] || [ "$host" = localhost ] || [ "$host" = "$(hostname)" ]; then
  host=$(hostname)
elif ip netns list 2>/dev/null | awk '{print $1}' | grep -qx -- "$host"; then
  kind=netns
  # The test cluster's hosts talk over their bridge: UDP on 10.77.0.0/24 unless told otherwise.
  if [ -z "$iface" ] && [ -z "$profile" ] && [ -z "${IMP_DDS_INTERFACE:-}${IMP_DDS_PROFILE:-}${IMP_DDS_PEERS:-}${IMP_DISCOVERY_SERVER:-}" ]; then
    iface=10.77.0.0/24
  fi
else
  kind=ssh
fi
[[ "$host" =~ ^[A-Za-z0-9._-]+$ ]] || { echo "up.sh: host name '$host' has characters an id cannot hold" >&2; exit 2; }
[ -n "$iface" ] && export IMP_DDS_INTERFACE=$iface
if [ -n "$secure" ]; then
  [ -d "$secure/identities" ] && [ -f "$secure/public/governance.p7s" ] ||
    { echo "up.sh: --secure '$secure' is not a keystore (make one with deploy/security/make-keystore.sh)" >&2; exit 2; }
  IMP_DDS_SECURITY=$(cd "$secure" && pwd)
  export IMP_DDS_SECURITY
fi
env_vars=()
for v in IMP_DDS_INTERFACE IMP_DDS_PEERS IMP_DISCOVERY_SERVER IMP_DDS_PROFILE IMP_DDS_SECURITY; do
  [ -n "${!v:-}" ] && env_vars+=("$v=${!v}")
done

# run_on CMD...: in the foreground on the host.
run_on() {
  case $kind in
    local) "$@" ;;
    netns) ip netns exec "$host" "$@" ;;
    ssh) ssh -o BatchMode=yes "$host" "$(printf '%q ' env "${env_vars[@]}" "$@")" ;;
  esac
}

for exe in services/generator/imp-generator services/physics/imp-physics services/learner/imp-learner services/cli/imp; do
  run_on test -x "$bin/$exe" || { echo "up.sh: $bin/$exe is missing on $host: run deploy/setup.sh first" >&2; exit 2; }
done
if [ -n "$experiment" ] && [ ! -f "$experiment" ]; then
  echo "up.sh: experiment file '$experiment' not found" >&2; exit 2
fi
pids="$stack/pids/$host" logs="$stack/logs"
mkdir -p "$pids" "$logs" "$runs"
common=(--domain "$domain")
[ -n "$profile" ] && common+=(--dds-profile "$profile")

# Shared-memory files of dead Fast DDS processes: `fastdds shm clean` removes those whose lock
# no process holds (a running stack's files stay); without it, the same test with flock.
clean_stale_shm() {
  if run_on sh -c 'command -v fastdds' >/dev/null 2>&1; then
    run_on fastdds shm clean >/dev/null 2>&1 || true
    return 0
  fi
  [ "$kind" = ssh ] && return 0
  local lock base n=0
  for lock in /dev/shm/fastrtps_*_el; do
    [ -e "$lock" ] || continue
    if flock -n -x "$lock" true 2>/dev/null; then
      base=${lock%_el}
      rm -f "$base" "$lock" "/dev/shm/sem.${base#/dev/shm/}_mutex"
      n=$((n + 1))
    fi
  done
  [ "$n" = 0 ] || echo "up.sh: removed $n stale Fast DDS shared-memory segment(s)" >&2
}

running() {  # running PIDFILE: its process is alive
  local f=$1
  [ -f "$f" ] || return 1
  local pid
  pid=$(cat "$f")
  case $kind in
    ssh) ssh -o BatchMode=yes "$host" kill -0 "$pid" 2>/dev/null ;;
    *) kill -0 "$pid" 2>/dev/null ;;
  esac
}

start() {  # start NAME COMMAND...: background, pid file, log file (appended)
  local name=$1
  shift
  if running "$pids/$name.pid"; then
    echo "up.sh: $name is already running on $host (pid $(cat "$pids/$name.pid"))" >&2; return 0
  fi
  local log="$logs/$host.$name.log" pid
  printf '\n==== up.sh: %s on %s, %s ====\n' "$name" "$host" "$(date -u '+%F %T UTC')" >>"$log"
  case $kind in
    local) nohup "$@" >>"$log" 2>&1 </dev/null & pid=$! ;;
    netns) nohup ip netns exec "$host" "$@" >>"$log" 2>&1 </dev/null & pid=$! ;;
    ssh)
      pid=$(ssh -o BatchMode=yes "$host" "mkdir -p $(printf '%q' "$logs") && nohup $(printf '%q ' env "${env_vars[@]}" "$@") >>$(printf '%q' "$log") 2>&1 </dev/null & echo \$!") ;;
  esac
  echo "$pid" >"$pids/$name.pid"
  echo "up.sh: started $name on $host (pid $pid, log $log)" >&2
}

# Worker numbers in use on this host (from pid files of running workers), highest last.
worker_numbers() {
  local f
  for f in "$pids"/physics-*.pid; do
    [ -e "$f" ] || continue
    running "$f" || { rm -f "$f"; continue; }
    f=${f##*/physics-}
    echo "${f%.pid}"
  done | sort -n
}

stop_pidfile() {  # stop_pidfile FILE: SIGTERM, up to 10 s, then SIGKILL
  local f=$1 pid deadline=$((SECONDS + 10))
  pid=$(cat "$f")
  case $kind in
    ssh) ssh -o BatchMode=yes "$host" "kill -TERM $pid; for i in \$(seq 100); do kill -0 $pid 2>/dev/null || exit 0; sleep 0.1; done; kill -KILL $pid" || true ;;
    *)
      kill -TERM "$pid" 2>/dev/null || true
      while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.1; done
      kill -KILL "$pid" 2>/dev/null || true ;;
  esac
  rm -f "$f"
}

if [ "$remove" -gt 0 ]; then
  mapfile -t have < <(worker_numbers)
  [ "${#have[@]}" -ge "$remove" ] || { echo "up.sh: $host runs ${#have[@]} worker(s), cannot remove $remove" >&2; exit 1; }
  for i in $(printf '%s\n' "${have[@]}" | tail -n "$remove"); do
    stop_pidfile "$pids/physics-$i.pid"
    echo "up.sh: stopped physics-$host-$i" >&2
  done
  exit 0
fi

clean_stale_shm
expected=()  # the ids imp ps must list before this script returns
if [ "$add" -gt 0 ]; then
  want_gen=0 want_logger=0 want_learner=0
  last=$(worker_numbers | tail -n1)
  first=$(( ${last:-0} + 1 ))
  numbers=$(seq "$first" $((first + add - 1)))
else
  numbers=$(seq 1 "$sims")
fi
if [ "$want_gen" = 1 ]; then
  start generator "$bin/services/generator/imp-generator" "${common[@]}" --id "generator-$host"
  expected+=("generator-$host")
fi
for i in $numbers; do
  start "physics-$i" "$bin/services/physics/imp-physics" "${common[@]}" --id "physics-$host-$i" --slots "$slots"
  expected+=("physics-$host-$i")
done
if [ "$want_logger" = 1 ] && run_on test -x "$bin/services/logger/imp-logger"; then
  start logger "$bin/services/logger/imp-logger" "${common[@]}" --id "logger-$host" --dir "$runs/logs"
  expected+=("logger-$host")
fi

# Wait until imp ps, on that host, lists every service started here.
deadline=$((SECONDS + wait_s))
while [ "${#expected[@]}" -gt 0 ]; do
  listing=$(run_on "$bin/services/cli/imp" ps --json --wait 5 "${common[@]}" 2>/dev/null || true)
  missing=()
  for id in "${expected[@]}"; do
    grep -q "\"id\":\"$id\"" <<<"$listing" || missing+=("$id")
  done
  [ "${#missing[@]}" = 0 ] && break
  if [ $SECONDS -ge $deadline ]; then
    echo "up.sh: after ${wait_s}s imp ps on $host does not list: ${missing[*]}; see $logs/$host.*.log" >&2
    exit 1
  fi
done
echo "up.sh: on $host: ${expected[*]:-nothing new} up" >&2

if [ -n "$experiment" ] && [ "$want_learner" = 1 ]; then
  args=("$experiment" --out "$runs")
  [ -n "$budget" ] && args+=(--budget "$budget")
  if [ "$learners" = 1 ]; then
    [ -n "$seed" ] && args+=(--seed "$seed")
    start learner "$bin/services/learner/imp-learner" "${common[@]}" "${args[@]}" --id "learner-$host"
  else
    # The runs of one experiment at once, on the same workers: seeds S, S+1, ... (S: --seed,
    # else the experiment's own, a plain integer field).
    s0=${seed:-$(sed -n 's/^ *"seed": *\([0-9][0-9]*\).*/\1/p' "$experiment" | head -n1)}
    for k in $(seq 1 "$learners"); do
      start "learner-$k" "$bin/services/learner/imp-learner" "${common[@]}" "${args[@]}" \
        --id "learner-$host-$k" --seed $((${s0:-0} + k - 1))
    done
  fi
fi
