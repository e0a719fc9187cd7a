#!/usr/bin/env bash
# DDS-Security across "hosts" (network namespaces on a private bridge, UDP only): imp-generator
# and imp-learner on h1, one imp-physics worker on h2 whose link has 20 ms delay and 2 % loss
# each way, every service with its own identity of a fresh keystore
# (deploy/security/make-keystore.sh). The run completes with the embedded run's best, bit for
# bit, and every service says it ran secured on its host's interface. On a network interface
# unsecured participants limit their datagrams to the MTU (docs/deployment.md); secured ones
# must not, since Fast DDS 2.9 does not fragment the authentication handshake ("Cannot
# serialize ParticipantGenericMessage": no participant authenticated when they did).
set -euo pipefail
# shellcheck disable=SC2034,SC1091
TEST_NAME=netns_secure
DOMAIN=${IMP_TEST_DOMAIN:-26}
NETNS_HOSTS=2
BUDGET=120
source "$(dirname "$0")/netns_lib.sh"

command -v openssl >/dev/null || fail "openssl is not installed (deploy/setup.sh installs it)"
say "keystore: one identity each for gen-h1, physics-h2 and learner"
"$REPO_ROOT/deploy/security/make-keystore.sh" --out "$TMP/keystore" --no-defaults \
  --identity gen-h1=generator --identity physics-h2=worker --identity learner=learner \
  >"$TMP/keystore.log" 2>&1 || fail "make-keystore.sh failed: $(tail -n 3 "$TMP/keystore.log")"
export IMP_DDS_SECURITY=$TMP/keystore

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

netns_link "$NETNS_PREFIX" 2 impair --delay 20 --loss 2 || fail "cannot impair host 2's link (status $?)"
t0=$(now)
host_generator 1 gen-h1
host_worker 2 physics-h2 1
host_learner 1 learner "$TMP/dist" --budget "$BUDGET"
expect_learner_matches_embedded "$t0" "secured, across hosts"
check "each service ran secured on its host's interface"
for s in learner:10.77.0.1 physics-h2:10.77.0.2; do
  expect_network "${s%%:*}" "${s#*:}"
  grep -q "DDS-Security as ${s%%:*}" "$TMP/${s%%:*}.log" ||
    fail "${s%%:*} did not run secured: $(grep -m1 'started on domain' "$TMP/${s%%:*}.log")"
done
if grep -q "datagrams of at most" "$TMP/physics-h2.log"; then
  fail "physics-h2 limited its datagrams although secured: $(grep -m1 'started on domain' "$TMP/physics-h2.log")"
fi
if grep -l "Cannot serialize" "$TMP"/*.log >/dev/null 2>&1; then
  fail "the middleware could not serialize a message: $(grep -h -m1 'Cannot serialize' "$TMP"/*.log)"
fi
say "PASS (learner wall time ${T_DIST} s)"
