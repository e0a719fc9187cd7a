#!/usr/bin/env bash
# Benchmark (not a test): what DDS-Security costs (docs/security.md). Side by side, security
# off and on (IMP_DDS_SECURITY with a keystore made here by deploy/security/make-keystore.sh:
# authentication, access control, every RTPS message signed, data and discovery encrypted):
#   - round trip of a zero-step episode (dds_round_trip_bench: bare ping-pong and imp-physics);
#   - committed episodes/s of a learning run with 1 worker (and with N, --workers N), against the
#     embedded run (imp learn), and the learner's CPU per committed episode.
# Ratios on/off are printed. Each configuration runs once, in turn, on the same machine.
#   tests/bench/dds_security_cost.sh [--budget N] [--pings N] [--workers N] [--experiment FILE]
#                                    [--bin BUILD_DIR] [--domain D]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
budget=1500 pings=300 workers=1 experiment="$here/deploy/experiments/config1-kp.json"
bin="$here/build" domain=151
while [ $# -gt 0 ]; do
  case "$1" in
    --budget) budget=${2:?}; shift ;;
    --pings) pings=${2:?}; shift ;;
    --workers) workers=${2:?}; shift ;;
    --experiment) experiment=${2:?}; shift ;;
    --bin) bin=${2:?}; shift ;;
    --domain) domain=${2:?}; shift ;;
    -h|--help) sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "dds_security_cost.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done
for b in services/cli/imp services/learner/imp-learner services/physics/imp-physics \
         services/generator/imp-generator tests/bench/dds_round_trip_bench; do
  [ -x "$bin/$b" ] || { echo "dds_security_cost.sh: $bin/$b missing (build it)" >&2; exit 2; }
done
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
field() { grep "\"$1\"" "$2" | head -1 | sed 's/.*: *//; s/,$//'; }

ids=(--identity echo=worker --identity bench-learner=learner --identity bench-worker=worker
     --identity gen=generator --identity learner=learner)
for i in $(seq 1 "$workers"); do ids+=(--identity "w$i=worker"); done
"$here/deploy/security/make-keystore.sh" --out "$tmp/ks" --no-defaults --days 2 "${ids[@]}" 2>/dev/null

# round_trip -> "bare_median ours_median" (security as in the environment)
round_trip() {
  "$bin/tests/bench/dds_round_trip_bench" --pings "$pings" --domain "$1" \
    --physics "$bin/services/physics/imp-physics" >"$tmp/rt.txt" 2>"$tmp/rt.log"
  echo "$(grep '^| bare' "$tmp/rt.txt" | cut -d'|' -f3) $(grep '^| imp-physics' "$tmp/rt.txt" | cut -d'|' -f3)"
}
# run_stack WORKERS DOMAIN TAG -> "rate cpu_us rows"
run_stack() {
  local n=$1 d=$2 tag=$3
  pids=()
  timeout -k 5 300 "$bin/services/generator/imp-generator" --id gen --domain "$d" --log-level warn 2>/dev/null & pids+=($!)
  for i in $(seq 1 "$n"); do
    timeout -k 5 300 "$bin/services/physics/imp-physics" --domain "$d" --id "w$i" --log-level warn 2>/dev/null & pids+=($!)
  done
  sleep 1
  timeout -k 5 300 "$bin/services/learner/imp-learner" "$experiment" --id learner --budget "$budget" \
    --domain "$d" --out "$tmp/$tag" --log-level warn >"$tmp/$tag.json" 2>"$tmp/$tag.log"
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  local rows
  rows=$(($(wc -l < "$(ls -d "$tmp/$tag"/*/ | head -1)evaluations.csv") - 1))
  echo "$(field evaluations_per_s_last_process "$tmp/$tag.json") $(field learner_cpu_us_per_evaluation "$tmp/$tag.json") $rows"
}

"$bin/services/cli/imp" learn "$experiment" --budget "$budget" --out "$tmp/embedded" --quiet >"$tmp/embedded.json" 2>/dev/null
embedded=$(field evaluations_per_s_last_process "$tmp/embedded.json")

unset IMP_DDS_SECURITY IMP_DDS_IDENTITY
read -r bare_off ours_off <<<"$(round_trip "$domain")"
read -r one_off cpu1_off rows1_off <<<"$(run_stack 1 $((domain + 1)) off1)"
if [ "$workers" -gt 1 ]; then read -r n_off cpun_off rowsn_off <<<"$(run_stack "$workers" $((domain + 2)) offn)"; fi
export IMP_DDS_SECURITY=$tmp/ks
read -r bare_on ours_on <<<"$(round_trip $((domain + 3)))"
read -r one_on cpu1_on rows1_on <<<"$(run_stack 1 $((domain + 4)) on1)"
if [ "$workers" -gt 1 ]; then read -r n_on cpun_on rowsn_on <<<"$(run_stack "$workers" $((domain + 5)) onn)"; fi
unset IMP_DDS_SECURITY

printf '%s, budget %s, %s pings, %s cores\n\n' "$(basename "$experiment")" "$budget" "$pings" "$(nproc)"
printf '| measure | security off | security on | on / off |\n|---|---|---|---|\n'
row() { awk -v n="$1" -v a="$2" -v b="$3" -v f="$4" 'BEGIN { printf "| %s | " f " | " f " | %.2f |\n", n, a, b, b / a }'; }
row "round trip, bare ping-pong, median (us)" "$bare_off" "$bare_on" "%.1f"
row "round trip, imp-physics, median (us)" "$ours_off" "$ours_on" "%.1f"
row "committed episodes/s, 1 worker" "$one_off" "$one_on" "%.1f"
row "learner CPU per committed episode, 1 worker (us)" "$cpu1_off" "$cpu1_on" "%.0f"
row "episodes run / committed, 1 worker" "$(awk -v r="$rows1_off" -v b="$budget" 'BEGIN{print r/b}')" \
    "$(awk -v r="$rows1_on" -v b="$budget" 'BEGIN{print r/b}')" "%.2f"
if [ "$workers" -gt 1 ]; then
  row "committed episodes/s, $workers workers" "$n_off" "$n_on" "%.1f"
  row "learner CPU per committed episode, $workers workers (us)" "$cpun_off" "$cpun_on" "%.0f"
fi
awk -v e="$embedded" -v a="$one_off" -v b="$one_on" 'BEGIN { printf "\nembedded (imp learn): %.1f committed episodes/s; 1 worker / embedded: off %.2f, on %.2f\n", e, a / e, b / e }'
