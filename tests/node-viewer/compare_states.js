#!/usr/bin/env node
// Compares what a client of imp-viewer received with what a plain DDS subscriber of
// imp/arm/state printed (imp-arm-state-dump, JSON lines), sample by sample (by sequence
// number): the joint angles must be equal bit for bit.
//   node compare_states.js client FILE.json DUMP.jsonl   (foxglove_client.js output)
//   node compare_states.js page   FILE.json DUMP.jsonl   (screenshot_test.js output)
// With a fourth argument, the dump's imp/arm/partner samples (imp-arm-state-dump
// --partner-out): the partner positions must be equal bit for bit too, and in client mode each
// partner's anchor (Bullet's end effector) must be where the viewer's kinematics put the arm's
// end effector for the same sequence number (1e-9 m).
'use strict';
const fs = require('fs');
const [mode, file, dumpFile, partnerFile] = process.argv.slice(2);
const fail = (m) => { console.error(`compare_states: FAIL: ${m}`); process.exit(1); };
if (!mode || !file || !dumpFile) fail('usage: compare_states.js client|page FILE DUMP');
function readDump(path) {
  const out = new Map();
  const lines = fs.readFileSync(path, 'utf8').split('\n');
  lines.forEach((line, i) => {
    if (!line.trim()) return;
    let s;
    try {
      s = JSON.parse(line);
    } catch (e) {
      // The dump is stopped with SIGTERM: only its last line may be cut short.
      if (i >= lines.length - 2) return;
      fail(`${path}:${i + 1}: ${e.message}`);
    }
    out.set(s.sequence_number, s);
  });
  if (out.size === 0) fail(`${path}: no DDS samples`);
  return out;
}
const dump = readDump(dumpFile);
const partnerDump = partnerFile ? readDump(partnerFile) : null;
const same = (a, b) => a.length === b.length && a.every((v, i) => Object.is(v, b[i]));
const got = JSON.parse(fs.readFileSync(file, 'utf8'));

function compare(label, samples, minOverlap) {
  let overlap = 0;
  for (const s of samples) {
    const d = dump.get(s.sequence_number);
    if (!d) continue;
    ++overlap;
    if (!same(s.q, d.q)) fail(`${label} #${s.sequence_number}: q ${JSON.stringify(s.q)} but DDS carried ${JSON.stringify(d.q)}`);
  }
  if (overlap < minOverlap) fail(`${label}: only ${overlap} samples share a sequence number with the DDS subscriber (need ${minOverlap})`);
  console.log(`compare_states: ${label}: ${overlap} samples equal to DDS bit for bit`);
}

function comparePartners(label, samples, minOverlap) {
  let overlap = 0;
  for (const s of samples) {
    const d = partnerDump.get(s.sequence_number);
    if (!d) continue;
    ++overlap;
    if (!same(s.position, d.position)) fail(`${label} #${s.sequence_number}: position ${JSON.stringify(s.position)} but DDS carried ${JSON.stringify(d.position)}`);
  }
  if (overlap < minOverlap) fail(`${label}: only ${overlap} partner samples share a sequence number with the DDS subscriber (need ${minOverlap})`);
  console.log(`compare_states: ${label}: ${overlap} partner samples equal to DDS bit for bit`);
}

if (mode === 'client') {
  const moving = new Set(got.arm.map((s) => JSON.stringify(s.q))).size;
  if (moving < 5) fail(`the arm did not move: ${moving} distinct postures in ${got.arm.length} states`);
  for (const s of got.arm) {
    if (s.error) fail(`arm #${s.sequence_number}: ${s.error}`);
    if (s.points.length !== s.q.length + 2) fail(`arm #${s.sequence_number}: ${s.points.length} points for ${s.q.length} joints`);
    if (typeof s.energy !== 'number') fail(`arm #${s.sequence_number}: no energy`);
  }
  compare('imp/viewer/arm (json)', got.arm, Math.floor(got.arm.length / 2));
  compare('imp/arm/state (cdr, omgidl)', got.cdr, Math.floor(got.cdr.length / 2));
  if (partnerDump) {
    const topics = got.channels.map((c) => `${c.topic} ${c.encoding}`);
    for (const t of ['imp/viewer/partner json', 'imp/arm/partner cdr']) if (!topics.includes(t)) fail(`channel ${t} not advertised (${topics.join(', ')})`);
    if (!got.partner || !got.partner.length) fail('no imp/viewer/partner message');
    for (const p of got.partner) if (p.error) fail(`partner #${p.sequence_number}: ${p.error}`);
    comparePartners('imp/viewer/partner (json)', got.partner, Math.floor(got.partner.length / 2));
    comparePartners('imp/arm/partner (cdr, omgidl)', got.partner_cdr, Math.floor(got.partner_cdr.length / 2));
    const arms = new Map(got.arm.map((s) => [s.sequence_number, s]));
    let paired = 0, worst = 0;
    for (const p of got.partner) {
      const s = arms.get(p.sequence_number);
      if (!s) continue;
      ++paired;
      const e = Math.hypot(...p.anchor.map((v, k) => v - s.points[s.points.length - 1][k]));
      worst = Math.max(worst, e);
      if (!(e < 1e-9)) fail(`#${p.sequence_number}: the spring's anchor ${JSON.stringify(p.anchor)} is ${e} m from the end effector ${JSON.stringify(s.points[s.points.length - 1])}`);
    }
    if (paired < got.partner.length / 2) fail(`only ${paired} of ${got.partner.length} partner samples pair with an arm state`);
    const moved = new Set(got.partner.map((p) => JSON.stringify(p.path))).size;
    if (moved < 5) fail(`the partner path did not move: ${moved} distinct points`);
    console.log(`compare_states: ${paired} partner anchors at the viewer's end effector (worst ${worst.toExponential(2)} m); the path point took ${moved} places`);
  }
} else if (mode === 'page') {
  compare('page (drawn state)', [got], 1);
  if (partnerDump) {
    if (!got.partner) fail('the page drew no partner');
    comparePartners('page (drawn partner)', [got.partner], 1);
  }
} else {
  fail(`unknown mode ${mode}`);
}
