#!/usr/bin/env bash
# Instructions per physics step of each physics_bench engine, from valgrind's callgrind.
# Instruction counts do not depend on the machine's load, so they are repeatable where wall
# times are not. For each engine the bench runs twice under callgrind (--callgrind: one pass,
# no warm-up, no checks), with N and 2N episodes; the difference of the total Ir cancels the
# start-up (scene loading, world or model creation, valgrind's own start):
#     Ir/step = (Ir(2N) - Ir(N)) / (physics steps(2N) - physics steps(N))
# and that includes the per-episode reset (well under 0.1% of an episode).
#
# Usage: tests/bench/callgrind_physics.sh [path/to/physics_bench]
#   env: N (episodes, default 5), ENGINES (default "ours bare direct mujoco mujoco_nc"),
#        KEEP=dir (keep the callgrind.out files there, for callgrind_annotate)
# Takes about a minute on a 2-core machine with N=5.
set -euo pipefail

bench=${1:-build/tests/bench/physics_bench}
n=${N:-5}
engines=${ENGINES:-"ours bare direct mujoco mujoco_nc"}
if [[ ! -x $bench ]]; then
  echo "no executable $bench (build it: cmake --build build --target physics_bench)" >&2
  exit 2
fi
command -v valgrind >/dev/null || { echo "valgrind not found" >&2; exit 2; }

out=${KEEP:-$(mktemp -d)}
mkdir -p "$out"
[[ -n ${KEEP:-} ]] || trap 'rm -rf "$out"' EXIT

# total Ir of one run: the "summary:" line of the callgrind output file ("totals:" if absent)
total_ir() {
  local f=$1 v
  v=$(awk '/^summary:/ {print $2; exit}' "$f")
  [[ -n $v ]] || v=$(awk '/^totals:/ {print $2; exit}' "$f")
  echo "$v"
}

declare -A per_step
printf '%-9s %16s %16s %14s\n' engine "Ir(N=$n)" "Ir(N=$((2 * n)))" "Ir/step"
for e in $engines; do
  irs=()
  steps=()
  for m in "$n" $((2 * n)); do
    f="$out/callgrind.$e.$m.out"
    log=$(valgrind --tool=callgrind --callgrind-out-file="$f" \
            "$bench" --only "$e" --callgrind --episodes "$m" 2>/dev/null)
    if ! grep -q "episodes (" <<<"$log"; then
      echo "$e: the bench did not run: $log" >&2
      continue 2
    fi
    irs+=("$(total_ir "$f")")
    steps+=("$(sed -n 's/.*episodes (\([0-9]*\) physics steps).*/\1/p' <<<"$log")")
  done
  per_step[$e]=$(awk -v a="${irs[0]}" -v b="${irs[1]}" -v s="${steps[0]}" -v t="${steps[1]}" \
                   'BEGIN { printf "%.0f", (b - a) / (t - s) }')
  printf '%-9s %16s %16s %14s\n' "$e" "${irs[0]}" "${irs[1]}" "${per_step[$e]}"
done

ratio() {
  local a=${per_step[$1]:-} b=${per_step[$2]:-}
  [[ -n $a && -n $b ]] && awk -v a="$a" -v b="$b" -v w="$1/$2" 'BEGIN { printf "%-16s %.3f\n", w, a / b }'
  return 0
}
echo "ratios of Ir/step:"
ratio ours bare
ratio ours mujoco
ratio bare mujoco
ratio ours mujoco_nc
ratio direct mujoco
ratio direct mujoco_nc
echo "(reference for this arm at dt 1/240, PHYSICS-PITFALLS.md: mujoco 20.3k, bare Bullet 28.2k)"
[[ -n ${KEEP:-} ]] && echo "callgrind files kept in $out (callgrind_annotate $out/callgrind.ours.$((2 * n)).out)"
exit 0
