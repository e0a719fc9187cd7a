#!/usr/bin/env bash
# The page against a recording: imp-logger records imp-physics --role live to MCAP, then
# `imp replay` republishes its imp/arm/state and imp/arm/partner (at half speed) to a viewer on
# another domain. Headless Chromium checks the screenshot as viewer_page_screenshot.sh does
# (the arm and the partner body), the drawn joint angles and partner position are those a DDS
# subscriber saw replayed, and play/pause works while the replay runs (paused: no state drawn;
# play: states drawn; pause again: none).
TEST_NAME=viewer_replay
DOMAIN=${IMP_TEST_DOMAIN:-64}
REPLAY_DOMAIN=$((DOMAIN + 1))
source "$(dirname "${BASH_SOURCE[0]}")/viewer_lib.sh"
need_node_packages puppeteer-core pngjs three
command -v chromium >/dev/null 2>&1 || skip "chromium is not installed (deploy/setup.sh installs it)"
CLI_BIN=${IMP_CLI_BIN:-$IMP_BIN/services/cli/imp}
LOGGER_BIN=${IMP_LOGGER_BIN:-$IMP_BIN/services/logger/imp-logger}
[ -x "$CLI_BIN" ] && [ -x "$LOGGER_BIN" ] || skip "needs $CLI_BIN and $LOGGER_BIN (build imp imp-logger)"
"$CLI_BIN" replay --help >/dev/null 2>&1 || skip "$CLI_BIN has no replay command"

# Record about 8 s of the swinging arm and its partner.
start_live --trajectory "$LEMNISCATE"
LIVE_PID=$LAST_PID
start_bg logger 40 "$LOGGER_BIN" --domain "$DOMAIN" --dir "$TMP/logs" --chunk-ms 200 --log-level info
LOGGER_PID=$LAST_PID
sleep 8
kill -INT "$LOGGER_PID"; wait "$LOGGER_PID" 2>/dev/null || true
kill -TERM "$LIVE_PID"; wait "$LIVE_PID" 2>/dev/null || true
recording=$(ls "$TMP"/logs/*.mcap 2>/dev/null | head -n 1)
[ -n "$recording" ] || fail "imp-logger wrote no MCAP file"
say "recorded $recording"

# Replay it to a viewer on another domain, once the page is connected.
DOMAIN=$REPLAY_DOMAIN
start_viewer
start_dump 20000 100 --partner-out "$TMP/partner.out"
timeout 90 node "$NODE_DIR/screenshot_test.js" --url "http://127.0.0.1:$VIEWER_PORT/?test=1&frames=100" \
  --png "$TMP/replay.png" --out "$TMP/page.json" --timeout 85 --check-pause 1 --partner 1 > "$TMP/shot.out" 2>&1 &
SHOT_PID=$!
for _ in $(seq 600); do grep -q "client connected" "$TMP/viewer.log" && break; sleep 0.1; done
grep -q "client connected" "$TMP/viewer.log" || fail "the page did not connect in 60 s"
start_bg replay 60 "$CLI_BIN" replay "$recording" --topic imp/arm/state --topic imp/arm/partner \
  --speed 0.5 --domain "$DOMAIN"
wait "$SHOT_PID" || { cat "$TMP/shot.out"; fail "the page check failed"; }
cat "$TMP/shot.out"
kill -TERM "$DUMP_PID" 2>/dev/null || true
wait "$DUMP_PID" 2>/dev/null || true
node "$NODE_DIR/compare_states.js" page "$TMP/page.json" "$TMP/dump.out" "$TMP/partner.out" || fail "the drawn state is not the replayed one"
say "PASS"
