#!/usr/bin/env bash
# deploy/up.sh across hosts (network namespaces on a private bridge): the generator and the
# logger on h1, 2 workers on h2 and 1 on h3 with --workers-only; every id carries its host, so
# imp ps lists five distinct services (before: fixed ids "generator"/"logger" collided across
# hosts and there was no workers-only mode). Then --add-workers 1 on h3 and --remove-workers 1
# on h2 change the running stack, a learner started with up.sh on h1 completes with the
# embedded run's best, logs are appended to on a second start, and down.sh stops everything.
set -euo pipefail
# shellcheck disable=SC2034,SC1091
TEST_NAME=netns_up_hosts
DOMAIN=${IMP_TEST_DOMAIN:-24}
NETNS_HOSTS=3
BUDGET=200
source "$(dirname "$0")/netns_lib.sh"
UP=$REPO_ROOT/deploy/up.sh
DOWN=$REPO_ROOT/deploy/down.sh
STACK=$TMP/stack
export IMP_BUILD_DIR=$IMP_BIN
NETNS_ON_EXIT='"$DOWN" --stack "$STACK" --grace 5 >/dev/null 2>&1'
H1=$(netns_name "$NETNS_PREFIX" 1) H2=$(netns_name "$NETNS_PREFIX" 2) H3=$(netns_name "$NETNS_PREFIX" 3)
up() { "$UP" --stack "$STACK" --runs "$TMP/runs" --domain "$DOMAIN" --wait 40 "$@" >>"$TMP/up.log" 2>&1 || fail "up.sh $* exited $? ($(tail -n 3 "$TMP/up.log"))"; }
ps_ids() {  # the ids imp ps lists, seen from h1
  ip netns exec "$H1" "$CLI_BIN" ps --json --domain "$DOMAIN" 2>/dev/null | grep -o '"id":"[^"]*"' | cut -d'"' -f4 | sort || true
}
expect_ids() {  # the exact sorted list
  local want got
  want=$(printf '%s\n' "$@" | sort)
  got=$(ps_ids)
  [ "$got" = "$want" ] || fail "imp ps lists [$(echo $got)], expected [$(echo $want)]"
}

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

check "up.sh --host: generator + logger on h1, --workers-only 2 on h2 and 1 on h3: five distinct ids"
up --host "$H1" --sims 0
up --host "$H2" --workers-only --sims 2
up --host "$H3" --workers-only --sims 1
expect_ids "generator-$H1" "logger-$H1" "physics-$H2-1" "physics-$H2-2" "physics-$H3-1"

check "--add-workers 1 on h3 and --remove-workers 1 on h2 change the running stack"
up --host "$H3" --add-workers 1
up --host "$H2" --remove-workers 1
expect_ids "generator-$H1" "logger-$H1" "physics-$H2-1" "physics-$H3-1" "physics-$H3-2"

check "a learner started by up.sh on h1 completes with the embedded best"
up --host "$H1" --no-generator --no-logger --sims 0 --experiment "$EXPERIMENT" --budget "$BUDGET"
pid=$(cat "$STACK/pids/$H1/learner.pid")
deadline=$((SECONDS + 60))
while kill -0 "$pid" 2>/dev/null; do
  [ $SECONDS -lt $deadline ] || fail "the learner is still running after 60 s"
  sleep 0.2
done
DIST=$(run_dir "$TMP/runs")
[ -n "$DIST" ] || fail "the learner created no run directory under $TMP/runs"
expect_completed "$DIST" "$BUDGET" "up.sh across hosts"
expect_same_best "$DIST" "$EMB" "up.sh across hosts"

check "logs are appended to: a second start of h3's workers keeps the first one's lines"
"$DOWN" --stack "$STACK" --host "$H3" >>"$TMP/up.log" 2>&1
up --host "$H3" --workers-only --sims 1
n=$(grep -c '^==== up.sh: physics-1 ' "$STACK/logs/$H3.physics-1.log")
[ "$n" = 2 ] || fail "$STACK/logs/$H3.physics-1.log has $n start markers, expected 2 (truncated?)"

check "down.sh stops every service on every host"
"$DOWN" --stack "$STACK" >>"$TMP/up.log" 2>&1
left=$(ps_ids || true)
[ -z "$left" ] || fail "still listed after down.sh: $left"
say "PASS"
