#!/usr/bin/env bash
# Three "hosts" (network namespaces on a private bridge, UDP only) that discover each other
# through one Fast DDS discovery server on h1 at 10.77.0.1:11811 (deploy/discovery-server.sh:
# fast-discovery-server bound to that address only; with `-l ADDR` alone, clients on the
# server's own host were never matched) and nothing else (IMP_DISCOVERY_SERVER, no multicast,
# no peers): imp-generator, imp-logger and imp-learner on h1 (domain D), one imp-physics
# worker on h2 (domain D) and one on h3 on domain D+1 under the same server. Budget 300: the
# best must be bit-identical to the embedded run's; every result in the recording is from the
# h2 worker, none from the other domain's (Fast DDS 2.9's server mixes domains: the DDS layer
# puts each endpoint in the partition imp.domain.<N>); `imp ps` through the server lists each
# domain's worker on its own domain only.
set -euo pipefail
# shellcheck disable=SC2034,SC1091
TEST_NAME=netns_discovery_server
DOMAIN=${IMP_TEST_DOMAIN:-51}
OTHER=$((DOMAIN + 1))
NETNS_HOSTS=3
BUDGET=300
source "$(dirname "$0")/netns_lib.sh"
SERVER_BIN=$(command -v fast-discovery-server || true)
[ -n "$SERVER_BIN" ] || { echo "[$TEST_NAME] SKIP: fast-discovery-server (Debian package fastdds-tools) is not installed"; exit 77; }

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "cluster $NETNS_PREFIX: discovery server on h1; h1 generator + logger + learner (domain $DOMAIN), h2 worker (domain $DOMAIN), h3 worker (domain $OTHER)"
in_host 1 server "$SERVICE_LIMIT" bash "$REPO_ROOT/deploy/discovery-server.sh" --address "$NETNS_SUBNET.1" --port 11811
export IMP_DISCOVERY_SERVER=$NETNS_SUBNET.1:11811
t0=$(now)
host_generator 1 gen-h1
host_logger 1 logger-h1 "$TMP/recording"
host_worker 2 physics-h2 1
in_host 3 physics-other "$SERVICE_LIMIT" "$PHYS_BIN" --id physics-other --domain "$OTHER" --slots 1 --log-level info
host_learner 1 learner "$TMP/dist" --budget "$BUDGET"
expect_learner_matches_embedded "$t0" "through the discovery server"
check "every service went through the server, in its domain's partition"
for s in learner physics-h2 gen-h1 logger-h1; do
  grep -q "discovery server $IMP_DISCOVERY_SERVER, partition imp.domain.$DOMAIN" "$TMP/$s.log" ||
    fail "$s did not use the server with partition imp.domain.$DOMAIN: $(grep -m1 'started on domain' "$TMP/$s.log")"
done
grep -q "discovery server $IMP_DISCOVERY_SERVER, partition imp.domain.$OTHER" "$TMP/physics-other.log" ||
  fail "physics-other did not use the server with partition imp.domain.$OTHER"

check "imp ps through the server: each domain sees its own worker only"
ps_d=$(ip netns exec "$(netns_name "$NETNS_PREFIX" 3)" timeout 30 "$CLI_BIN" ps --domain "$DOMAIN" 2>&1 || true)
ps_o=$(ip netns exec "$(netns_name "$NETNS_PREFIX" 3)" timeout 30 "$CLI_BIN" ps --domain "$OTHER" 2>&1 || true)
grep -q 'physics-h2' <<<"$ps_d" || fail "imp ps --domain $DOMAIN does not list physics-h2: $ps_d"
grep -q 'physics-other' <<<"$ps_d" && fail "imp ps --domain $DOMAIN lists the other domain's worker: $ps_d"
grep -q 'physics-other' <<<"$ps_o" || fail "imp ps --domain $OTHER does not list physics-other: $ps_o"
grep -q 'physics-h2' <<<"$ps_o" && fail "imp ps --domain $OTHER lists domain $DOMAIN's worker: $ps_o"

check "the other domain's worker did no episode of this learner; h2's did them all"
kill -TERM "$(service_pid logger-h1)" 2>/dev/null || true  # flush the recording
wait "${PID_OF[logger-h1]}" 2>/dev/null || true
results() { for f in "$TMP/recording"/*; do "$CLI_BIN" log-read "$f" --topic imp/episode/result; done 2>/dev/null | grep -c "\"worker_id\":\"$1\"" || true; }
n2=$(results physics-h2)
no=$(results physics-other)
[ "$n2" -gt 0 ] || fail "the logger recorded no result from physics-h2"
[ "$no" = 0 ] || fail "the logger recorded $no result(s) from the other domain's worker"
grep -q 'physics-other' "$TMP/learner.log" && fail "the learner's log names the other domain's worker: $(grep -m1 physics-other "$TMP/learner.log")"
say "  physics-h2: $n2 result samples recorded, physics-other: 0"
say "PASS (learner wall time ${T_DIST} s)"
