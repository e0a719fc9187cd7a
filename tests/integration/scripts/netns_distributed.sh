#!/usr/bin/env bash
# Three "hosts" (network namespaces on a private bridge, UDP only): imp-generator, imp-logger
# and imp-learner on h1, one imp-physics worker on h2 and one on h3. Budget 300: the best
# weights and value must be bit-identical to the embedded run's, and both remote workers must
# have sent results (the logger's recording on h1 holds results from each).
# NETNS_DISCOVERY=peers (ctest: integration.netns_distributed_peers): the same with unicast
# discovery peers (IMP_DDS_PEERS) instead of multicast.
set -euo pipefail
# shellcheck disable=SC2034,SC1091
TEST_NAME=netns_distributed
DOMAIN=${IMP_TEST_DOMAIN:-21}
NETNS_HOSTS=3
BUDGET=300
source "$(dirname "$0")/netns_lib.sh"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "cluster $NETNS_PREFIX: h1 generator + logger + learner, h2 and h3 one worker each (domain $DOMAIN, ${NETNS_DISCOVERY:-multicast} discovery)"
t0=$(now)
host_generator 1 gen-h1
host_logger 1 logger-h1 "$TMP/recording"
host_worker 2 physics-h2 1
host_worker 3 physics-h3 1
host_learner 1 learner "$TMP/dist" --budget "$BUDGET"
expect_learner_matches_embedded "$t0" "across hosts"
expect_same_rows "$DIST" "$EMB" "across hosts"
check "each service ran on its host's interface only (UDP, no shared memory)"
expect_network learner 10.77.0.1
expect_network physics-h2 10.77.0.2
expect_network physics-h3 10.77.0.3
check "both remote workers did episodes"
kill -TERM "$(service_pid logger-h1)" 2>/dev/null || true  # flush the recording
wait "${PID_OF[logger-h1]}" 2>/dev/null || true
for w in physics-h2 physics-h3; do
  n=$(for f in "$TMP/recording"/*; do "$CLI_BIN" log-read "$f" --topic imp/episode/result; done 2>/dev/null | grep -c "\"worker_id\":\"$w\"" || true)
  [ "$n" -gt 0 ] || fail "the logger recorded no result from $w"
  say "  $w: $n results in the recording"
done
expect_only_own_requests physics-h2 physics-h3
say "PASS (learner wall time ${T_DIST} s)"
