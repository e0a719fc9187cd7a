#!/usr/bin/env node
// Reads an MCAP recording of imp-logger with third-party readers only: @mcap/core reads the
// file (its indexed reader through the summary when the file is complete; its stream reader,
// record by record, always, so that a file cut short by a kill -9 is read up to its last
// complete chunk), and @foxglove/omgidl-serialization decodes every message against the
// OMG IDL schema stored in the file. Prints one JSON object (counts per topic, what the
// file's statistics say, decode failures, the EpisodeResult values) and, with
// --evaluations CSV, checks each committed row's value against the recorded result.
//   node read_mcap.js FILE [--evaluations evaluations.csv [--only-recorded]]
// --only-recorded: check only the committed rows whose candidate is in the recording (a
// recording cut short by a kill -9 holds the run's first part).
// Exit 0 when every message decoded (and every check passed), 1 otherwise, 2 on bad usage.
"use strict";
const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const fzstd = require("fzstd");

const decompressHandlers = {
  zstd: (buffer, decompressedSize) =>
    fzstd.decompress(buffer, new Uint8Array(Number(decompressedSize))),
};

function usage(msg) {
  if (msg) console.error(`read_mcap.js: ${msg}`);
  console.error("usage: node read_mcap.js FILE [--evaluations evaluations.csv]");
  process.exit(2);
}

const args = process.argv.slice(2);
if (args.includes("--help") || args.includes("-h")) {
  console.log("usage: node read_mcap.js FILE [--evaluations evaluations.csv]");
  process.exit(0);
}
let file = null;
let evaluations = null;
let onlyRecorded = false;
for (let i = 0; i < args.length; ++i) {
  if (args[i] === "--only-recorded") onlyRecorded = true;
  else if (args[i] === "--evaluations") evaluations = args[++i] ?? usage("--evaluations needs a file");
  else if (file === null) file = args[i];
  else usage(`unexpected argument ${args[i]}`);
}
if (file === null) usage("no FILE");

const bytes = new Uint8Array(fs.readFileSync(file));
const failures = [];

// One decoder per schema, from the schema's own IDL text.
const decoders = new Map();
function decoderFor(schema) {
  if (!decoders.has(schema.id)) {
    const idl = new TextDecoder().decode(schema.data);
    decoders.set(schema.id, new MessageReader(schema.name, parseIDL(idl)));
  }
  return decoders.get(schema.id);
}

// The stream reader: every record in file order; stops where the file is cut short.
function readStream() {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(bytes);
  const schemas = new Map();
  const channels = new Map();
  const messages = [];
  let footer = false;
  let dataEnd = false;
  for (;;) {
    let record;
    try {
      record = reader.nextRecord();
    } catch (e) {
      failures.push(`stream reader: ${e.message}`);
      break;
    }
    if (record === undefined) break;
    if (record.type === "Schema") schemas.set(record.id, record);
    else if (record.type === "Channel") channels.set(record.id, record);
    else if (record.type === "Message") messages.push(record);
    else if (record.type === "DataEnd") dataEnd = true;
    else if (record.type === "Footer") footer = true;
  }
  return { schemas, channels, messages, complete: footer && reader.done(), dataEnd };
}

async function readIndexed() {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const counts = {};
  for await (const m of reader.readMessages()) {
    const topic = reader.channelsById.get(m.channelId).topic;
    counts[topic] = (counts[topic] ?? 0) + 1;
  }
  const statistics = {};
  for (const [id, n] of reader.statistics?.channelMessageCounts ?? []) {
    statistics[reader.channelsById.get(id).topic] = Number(n);
  }
  return { counts, statistics, chunks: reader.chunkIndexes.length };
}

function readCsv(path) {
  const lines = fs.readFileSync(path, "utf8").trim().split("\n");
  const head = lines[0].split(",");
  return lines.slice(1).map((l) => {
    const cells = l.split(",");
    return Object.fromEntries(head.map((h, i) => [h, cells[i]]));
  });
}

async function main() {
  const stream = readStream();
  const out = {
    file,
    complete: stream.complete,
    schemas: [...stream.schemas.values()].map((s) => `${s.name} (${s.encoding})`),
    counts: {},
    decoded: 0,
    messages: stream.messages.length,
    results: [],
  };
  for (const m of stream.messages) {
    const channel = stream.channels.get(m.channelId);
    if (!channel) {
      failures.push(`message ${m.sequence}: no channel ${m.channelId}`);
      continue;
    }
    out.counts[channel.topic] = (out.counts[channel.topic] ?? 0) + 1;
    const schema = stream.schemas.get(channel.schemaId);
    if (!schema || schema.encoding !== "omgidl" || channel.messageEncoding !== "cdr") {
      failures.push(`${channel.topic}: schema ${schema?.encoding} / encoding ${channel.messageEncoding}`);
      continue;
    }
    try {
      const sample = decoderFor(schema).readMessage(m.data);
      ++out.decoded;
      if (channel.topic === "imp/episode/result") {
        // One sample answers one request: its candidates' results in a sequence.
        if (!Array.isArray(sample.results)) {
          failures.push(`imp/episode/result message ${m.sequence}: no 'results' sequence`);
        } else {
          for (const r of sample.results) {
            out.results.push({ candidate: Number(r.candidate), status: r.status, value: r.value,
                               worker_id: sample.worker_id });
          }
        }
      }
      if (channel.topic === "imp/log" && typeof sample.message !== "string") {
        failures.push(`imp/log message ${m.sequence}: no string 'message' field`);
      }
    } catch (e) {
      failures.push(`${channel.topic} message ${m.sequence}: ${schema.name}: ${e.message}`);
    }
  }
  if (stream.complete) {
    try {
      const indexed = await readIndexed();
      out.indexed_counts = indexed.counts;
      out.statistics = indexed.statistics;
      out.chunks = indexed.chunks;
      for (const [topic, n] of Object.entries(out.counts)) {
        if (indexed.counts[topic] !== n) failures.push(`${topic}: indexed reader ${indexed.counts[topic]}, stream reader ${n}`);
        if (indexed.statistics[topic] !== n) failures.push(`${topic}: statistics ${indexed.statistics[topic]}, read ${n}`);
      }
    } catch (e) {
      failures.push(`indexed reader: ${e.message}`);
    }
  }
  if (evaluations) {
    let checked = 0;
    for (const row of readCsv(evaluations)) {
      if (row.committed !== "1" || row.status !== "ok") continue;
      const want = Number(row.value);
      const got = out.results.filter((r) => r.candidate === Number(row.id) && r.status === 0);
      if (onlyRecorded && got.length === 0) continue;
      if (!got.some((r) => r.value === want)) {
        failures.push(`evaluation ${row.evaluation} (candidate ${row.id}): csv value ${row.value}, recorded ${JSON.stringify(got.map((r) => r.value))}`);
      }
      ++checked;
    }
    out.evaluations_checked = checked;
    if (checked === 0 && !onlyRecorded) failures.push(`${evaluations}: no committed rows to check`);
  }
  out.failures = failures;
  delete out.results;
  console.log(JSON.stringify(out, null, 1));
  process.exit(failures.length === 0 ? 0 : 1);
}

main().catch((e) => {
  console.error(`read_mcap.js: ${e.stack ?? e}`);
  process.exit(1);
});
