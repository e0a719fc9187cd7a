#!/usr/bin/env node
// Headless Chromium (Debian's chromium, driven over the DevTools protocol by puppeteer-core)
// opens imp-viewer's page in test mode (?test=1: fixed camera; the view pauses after ?frames=N
// states and says what it drew in window.__impTest), takes a screenshot and checks it: the
// pixels at points along each drawn link, projected by the page's own camera, have the link
// colour, and the same points mirrored about the arm's base (where no link is) do not.
//   node screenshot_test.js --url http://127.0.0.1:PORT/?test=1 --png OUT.png --out OUT.json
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
    // Points at 1/4, 1/2, 3/4 of each link, and their mirrors about the base's vertical axis.
    const along = [], mirrored = [];
    for (let i = 1; i + 1 < t.points.length; ++i) {
      for (const f of [0.25, 0.5, 0.75]) {
        const p = t.points[i].map((v, k) => v + f * (t.points[i + 1][k] - v));
        along.push(p);
        mirrored.push([2 * t.base[0] - p[0], 2 * t.base[1] - p[1], p[2]]);
      }
    }
    const alongPx = await page.evaluate((p) => window.__impProject(p), along);
    const mirroredPx = await page.evaluate((p) => window.__impProject(p), mirrored);
    const shot = Buffer.from(await page.screenshot({ type: 'png' }));
    fs.writeFileSync(a.png, shot);
    const png = PNG.sync.read(shot);
    // Only points inside the 3-D view count (a swinging arm may leave it), and most must be.
    const inView = ([x, y]) => x >= t.view[0] + 2 && y >= t.view[1] + 2 && x < t.view[2] - 2 && y < t.view[3] - 2;
    const visible = alongPx.filter(inView);
    if (visible.length < alongPx.length * 2 / 3) fail(`only ${visible.length} of ${alongPx.length} link points in view`);
    const misses = visible.filter(([x, y]) => !near(png, x, y, t.link_color, 1, 30));
    if (misses.length) fail(`${misses.length} of ${alongPx.length} points on the links are not link-coloured: ${JSON.stringify(misses)}`);
    // Mirrored points far from every drawn link point must show no link colour.
    const far = mirroredPx.filter(inView).filter(([x, y]) => alongPx.every(([u, v]) => Math.hypot(x - u, y - v) > 25));
    const hits = far.filter(([x, y]) => near(png, x, y, t.link_color, 1, 30));
    if (far.length < 2) fail(`the arm is too symmetric for the check (${far.length} mirrored points away from it)`);
    if (hits.length) fail(`${hits.length} points where no link is drawn have the link colour`);
    if (errors.length) fail(`page errors: ${errors.join(' | ')}`);
    fs.writeFileSync(a.out, JSON.stringify({ sequence_number: t.sequence_number, q: t.q, points: t.points, on_link: visible.length, off_link: far.length }));
    console.log(`screenshot_test: state #${t.sequence_number} drawn: ${visible.length} link points link-coloured, ${far.length} off-link points not; ${a.png}`);
  } finally {
    await browser.close();
  }
})().catch((e) => fail(String(e && e.stack || e)));
