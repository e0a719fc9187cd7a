#!/usr/bin/env bash
# A Foxglove WebSocket client (@foxglove/ws-protocol, Node) subscribes to imp-viewer's channels
# while imp-physics --role live runs; every arm state it decodes (the JSON channel and the raw
# CDR channel, decoded against the advertised omgidl schema) must carry the joint angles that a
# plain DDS subscriber of imp/arm/state received for the same sequence number, bit for bit; the
# same for the partner (imp/viewer/partner and the raw imp/arm/partner channel against
# imp/arm/partner), whose spring anchor must be the end effector the viewer computes.
TEST_NAME=viewer_foxglove_client
DOMAIN=${IMP_TEST_DOMAIN:-61}
source "$(dirname "${BASH_SOURCE[0]}")/viewer_lib.sh"
need_node_packages @foxglove/ws-protocol ws @foxglove/omgidl-serialization @foxglove/omgidl-parser

start_live --trajectory "$LEMNISCATE"
start_viewer --trajectory "$LEMNISCATE"
say "imp-viewer on port $VIEWER_PORT, domain $DOMAIN"
start_dump 10000 90 --partner-out "$TMP/partner.out"
timeout 40 node "$NODE_DIR/foxglove_client.js" --url "ws://127.0.0.1:$VIEWER_PORT/" --count 150 \
  --partner 150 --out "$TMP/client.json" --timeout 35 || fail "the Foxglove client failed"
kill -TERM "$DUMP_PID" 2>/dev/null || true
wait "$DUMP_PID" 2>/dev/null || true
[ -s "$TMP/dump.out" ] || fail "imp-arm-state-dump received no imp/arm/state samples"
[ -s "$TMP/partner.out" ] || fail "imp-arm-state-dump received no imp/arm/partner samples"
node "$NODE_DIR/compare_states.js" client "$TMP/client.json" "$TMP/dump.out" "$TMP/partner.out" || fail "states differ"
# HTTP: the page and three.js are served, nothing outside the roots.
curl -sf "http://127.0.0.1:$VIEWER_PORT/" | grep -q "viewer.js" || fail "GET / is not the page"
curl -sf -o /dev/null "http://127.0.0.1:$VIEWER_PORT/vendor/three/build/three.module.js" || fail "three.js is not served"
code=$(curl -s -o /dev/null -w '%{http_code}' --path-as-is "http://127.0.0.1:$VIEWER_PORT/../CMakeLists.txt")
[ "$code" = 404 ] || fail "a path outside the page's directory answered $code"
say "PASS"
