#!/usr/bin/env node
// Compares what a client of imp-viewer received with what a plain DDS subscriber of
// imp/arm/state printed (imp-arm-state-dump, JSON lines), sample by sample (by sequence
// number): the joint angles must be equal bit for bit.
//   node compare_states.js client FILE.json DUMP.jsonl   (foxglove_client.js output)
//   node compare_states.js page   FILE.json DUMP.jsonl   (screenshot_test.js output)
'use strict';
const fs = require('fs');
const [mode, file, dumpFile] = process.argv.slice(2);
const fail = (m) => { console.error(`compare_states: FAIL: ${m}`); process.exit(1); };
if (!mode || !file || !dumpFile) fail('usage: compare_states.js client|page FILE DUMP');
const dump = new Map();
const lines = fs.readFileSync(dumpFile, 'utf8').split('\n');
lines.forEach((line, i) => {
  if (!line.trim()) return;
  let s;
  try {
    s = JSON.parse(line);
  } catch (e) {
    // The dump is stopped with SIGTERM: only its last line may be cut short.
    if (i >= lines.length - 2) return;
    fail(`${dumpFile}:${i + 1}: ${e.message}`);
  }
  dump.set(s.sequence_number, s);
});
if (dump.size === 0) fail(`${dumpFile}: no DDS samples`);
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
} else if (mode === 'page') {
  compare('page (drawn state)', [got], 1);
} else {
  fail(`unknown mode ${mode}`);
}
