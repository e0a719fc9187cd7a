#!/usr/bin/env node
// A Foxglove WebSocket client (@foxglove/ws-protocol, the library Foxglove's own tools use)
// against imp-viewer: checks the advertised channels, subscribes to all of them, decodes the
// JSON channels and the raw CDR channel (with @foxglove/omgidl-serialization against the
// advertised omgidl schema, as Foxglove does), and writes what it received to --out.
// Also checks that a client that does not offer foxglove.websocket.v1 is refused.
// --partner N: also wait for N messages on each partner channel (imp/viewer/partner, JSON, and
// imp/arm/partner, CDR).
//   node foxglove_client.js --url ws://127.0.0.1:PORT --count N --out FILE [--timeout S] [--partner N]
'use strict';
const fs = require('fs');
const { FoxgloveClient } = require('@foxglove/ws-protocol');
const { WebSocket } = require('ws');
const { parseIDL } = require('@foxglove/omgidl-parser');
const { MessageReader } = require('@foxglove/omgidl-serialization');

function args() {
  const a = { count: 100, timeout: 20, partner: 0 };
  for (let i = 2; i < process.argv.length; i += 2) a[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
  if (!a.url || !a.out) { console.error('usage: foxglove_client.js --url WS --count N --out FILE'); process.exit(2); }
  a.count = Number(a.count); a.timeout = Number(a.timeout); a.partner = Number(a.partner);
  return a;
}

function refusedWithoutSubprotocol(url) {
  return new Promise((resolve) => {
    const ws = new WebSocket(url);  // offers no subprotocol
    ws.on('open', () => { ws.close(); resolve(false); });
    ws.on('error', () => resolve(true));
    ws.on('unexpected-response', (_req, res) => { resolve(res.statusCode === 400); });
  });
}

async function main() {
  const a = args();
  const fail = (msg) => { console.error(`foxglove_client: FAIL: ${msg}`); process.exit(1); };
  setTimeout(() => fail(`timed out after ${a.timeout} s`), a.timeout * 1000).unref();
  if (!(await refusedWithoutSubprotocol(a.url))) fail('a client without the subprotocol was accepted');

  const client = new FoxgloveClient({ ws: new WebSocket(a.url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const bySub = new Map();
  const out = { serverInfo: null, channels: [], scene: null, arm: [], cdr: [], partner: [], partner_cdr: [], status: [] };
  const cdrReaders = new Map();  // channel id -> its omgidl reader
  let done = false;
  client.on('error', (e) => fail(`client error: ${e && e.message}`));
  client.on('serverInfo', (m) => { out.serverInfo = m; });
  client.on('status', (m) => out.status.push(m));
  client.on('advertise', (channels) => {
    out.channels.push(...channels);
    for (const c of channels) {
      if (c.encoding === 'cdr') {
        if (c.schemaEncoding !== 'omgidl') fail(`channel ${c.topic}: schemaEncoding ${c.schemaEncoding}`);
        cdrReaders.set(c.id, new MessageReader(c.schemaName, parseIDL(c.schema)));
      }
      bySub.set(client.subscribe(c.id), c);
    }
  });
  client.on('message', ({ subscriptionId, timestamp, data }) => {
    const c = bySub.get(subscriptionId);
    if (!c || done) return;
    if (typeof timestamp !== 'bigint' || timestamp <= 0n) fail('message without a receive time');
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    if (c.topic === 'imp/viewer/scene') {
      out.scene = JSON.parse(Buffer.from(bytes).toString('utf8'));
    } else if (c.topic === 'imp/viewer/arm') {
      const m = JSON.parse(Buffer.from(bytes).toString('utf8'));
      out.arm.push({ sequence_number: m.sequence_number, q: m.q, points: m.points, energy: m.energy, error: m.error });
    } else if (c.topic === 'imp/viewer/partner') {
      const m = JSON.parse(Buffer.from(bytes).toString('utf8'));
      out.partner.push({ sequence_number: m.sequence_number, position: m.position, anchor: m.anchor, path: m.path, error: m.error });
    } else if (c.encoding === 'cdr' && c.schemaName === 'imp::msg::PartnerState') {
      const m = cdrReaders.get(c.id).readMessage(bytes);
      out.partner_cdr.push({ arm_id: m.arm_id, sequence_number: Number(m.sequence_number), kind: m.kind, position: Array.from(m.position) });
    } else if (c.encoding === 'cdr') {
      const m = cdrReaders.get(c.id).readMessage(bytes);
      out.cdr.push({ arm_id: m.arm_id, sequence_number: Number(m.sequence_number), q: Array.from(m.q) });
    }
    if (out.arm.length >= a.count && out.cdr.length >= a.count && out.scene &&
        out.partner.length >= a.partner && out.partner_cdr.length >= a.partner) {
      done = true;
      client.close();
      fs.writeFileSync(a.out, JSON.stringify(out));
      console.log(`foxglove_client: ${out.arm.length} arm, ${out.cdr.length} cdr, ${out.partner.length} partner, ${out.partner_cdr.length} partner cdr messages, scene ${out.scene.name}`);
      process.exit(0);
    }
  });
}
main();
