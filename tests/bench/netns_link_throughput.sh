#!/usr/bin/env bash
# Benchmark (not a test): committed episodes per second of a learning run across "hosts" when
# the worker's link is clean and when it has DELAY_MS delay and LOSS_PCT % loss each way (issue
# 7: 20 ms + 2 %, target >= 0.8x the clean link's rate). A cluster of network namespaces
# (deploy/netns/lib.sh, UDP only, IMP_DDS_INTERFACE=10.77.0.0/24): h1 runs imp-generator and
# imp-learner, h2 one imp-physics worker (1 slot), h3 nothing. The impairment is netem where the
# kernel has it, else imp-link-emulator (user space, tools/netns/), on h2's link only. For each
# experiment (default: configuration 1 with DHC and with CMA-ES) and each link, fresh services
# and one learner run of --budget evaluations; the rates are the learner's summary's
# evaluations_per_s_after_first_request (the steady state: start-up, discovery and the
# trajectory excluded) and evaluations_per_s_last_process (the whole learner process).
# --learners K runs K learners at once on h1 (seeds 1..K, each its own run), sharing the worker:
# the rate is then the stack's, all their committed episodes over the union of their windows
# from the first request (first_request_unix_s .. ended_unix_s of their summaries), and over
# their whole processes (a learner's start to the last one's end).
# Root only (skips with a message otherwise); every process is bounded by `timeout`.
#   tests/bench/netns_link_throughput.sh [--budget N] [--experiment FILE]... [--bin BUILD_DIR]
#                                        [--domain D] [--delay MS] [--loss PCT] [--learner-flag F]...
#                                        [--learners K]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
budget=600 bin="$here/build" domain=47 delay=20 loss=2 nlearners=1
experiments=() learner_flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --budget) budget=${2:?}; shift ;;
    --experiment) experiments+=("${2:?}"); shift ;;
    --bin) bin=${2:?}; shift ;;
    --domain) domain=${2:?}; shift ;;
    --delay) delay=${2:?}; shift ;;
    --loss) loss=${2:?}; shift ;;
    --learner-flag) learner_flags+=("${2:?}"); shift ;;
    --learners) nlearners=${2:?}; shift ;;
    -h|--help) sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "netns_link_throughput.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
[[ "$nlearners" =~ ^[0-9]+$ ]] && [ "$nlearners" -ge 1 ] && [ "$nlearners" -le 32 ] ||
  { echo "netns_link_throughput.sh: --learners expects a number from 1 to 32, got '$nlearners'" >&2; exit 2; }
seed_flag=""; [ "$nlearners" = 1 ] || seed_flag=1  # one learner keeps the experiment's seed
[ ${#experiments[@]} -gt 0 ] ||
  experiments=("$here/deploy/experiments/config1-kp.json" "$here/deploy/experiments/config1-kp-cmaes.json")
# shellcheck disable=SC1091
source "$here/deploy/netns/lib.sh"
if [ "$(id -u)" != 0 ]; then echo "netns_link_throughput.sh: SKIP: needs root (network namespaces)"; exit 0; fi
if ! why=$(netns_check 2>&1); then echo "netns_link_throughput.sh: SKIP: $why"; exit 0; fi
export IMP_BIN=${IMP_BIN:-$bin}
gen=$bin/services/generator/imp-generator phys=$bin/services/physics/imp-physics
learner=$bin/services/learner/imp-learner
for b in "$gen" "$phys" "$learner"; do
  [ -x "$b" ] || { echo "netns_link_throughput.sh: missing $b (--bin BUILD_DIR)" >&2; exit 1; }
done

prefix="impb$$"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/imp-netns-bench.XXXXXX")
pids=()
stop_services() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
}
cleanup() {
  set +e; stop_services; netns_destroy "$prefix"
  if [ -n "${NETNS_BENCH_KEEP:-}" ]; then echo "netns_link_throughput.sh: kept $tmp" >&2; else rm -rf "$tmp"; fi
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
netns_create "$prefix" 3
export IMP_DDS_INTERFACE=$NETNS_SUBNET.0/24
h() { netns_name "$prefix" "$1"; }
field() { grep "\"$1\"" "$2" | head -1 | sed 's/.*: *//; s/,$//'; }

if netns_have_netem "$prefix" 2; then how="netem"; else how="imp-link-emulator, user space: this kernel has no netem"; fi

# run_one EXPERIMENT TAG: sets R_AFTER R_WHOLE R_RESENT R_WALL (in this shell, so that the EXIT
# trap knows the services' pids while they run).
run_one() {
  local experiment=$1 tag=$2 t0 rc=0
  timeout -k 5 900 ip netns exec "$(h 1)" "$gen" --id gen-h1 --domain "$domain" --log-level warn \
    >"$tmp/$tag.gen.log" 2>&1 &
  pids+=($!)
  timeout -k 5 900 ip netns exec "$(h 2)" "$phys" --id physics-h2 --domain "$domain" --slots 1 \
    --log-level warn >"$tmp/$tag.phys.log" 2>&1 &
  pids+=($!)
  sleep 1
  t0=$(date +%s.%N)
  # Learner k's files are $tag.k.*; with several, learner k runs seed k (one run each).
  local k lpids=() failed=""
  for k in $(seq 1 "$nlearners"); do
    timeout -k 5 600 ip netns exec "$(h 1)" "$learner" "$experiment" --budget "$budget" \
      ${seed_flag:+--seed "$k"} --domain "$domain" --out "$tmp/$tag.$k" --log-level warn \
      ${learner_flags[@]+"${learner_flags[@]}"} >"$tmp/$tag.$k.json" 2>"$tmp/$tag.$k.log" &
    lpids+=($!)
  done
  for k in "${!lpids[@]}"; do
    wait "${lpids[$k]}" || { rc=$?; failed=${failed:-$((k + 1))}; }
  done
  local wall
  wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  stop_services
  R_WALL=$wall R_AFTER=- R_WHOLE=- R_RESENT=-
  if [ "$rc" != 0 ]; then
    echo "netns_link_throughput.sh: learner $failed ($tag) exited with status $rc; its log:" >&2
    tail -n 20 "$tmp/$tag.$failed.log" >&2
    return 0
  fi
  if [ "$nlearners" = 1 ]; then
    R_AFTER=$(field evaluations_per_s_after_first_request "$tmp/$tag.1.json")
    R_WHOLE=$(field evaluations_per_s_last_process "$tmp/$tag.1.json")
    R_RESENT=$(field sent_again "$tmp/$tag.1.json")
    return 0
  fi
  # The stack's rate: all committed episodes over the union of the learners' windows (one line
  # per learner: first request, end, evaluations, sent again).
  local rates
  rates=$(for k in $(seq 1 "$nlearners"); do
            j="$tmp/$tag.$k.json"
            echo "$(field first_request_unix_s "$j") $(field ended_unix_s "$j") $(field evaluations "$j") $(field sent_again "$j")"
          done | awk -v w="$wall" '
            NR == 1 || $1 < first { first = $1 } NR == 1 || $2 > last { last = $2 }
            { total += $3; resent += $4 }
            END { printf "%s %s %d\n", (last > first ? total / (last - first) : 0), (w > 0 ? total / w : 0), resent }')
  read -r R_AFTER R_WHOLE R_RESENT <<<"$rates"
}

rtt() {  # min/avg ping round trip h1 -> h2 in ms (ping, when installed)
  command -v ping >/dev/null || { echo "(ping not installed)"; return 0; }
  ip netns exec "$(h 1)" ping -n -c 10 -i 0.2 -W 2 -q "$NETNS_SUBNET.2" 2>/dev/null |
    sed -n 's|^rtt min/avg/max/mdev = \([0-9.]*\)/\([0-9.]*\)/.*|min \1 ms, avg \2 ms|p'
}

rows=() notes=()
rtt_clean=$(rtt)
for e in "${experiments[@]}"; do
  name=$(basename "$e" .json)
  algo=$(grep -o '"algorithm": *"[a-z_0-9]*"' "$e" | head -1 | sed 's/.*"\([^"]*\)"$/\1/')
  netns_link "$prefix" 2 restore
  run_one "$e" "$name-clean"
  c_after=$R_AFTER c_whole=$R_WHOLE c_resent=$R_RESENT c_wall=$R_WALL
  netns_link "$prefix" 2 impair --delay "$delay" --loss "$loss"
  rtt_impaired=$(rtt)
  run_one "$e" "$name-impaired"
  i_after=$R_AFTER i_whole=$R_WHOLE i_resent=$R_RESENT i_wall=$R_WALL
  counters=$(netns_link_counters "$prefix" 2)
  drops=$(netns_link_drops "$prefix" 2)
  netns_link "$prefix" 2 restore
  rows+=("$(awk -v n="$name ($algo)" -v ca="$c_after" -v cw="$c_whole" -v ia="$i_after" -v iw="$i_whole" \
              -v cr="$c_resent" -v ir="$i_resent" -v ct="$c_wall" -v it="$i_wall" '
    function r(a, b) { return (a + 0 > 0 && b + 0 > 0) ? sprintf("%.2f", a / b) : "-" }
    function f(x) { return x == "-" ? "-" : sprintf("%.1f", x) }
    BEGIN { printf "| %s | %s / %s | %s / %s | %s | %s | %s / %s | %s / %s |", n, f(ca), f(cw), f(ia), f(iw),
            r(ia, ca), r(iw, cw), cr, ir, ct, it }')")
  notes+=("$name, impaired run: ping h1 -> h2 $rtt_impaired; link drops $drops${counters:+; emulator: $counters}")
done

printf 'netns link throughput: h1 imp-generator + %s imp-learner, h2 one imp-physics worker (1 slot), budget %s each, %s cores\n' "$nlearners" "$budget" "$(nproc)"
printf "impaired = h2's link with %s ms delay and %s %% loss each way (%s); clean ping h1 -> h2: %s\n\n" "$delay" "$loss" "$how" "$rtt_clean"
printf '| experiment | clean: committed episodes/s, from the first request / whole run | impaired: the same | ratio impaired/clean from the first request (target >= 0.8) | ratio, whole run | requests sent again, clean / impaired | learner wall time (s), clean / impaired |\n'
printf '|---|---|---|---|---|---|---|\n'
printf '%s\n' "${rows[@]}"
echo
printf '%s\n' "${notes[@]}"
