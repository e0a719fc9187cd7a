#!/usr/bin/env bash
# A secured stack (IMP_DDS_SECURITY: generator, 2 workers, learner, each with its own
# certificate from deploy/security/make-keystore.sh) learns while rogue participants
# (tests/security/rogue.cpp) attack it:
#   (a) one without a certificate, and one whose certificate comes from another CA, listen to
#       every topic: they match no writer and receive 0 samples (a rogue with a valid observer
#       certificate, listening the same way, receives samples: the listener works). They do
#       see the participants' announcements (SPDP), which DDS-Security sends in the clear;
#   (b) one with a valid logger certificate and (c) one with a valid learner certificate try
#       to answer the requests addressed to worker w1: Fast DDS refuses them the result writer;
#   (c) a genuine worker's certificate (w3) answers as w1 and announces itself as w1: it may
#       write results, and does, but the learner refuses every such result and status (the
#       result's sender is not the participant whose certificate says w1);
#   (d) a worker certificate tries to answer the trajectory request: the writer is refused;
#   (e) a revoked certificate (make-keystore.sh --revoke, an observer identity like the control
#       of (a)), used from a copy of the keystore taken before the revocation (the thief's),
#       listens: 0 writers matched, 0 samples; started from the current keystore it cannot
#       even create its participant (exit 2).
# The learner must complete with the embedded run's best weights and value, and its summary
# must count the refused results (so the forgeries did reach it). Also: a keystore that is
# missing, an identity it does not have, or an identity holding another subject's
# permissions is a configuration error (exit 2) naming it.
set -euo pipefail
# shellcheck disable=SC2034,SC1091  # TEST_NAME/DOMAIN are read by common.sh
TEST_NAME=security_rogues
DOMAIN=${IMP_TEST_DOMAIN:-141}
BUDGET=600
ROGUE_S=60  # an upper bound: they are stopped (SIGTERM) once the learner has finished
source "$(dirname "$0")/common.sh"
ROGUE=${IMP_ROGUE:-$IMP_BIN/tests/security/imp-rogue}
KEYSTORE_SH=$REPO_ROOT/deploy/security/make-keystore.sh
[ -x "$ROGUE" ] || fail "missing $ROGUE (build target imp-rogue)"
command -v openssl >/dev/null || { echo "[$TEST_NAME] SKIP: openssl not installed"; exit 77; }

say "keystore: a CA and the identities gen, w1, w2, w3 (worker), learner, spy-logger, spy-learner, spy-observer"
KS=$TMP/keystore
"$KEYSTORE_SH" --out "$KS" --no-defaults --days 2 \
  --identity gen=generator --identity w1=worker --identity w2=worker --identity w3=worker \
  --identity learner=learner --identity spy-logger=logger --identity spy-learner=learner \
  --identity spy-observer=observer --identity spy-revoked=observer 2>"$TMP/keystore.log" ||
  fail "make-keystore.sh failed: $(cat "$TMP/keystore.log")"
cp -r "$KS" "$TMP/stolen"  # spy-revoked's copy, with the CRL of before its revocation (empty)
"$KEYSTORE_SH" --out "$KS" --no-defaults --revoke spy-revoked 2>>"$TMP/keystore.log" ||
  fail "make-keystore.sh --revoke failed: $(tail -n1 "$TMP/keystore.log")"
"$KEYSTORE_SH" --out "$TMP/other-ca" --no-defaults --days 2 --identity outsider=operator \
  2>>"$TMP/keystore.log" || fail "make-keystore.sh (other CA) failed"

check "a missing keystore or identity is a configuration error (exit 2) naming it"
rc=0; IMP_DDS_SECURITY=$TMP/nowhere "$PHYS_BIN" --id w1 --domain "$DOMAIN" 2>"$TMP/err1.log" || rc=$?
[ "$rc" = 2 ] && grep -q "nowhere" "$TMP/err1.log" || fail "missing keystore: exit $rc, $(cat "$TMP/err1.log")"
rc=0; IMP_DDS_SECURITY=$KS "$PHYS_BIN" --id nobody --domain "$DOMAIN" 2>"$TMP/err2.log" || rc=$?
[ "$rc" = 2 ] && grep -q "no identity for 'nobody'" "$TMP/err2.log" || fail "unknown identity: exit $rc, $(cat "$TMP/err2.log")"
say "  $(head -c 200 "$TMP/err2.log")"
check "an identity whose permissions are another subject's is refused by Fast DDS: exit 2, naming it"
mkdir -p "$KS/identities/swapped"
cp "$KS/identities/spy-logger/cert.pem" "$KS/identities/spy-logger/key.pem" "$KS/identities/swapped/"
cp "$KS/identities/w1/permissions.p7s" "$KS/identities/swapped/"
rc=0; IMP_DDS_SECURITY=$KS "$PHYS_BIN" --id swapped --domain "$DOMAIN" >"$TMP/err3.out" 2>"$TMP/err3.log" || rc=$?
[ "$rc" = 2 ] && grep -q "identity 'swapped'" "$TMP/err3.log" || fail "swapped permissions: exit $rc, $(tail -n2 "$TMP/err3.log")"
check "a revoked identity, with the keystore's current CRL, cannot create its participant: exit 2"
rc=0; IMP_DDS_SECURITY=$KS timeout 20 "$PHYS_BIN" --id spy-revoked --domain "$DOMAIN" >"$TMP/err4.out" 2>"$TMP/err4.log" || rc=$?
[ "$rc" = 2 ] && grep -q "identity 'spy-revoked'" "$TMP/err4.log" || fail "revoked identity: exit $rc, $(tail -n2 "$TMP/err4.log")"

say "embedded reference: imp learn --budget $BUDGET"
EMB=$(run_embedded "$TMP/embedded" --budget "$BUDGET")

say "secured stack on domain $DOMAIN, rogues started first (${ROGUE_S} s each)"
export IMP_DDS_SECURITY=$KS
start_generator gen
start_worker w1 1
start_worker w2 1
rogue() { # NAME ENV... -- ARGS...: a rogue in the background; its JSON report in $TMP/NAME.out
  local name=$1
  shift
  local envs=()
  while [ "$1" != -- ]; do envs+=("$1"); shift; done
  shift
  start_bg "$name" $((ROGUE_S + 20)) env "${envs[@]}" "$ROGUE" --domain "$DOMAIN" --name "$name" "$@"
}
rogue nocert -u IMP_DDS_SECURITY -- listen --seconds "$ROGUE_S"
rogue outsider IMP_DDS_SECURITY="$TMP/other-ca" IMP_DDS_IDENTITY=outsider -- listen --seconds "$ROGUE_S"
rogue observer IMP_DDS_IDENTITY=spy-observer -- listen --seconds "$ROGUE_S"
rogue revoked IMP_DDS_SECURITY="$TMP/stolen" IMP_DDS_IDENTITY=spy-revoked -- listen --seconds "$ROGUE_S"
rogue as_logger IMP_DDS_IDENTITY=spy-logger -- forge-results --as w1 --announce --seconds "$ROGUE_S"
rogue as_learner IMP_DDS_IDENTITY=spy-learner -- forge-results --as w1 --announce --seconds "$ROGUE_S"
rogue other_worker IMP_DDS_IDENTITY=w3 -- forge-results --as w1 --announce --seconds "$ROGUE_S"
rogue trajectory IMP_DDS_IDENTITY=w3 -- forge-trajectory --seconds "$ROGUE_S"
sleep 3
start_learner learner "$TMP/dist" --budget "$BUDGET"

check "learner exits 0 with the embedded run's best"
wait_exit learner
DIST=$(run_dir "$TMP/dist")
expect_completed "$DIST" "$BUDGET" "secured"
expect_same_best "$DIST" "$EMB" "secured, under attack"

ROGUES=(nocert outsider observer revoked as_logger as_learner other_worker trajectory)
for r in "${ROGUES[@]}"; do kill -TERM "${PID_OF[$r]}" 2>/dev/null || true; done  # timeout passes it on
for r in "${ROGUES[@]}"; do
  wait "${PID_OF[$r]}" 2>/dev/null || true
  tail -n1 "$TMP/$r.out" >"$TMP/$r.json"
  grep -q '^{' "$TMP/$r.json" || fail "rogue $r printed no report ($(tail -n3 "$TMP/$r.log"))"
  say "  rogue $r: $(cat "$TMP/$r.json")"
done
field() { # NAME KEY: a field of rogue NAME's JSON report
  sed -n "s/.*\"$2\":\([^,}]*\).*/\1/p" "$TMP/$1.json"
}
check "(a) no certificate: 0 writers matched, 0 samples received"
[ "$(field nocert matched_writers)" = 0 ] && [ "$(field nocert received)" = 0 ] || fail "rogue without a certificate: $(cat "$TMP/nocert.json")"
check "(a) a certificate of another CA: 0 writers matched, 0 samples received"
[ "$(field outsider matched_writers)" = 0 ] && [ "$(field outsider received)" = 0 ] || fail "rogue of another CA: $(cat "$TMP/outsider.json")"
check "(a) control: a valid observer certificate receives samples"
[ "$(field observer received)" -gt 0 ] || fail "the valid observer received nothing: the listener itself does not work"
check "(b) logger certificate: result writer refused"
[ "$(field as_logger writer_created)" = false ] || fail "a logger certificate got a result writer: $(cat "$TMP/as_logger.json")"
check "(c) learner certificate: result writer refused"
[ "$(field as_learner writer_created)" = false ] || fail "a learner certificate got a result writer: $(cat "$TMP/as_learner.json")"
check "(c) genuine worker w3 answering as w1: it wrote results to the learner, which refused them all"
[ "$(field other_worker written)" -gt 0 ] && [ "$(field other_worker matched_readers)" -gt 0 ] ||
  fail "rogue w3 did not get to write results to the learner ($(cat "$TMP/other_worker.json")): the attack was not tried"
refused=$(sed -n 's/.*"wrong_sender": \([0-9]*\).*/\1/p' "$TMP/learner.out" | head -n1)
statuses=$(sed -n 's/.*"statuses_refused": \([0-9]*\).*/\1/p' "$TMP/learner.out" | head -n1)
[ "${refused:-0}" -gt 0 ] || fail "the learner counted no refused result (wrong_sender ${refused:-missing}); did the forgeries reach it?"
[ "${statuses:-0}" -gt 0 ] || fail "the learner refused no status of w3 announcing itself as w1"
say "  learner refused $refused forged result(s) and $statuses status(es)"
check "(d) worker certificate: trajectory writer refused"
[ "$(field trajectory writer_created)" = false ] || fail "a worker certificate got a trajectory writer: $(cat "$TMP/trajectory.json")"
check "(e) a revoked certificate: 0 writers matched, 0 samples received (the control observer received some)"
[ "$(field revoked matched_writers)" = 0 ] && [ "$(field revoked received)" = 0 ] ||
  fail "rogue with a revoked certificate: $(cat "$TMP/revoked.json"): the CRL was not applied"
say "PASS"
