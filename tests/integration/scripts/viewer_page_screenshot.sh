#!/usr/bin/env bash
# Headless Chromium opens imp-viewer's page against imp-physics --role live and the screenshot
# shows the arm where the state says: pixels of the link colour along the links as the page's
# camera projects them, none where the mirrored arm would be; the drawn state's joint angles
# are those a plain DDS subscriber received for the same sequence number. The live role has its
# partner (--trajectory): the partner body is drawn where its imp/arm/partner sample says.
# IMP_SCREENSHOT=FILE keeps the screenshot (docs/images/viewer.png is made this way).
TEST_NAME=viewer_page_screenshot
DOMAIN=${IMP_TEST_DOMAIN:-62}
source "$(dirname "${BASH_SOURCE[0]}")/viewer_lib.sh"
need_node_packages puppeteer-core pngjs three
command -v chromium >/dev/null 2>&1 || skip "chromium is not installed (deploy/setup.sh installs it)"

start_live --trajectory "$LEMNISCATE"
start_viewer --trajectory "$LEMNISCATE"
say "imp-viewer on port $VIEWER_PORT, domain $DOMAIN"
start_dump 10000 90 --partner-out "$TMP/partner.out"
timeout 70 node "$NODE_DIR/screenshot_test.js" --url "http://127.0.0.1:$VIEWER_PORT/?test=1&frames=${IMP_VIEWER_FRAMES:-20}" \
  --png "$TMP/viewer.png" --out "$TMP/page.json" --timeout 60 --partner 1 || fail "the screenshot check failed"
kill -TERM "$DUMP_PID" 2>/dev/null || true
wait "$DUMP_PID" 2>/dev/null || true
node "$NODE_DIR/compare_states.js" page "$TMP/page.json" "$TMP/dump.out" "$TMP/partner.out" || fail "the drawn state is not the published one"
[ -n "${IMP_SCREENSHOT:-}" ] && cp "$TMP/viewer.png" "$IMP_SCREENSHOT" && say "screenshot in $IMP_SCREENSHOT"
say "PASS"
