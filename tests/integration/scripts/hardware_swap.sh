#!/usr/bin/env bash
# The swap (issue 8 item 5): the same experiment file (deploy/experiments/real-arm-short.json,
# the OpenMANIPULATOR-X scene without partner, 0.75 s episodes, budget 8) learns once with
# imp-physics as the worker and once with imp-arm-bridge --worker driving imp-arm-emulator's
# servos on a pty, with the same learner command line. Both must complete; every candidate
# both runs evaluated (the objective: the mean joint tracking RMSE) and the best values must
# agree within REL x the simulator's value + ABS, ABS = 0.77 mrad = half a position tick
# (2 pi / 4096 / 2), what the position quantisation alone can shift a joint's error by, which
# dominates once the tracking error itself nears a tick (the stiff candidates); and the first
# candidate (both learners' common start, moderate gains, an error well above a tick) within
# FIRST_REL. Why they differ at all: the hardware episode
# runs in real time through the bridge (the servo's own PD on positions quantised to 1/4096
# turn and currents to 2.69 mA, a target held per 10 ms cycle instead of the simulator's
# first-order hold, gains through the bridge's rate limit) -- docs/arm-bridge.md, "Learning on
# the arm", gives the measured gap.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN/EXPERIMENT are read by common.sh
TEST_NAME=hardware_swap
DOMAIN=${IMP_TEST_DOMAIN:-71}
REPO=$(cd "$(dirname "$0")/../../.." && pwd)
export IMP_EXPERIMENT=$REPO/deploy/experiments/real-arm-short.json
BUDGET=8
REL=${IMP_SWAP_REL:-0.15}
ABS=0.000767
FIRST_REL=0.05
LEARNER_LIMIT=75
SERVICE_LIMIT=85
source "$(dirname "$0")/common.sh"
EXPERIMENT_NAME=real-arm-short
require_arm_binaries
ARM_SCENE=$REPO/deploy/scenes/openmanipulator-x.json
ARM_CONFIG=$TMP/openmanipulator-x.json
loaded_machine_arm_config "$ARM_CONFIG"
# The learner's options, identical in both runs: one candidate ahead at most (a real arm runs
# one episode at a time; speculation would cost real seconds).
LEARNER_ARGS=(--queue-ahead 0)

stop_service() { # NAME: SIGTERM and wait (bounded by its timeout wrapper)
  kill -TERM "${PID_OF[$1]}" 2>/dev/null || true
  wait "${PID_OF[$1]}" 2>/dev/null || true
}

say "1/2 simulator: imp-generator + imp-physics + imp-learner on domain $DOMAIN"
t0=$(now)
start_generator gen1
start_worker sim1 1
start_learner learner "$TMP/sim" "${LEARNER_ARGS[@]}"
check "simulated run: learner exits 0"
wait_exit learner
T_SIM=$(elapsed "$t0")
stop_service sim1
stop_service gen1
SIM=$(run_dir "$TMP/sim")
[ -n "$SIM" ] || fail "the simulated run created no run directory"
expect_completed "$SIM" "$BUDGET" "simulator"

DOMAIN=$((DOMAIN + 1))
say "2/2 hardware: imp-arm-emulator (pty) + imp-arm-bridge --worker + imp-generator + imp-learner on domain $DOMAIN"
t0=$(now)
start_arm_emulator emulator "$SERVICE_LIMIT" --scene "$ARM_SCENE" --ids 1,2,3 --return-delay-us 0
start_bg bridge "$SERVICE_LIMIT" "$BRIDGE_BIN" --arm-config "$ARM_CONFIG" --device "$EMU_PTY" \
  --worker --scene "$ARM_SCENE" --id hw1 --domain "$DOMAIN" --log-level info
start_generator gen2
WAIT_ROWS_LEARNER=learner2
start_learner learner2 "$TMP/hw" "${LEARNER_ARGS[@]}"
check "hardware run: learner exits 0"
wait_exit learner2
T_HW=$(elapsed "$t0")
HW=$(run_dir "$TMP/hw")
[ -n "$HW" ] || fail "the hardware run created no run directory"
expect_completed "$HW" "$BUDGET" "hardware"
check "the hardware worker announced kind hardware and ran the episodes"
grep -q "episode worker (kind hardware, 1 slot)" "$TMP/bridge.log" || fail "imp-arm-bridge did not start as a hardware worker"
EPISODES=$(grep -c "status 0, value" "$TMP/bridge.log" || true)
[ "$EPISODES" -ge "$BUDGET" ] || fail "imp-arm-bridge ran $EPISODES episodes, expected at least $BUDGET"
stop_service bridge
stop_service gen2
stop_service emulator

# Per candidate: the value in each run, matched by weights (w0, w1, ...).
values() { # CSV: "weights value" per committed row
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) { if ($i == "value") v = i; if ($i ~ /^w[0-9]+$/) w[++n] = i; if ($i == "committed") c = i }; next }
           c && $c != 1 { next }
           { key = ""; for (k = 1; k <= n; ++k) key = key $w[k] ";"; print key, $v }' "$1"
}
values "$SIM/evaluations.csv" | sort >"$TMP/sim.values"
values "$HW/evaluations.csv" | sort >"$TMP/hw.values"
join "$TMP/sim.values" "$TMP/hw.values" >"$TMP/both.values"
COMMON=$(wc -l <"$TMP/both.values")
check "candidates evaluated in both runs: $COMMON (at least the first)"
[ "$COMMON" -ge 1 ] || fail "no candidate was evaluated in both runs"
# used: |hardware - sim| as a fraction of the tolerance REL x sim + ABS (<= 1 passes)
read -r WORST MEAN < <(awk -v r="$REL" -v a="$ABS" '{ d = $3 - $2; if (d < 0) d = -d; u = d / (r * $2 + a); s += u; if (u > m) m = u }
  END { printf "%.3f %.3f\n", m, s / NR }' "$TMP/both.values")
say "  per candidate: |hardware - sim| / ($REL sim + $ABS): worst $WORST, mean $MEAN over $COMMON candidates"
awk '{ printf "    sim %.6g  hardware %.6g  (%+.1f%%, %+.3f mrad)\n", $2, $3, 100 * ($3 - $2) / $2, 1000 * ($3 - $2) }' "$TMP/both.values"
awk -v w="$WORST" 'BEGIN { exit !(w <= 1) }' ||
  fail "a candidate's value differs between simulator and hardware by more than $REL x sim + $ABS ($WORST of it)"
# The first committed evaluation of each run: the same weights (DHC's start).
first_of() { awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) { if ($i == "value") v = i; if ($i == "committed") c = i }; next }
                      c && $c != 1 { next } { print $v; exit }' "$1"; }
F_SIM=$(first_of "$SIM/evaluations.csv")
F_HW=$(first_of "$HW/evaluations.csv")
F_REL=$(awk -v a="$F_SIM" -v b="$F_HW" 'BEGIN { d = (b - a) / a; if (d < 0) d = -d; printf "%.4f", d }')
check "the first candidate agrees within $FIRST_REL: simulator $F_SIM, hardware $F_HW (relative $F_REL)"
awk -v w="$F_REL" -v t="$FIRST_REL" 'BEGIN { exit !(w <= t) }' || fail "the first candidate differs by $F_REL"
best() { sed -n 's/^ *"value": \([-0-9.e+]*\),\{0,1\}$/\1/p' "$1/best.json" | head -n1; }
B_SIM=$(best "$SIM")
B_HW=$(best "$HW")
USED=$(awk -v a="$B_SIM" -v b="$B_HW" -v r="$REL" -v t="$ABS" 'BEGIN { d = b - a; if (d < 0) d = -d; printf "%.3f", d / (r * a + t) }')
check "best values agree within $REL x sim + $ABS: simulator $B_SIM, hardware $B_HW ($USED of the tolerance)"
awk -v w="$USED" 'BEGIN { exit !(w <= 1) }' || fail "best values differ by $USED of the tolerance"
say "PASS (simulated run ${T_SIM} s, hardware run ${T_HW} s incl. start-up; $EPISODES hardware episodes)"
