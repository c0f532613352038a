// Reads an MCAP file with @mcap/core (the independent reader of osprey's MCAP recordings) and
// prints one JSON line: what it read. Used by mcap_peer_test.cpp.
//
//   node read.js indexed FILE   McapIndexedReader (footer, summary, chunk indexes, message indexes)
//   node read.js stream FILE    McapStreamReader over the bytes as they are (a file cut short too)
//
// Output: {"reader", "library", "topics": {TOPIC: {"schema", "schemaEncoding", "schemaValid",
// "messageEncoding", "count", "first": {"logTime", "publishTime", "data"}, "last": {...}}},
// "chunks", "messages", "complete"} ("complete": the stream reader reached the footer's magic);
// indexed: "chunkIndexes" [{offset, length, compression}]; stream: "chunkMessages" (messages per
// chunk, counted up to each chunk's MessageIndex records) and "error" (what the reader threw).
// Chunks are decompressed with fzstd (zstd) and lz4js (lz4); @mcap/core brings none itself.
"use strict";

const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const fzstd = require("fzstd");
const lz4js = require("lz4js");

const decompressHandlers = {
  zstd: (buffer, size) => {
    const out = fzstd.decompress(buffer, new Uint8Array(Number(size)));
    return out;
  },
  lz4: (buffer, size) => {
    const out = new Uint8Array(Number(size));
    lz4js.decompressFrame(buffer, out);
    return out;
  },
};

/// A JSON schema must be an object whose "type" (if any) is a JSON-schema type name and whose
/// "properties"/"items" are schemas again: what a JSON-schema tool needs to read it.
function validSchema(s) {
  const types = ["object", "array", "number", "integer", "string", "boolean", "null"];
  if (typeof s !== "object" || s === null || Array.isArray(s)) return false;
  if (s.type !== undefined) {
    const t = Array.isArray(s.type) ? s.type : [s.type];
    if (t.length === 0 || !t.every((x) => types.includes(x))) return false;
  }
  if (s.properties !== undefined) {
    if (typeof s.properties !== "object" || s.properties === null) return false;
    for (const v of Object.values(s.properties)) if (!validSchema(v)) return false;
  }
  if (s.items !== undefined && !validSchema(s.items)) return false;
  return true;
}

const decoder = new TextDecoder();

function summarize(reader, topics, channels, schemas) {
  const out = {};
  for (const [id, ch] of channels) {
    const schema = schemas.get(ch.schemaId);
    let parsed = null;
    try {
      parsed = schema ? JSON.parse(decoder.decode(schema.data)) : null;
    } catch (e) {
      parsed = null;
    }
    const t = topics.get(id) || { count: 0 };
    out[ch.topic] = {
      schema: schema ? schema.name : null,
      schemaEncoding: schema ? schema.encoding : null,
      schemaValid: parsed !== null && validSchema(parsed) && parsed.type === "object",
      messageEncoding: ch.messageEncoding,
      count: t.count,
      first: t.first,
      last: t.last,
    };
  }
  return out;
}

function note(topics, m) {
  const entry = {
    logTime: m.logTime.toString(),
    publishTime: m.publishTime.toString(),
    data: JSON.parse(decoder.decode(m.data)),
  };
  const t = topics.get(m.channelId) || { count: 0 };
  if (t.count === 0) t.first = entry;
  t.last = entry;
  t.count += 1;
  topics.set(m.channelId, t);
}

async function indexed(file) {
  const fd = fs.openSync(file, "r");
  const size = BigInt(fs.fstatSync(fd).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      fs.readSync(fd, buffer, 0, Number(length), Number(offset));
      return buffer;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const topics = new Map();
  let messages = 0;
  for await (const m of reader.readMessages()) {
    note(topics, m);
    messages += 1;
  }
  fs.closeSync(fd);
  return {
    reader: "indexed",
    library: reader.header.library,
    topics: summarize(reader, topics, reader.channelsById, reader.schemasById),
    chunks: reader.chunkIndexes.length,
    chunkIndexes: reader.chunkIndexes.map((c) => ({
      offset: c.chunkStartOffset.toString(),
      length: c.chunkLength.toString(),
      compression: c.compression,
    })),
    messages,
    statisticsMessages: reader.statistics ? reader.statistics.messageCount.toString() : null,
    complete: true,
  };
}

function stream(file) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(fs.readFileSync(file));
  const topics = new Map();
  const channels = new Map();
  const schemas = new Map();
  let library = null;
  let messages = 0;
  let chunks = 0;
  let error = null;
  const chunkMessages = [];  // messages per chunk: those before each group of MessageIndex records
  let sinceIndex = 0;
  for (;;) {
    let record;
    try {
      record = reader.nextRecord();
    } catch (e) {
      error = String(e && e.message ? e.message : e);
      break;
    }
    if (record === undefined) break;
    if (record.type === "Header") library = record.library;
    else if (record.type === "Schema") schemas.set(record.id, record);
    else if (record.type === "Channel") channels.set(record.id, record);
    else if (record.type === "ChunkIndex") chunks += 1;
    else if (record.type === "MessageIndex" && sinceIndex > 0) {
      chunkMessages.push(sinceIndex);
      sinceIndex = 0;
    } else if (record.type === "Message") {
      note(topics, record);
      messages += 1;
      sinceIndex += 1;
    }
  }
  return {
    reader: "stream",
    library,
    topics: summarize(reader, topics, channels, schemas),
    chunks,
    chunkMessages,
    messages,
    complete: reader.done(),
    error,
  };
}

async function main() {
  const [mode, file] = process.argv.slice(2);
  if (!file || (mode !== "indexed" && mode !== "stream")) {
    process.stderr.write("usage: node read.js indexed|stream FILE\n");
    process.exit(2);
  }
  const result = mode === "indexed" ? await indexed(file) : stream(file);
  process.stdout.write(JSON.stringify(result) + "\n");
}

main().catch((e) => {
  process.stderr.write(`read.js: ${e && e.stack ? e.stack : e}\n`);
  process.exit(1);
});
