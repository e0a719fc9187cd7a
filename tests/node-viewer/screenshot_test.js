#!/usr/bin/env node
// Headless Chromium (Debian's chromium, driven over the DevTools protocol by puppeteer-core)
// opens imp-viewer's page in test mode (?test=1: fixed camera; the view pauses after ?frames=N
// states and says what it drew in window.__impTest), takes a screenshot and checks it: the
// pixels at points along each drawn link, projected by the page's own camera, have the link
// colour, and points beside the links (where nothing is drawn) do not. With --partner 1 the
// partner body must be drawn too: its colour inside the disc where the page's camera projects
// it (points a link covers left out), and not around that disc.
//   node screenshot_test.js --url http://127.0.0.1:PORT/?test=1 --png OUT.png --out OUT.json [--partner 1]
'use strict';
const fs = require('fs');
const puppeteer = require('puppeteer-core');
const { PNG } = require('pngjs');

const a = { chromium: '/usr/bin/chromium', width: 1280, height: 720, timeout: 60 };
for (let i = 2; i < process.argv.length; i += 2) a[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const fail = (m) => { console.error(`screenshot_test: FAIL: ${m}`); process.exit(1); };
if (!a.url || !a.png || !a.out) fail('usage: screenshot_test.js --url URL --png FILE --out FILE');
setTimeout(() => fail(`timed out after ${a.timeout} s`), Number(a.timeout) * 1000).unref();

function near(png, x, y, rgb, radius, tol) {
  for (let dy = -radius; dy <= radius; ++dy) {
    for (let dx = -radius; dx <= radius; ++dx) {
      const px = Math.round(x) + dx, py = Math.round(y) + dy;
      if (px < 0 || py < 0 || px >= png.width || py >= png.height) continue;
      const i = (py * png.width + px) * 4;
      if (Math.abs(png.data[i] - rgb[0]) <= tol && Math.abs(png.data[i + 1] - rgb[1]) <= tol &&
          Math.abs(png.data[i + 2] - rgb[2]) <= tol) return true;
    }
  }
  return false;
}

(async () => {
  const browser = await puppeteer.launch({
    executablePath: a.chromium, headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           `--window-size=${a.width},${a.height}`],
    defaultViewport: { width: Number(a.width), height: Number(a.height), deviceScaleFactor: 1 },
  });
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await page.goto(a.url, { waitUntil: 'load' });
    await page.waitForFunction(() => window.__impTest, { timeout: 40000 }).catch(() => {
      fail(`the page drew nothing in time; page errors: ${errors.join(' | ') || 'none'}`);
    });
    const t = await page.evaluate(() => window.__impTest);
    // Points at 1/4, 1/2, 3/4 of each link, projected by the page's camera.
    const along = [];
    for (let i = 1; i + 1 < t.points.length; ++i) {
      for (const f of [0.25, 0.5, 0.75]) along.push(t.points[i].map((v, k) => v + f * (t.points[i + 1][k] - v)));
    }
    const alongPx = await page.evaluate((p) => window.__impProject(p), along);
    const jointsPx = t.joints_px;
    // Off the arm: each of those points moved 45 px sideways (perpendicular to its link on the
    // screen, both sides), kept only where no drawn link or joint is within 30 px.
    const segDist = ([x, y], [ax, ay], [bx, by]) => {
      const dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
      const u = l2 > 0 ? Math.max(0, Math.min(1, ((x - ax) * dx + (y - ay) * dy) / l2)) : 0;
      return Math.hypot(x - ax - u * dx, y - ay - u * dy);
    };
    const offPx = [];
    alongPx.forEach(([x, y], k) => {
      const link = 1 + Math.floor(k / 3);
      const [ax, ay] = jointsPx[link], [bx, by] = jointsPx[link + 1];
      const len = Math.hypot(bx - ax, by - ay) || 1;
      for (const side of [1, -1]) offPx.push([x - side * 45 * (by - ay) / len, y + side * 45 * (bx - ax) / len]);
    });
    const offArmPx = offPx.filter((p) => jointsPx.slice(0, -1).every((a, i) => segDist(p, a, jointsPx[i + 1]) > 30));
    const shot = Buffer.from(await page.screenshot({ type: 'png' }));
    fs.writeFileSync(a.png, shot);
    const png = PNG.sync.read(shot);
    // Only points inside the 3-D view count (a swinging arm may leave it), and most must be.
    const inView = ([x, y]) => x >= t.view[0] + 2 && y >= t.view[1] + 2 && x < t.view[2] - 2 && y < t.view[3] - 2;
    const visible = alongPx.filter(inView);
    if (visible.length < alongPx.length * 2 / 3) fail(`only ${visible.length} of ${alongPx.length} link points in view`);
    const misses = visible.filter(([x, y]) => !near(png, x, y, t.link_color, 1, 30));
    if (misses.length) fail(`${misses.length} of ${alongPx.length} points on the links are not link-coloured: ${JSON.stringify(misses)}`);
    // Points beside the arm must show no link colour.
    const far = offArmPx.filter(inView);
    const hits = far.filter(([x, y]) => near(png, x, y, t.link_color, 1, 30));
    if (far.length < 4) fail(`only ${far.length} points off the arm inside the view`);
    if (hits.length) fail(`${hits.length} points where no link is drawn have the link colour`);
    let partner = null;
    if (a.partner === '1') {
      const p = t.partner;
      if (!p) fail('no partner was drawn (no imp/viewer/partner message reached the page)');
      const [cx, cy] = p.centre_px, r = p.radius_px;
      if (!(r >= 3)) fail(`the partner body is ${r} px across on the screen: too small to check`);
      if (!inView([cx, cy])) fail(`the partner at ${JSON.stringify(p.position)} projects outside the view`);
      // Inside: the centre and four points half a radius out; a link in front may hide some,
      // so those within 8 px of a drawn link are left out (at least one must remain).
      const clear = (q) => jointsPx.slice(0, -1).every((j, i) => segDist(q, j, jointsPx[i + 1]) > 8);
      const inside = [[cx, cy], [cx + r / 2, cy], [cx - r / 2, cy], [cx, cy + r / 2], [cx, cy - r / 2]].filter(clear);
      if (inside.length === 0) fail('the links cover the whole partner body');
      const missing = inside.filter(([x, y]) => !near(png, x, y, p.color, 0, 30));
      if (missing.length) fail(`${missing.length} of ${inside.length} points of the partner body are not partner-coloured: ${JSON.stringify(missing)}`);
      // Outside: eight points 1.6 radii + 4 px from the centre show no partner colour.
      const d = 1.6 * r + 4;
      const around = [...Array(8).keys()].map((k) => [cx + d * Math.cos(k * Math.PI / 4), cy + d * Math.sin(k * Math.PI / 4)]).filter(inView);
      const stray = around.filter(([x, y]) => near(png, x, y, p.color, 0, 30));
      if (stray.length) fail(`${stray.length} points around the partner body have its colour: ${JSON.stringify(stray)}`);
      partner = { sequence_number: p.sequence_number, position: p.position, inside: inside.length, around: around.length };
      console.log(`screenshot_test: partner #${p.sequence_number} drawn at (${cx.toFixed(1)}, ${cy.toFixed(1)}) px, radius ${r.toFixed(1)} px: ${inside.length} points inside partner-coloured, ${around.length} around not`);
    }
    if (a['check-pause'] === '1') {
      // Play/pause while states keep arriving (a replay): paused, the count of drawn states
      // holds; after "play" it grows; after "pause" it holds again.
      const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
      const drawn = () => page.evaluate(() => window.__impDrawn);
      const p0 = await drawn(); await sleep(700); const p1 = await drawn();
      if (p1 !== p0) fail(`paused, the page still drew ${p1 - p0} states`);
      await page.click('#play'); await sleep(700); const p2 = await drawn();
      if (!(p2 > p1)) fail('after "play" the page drew no new state (is the source still sending?)');
      await page.click('#play'); await sleep(150); const p3 = await drawn(); await sleep(700); const p4 = await drawn();
      if (p4 !== p3) fail(`paused again, the page still drew ${p4 - p3} states`);
      console.log(`screenshot_test: pause held (${p0}), play drew ${p2 - p1} states, pause held again (${p3})`);
    }
    if (errors.length) fail(`page errors: ${errors.join(' | ')}`);
    fs.writeFileSync(a.out, JSON.stringify({ sequence_number: t.sequence_number, q: t.q, points: t.points, on_link: visible.length, off_link: far.length, partner }));
    console.log(`screenshot_test: state #${t.sequence_number} drawn: ${visible.length} link points link-coloured, ${far.length} off-link points not; ${a.png}`);
  } finally {
    await browser.close();
  }
})().catch((e) => fail(String(e && e.stack || e)));
