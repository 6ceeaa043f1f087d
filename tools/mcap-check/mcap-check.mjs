#!/usr/bin/env node
// Reads an MCAP bag with Foxglove's official TypeScript reader, twice: McapIndexedReader
// (summary, chunk indexes, random access through a file-handle IReadable) and
// McapStreamReader (every record in file order, CRCs checked). Decodes every message with
// its channel's schema (omgidl: @foxglove/omgidl-parser + omgidl-serialization, CDR) and
// prints JSON {messages, topics, samples, ...}. Exits 1 on any error, 2 on bad usage.
//
//   node mcap-check.mjs BAG [--expect EXPECTED.json] [--no-decode]
//
// EXPECTED.json: {"messages": N, "topics": {"topic": N}, "first": {"topic": {field: value}}}
// with 64-bit integers as strings; every listed value must match.
import { open } from "node:fs/promises";
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import * as zstd from "@foxglove/wasm-zstd";
import lz4 from "@foxglove/wasm-lz4";

function usage(msg) {
  process.stderr.write(`mcap-check: ${msg}\nusage: mcap-check.mjs BAG [--expect FILE] [--no-decode]\n`);
  process.exit(2);
}

const args = process.argv.slice(2);
let bagPath;
let expectPath;
let decode = true;
for (let i = 0; i < args.length; ++i) {
  if (args[i] === "--expect") expectPath = args[++i] ?? usage("--expect needs a file");
  else if (args[i] === "--no-decode") decode = false;
  else if (args[i].startsWith("--")) usage(`unknown option ${args[i]}`);
  else if (bagPath === undefined) bagPath = args[i];
  else usage("one bag only");
}
if (bagPath === undefined) usage("no bag given");

await zstd.isLoaded;
await lz4.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

// IReadable over a Node file handle, for McapIndexedReader.
class FileHandleReadable {
  constructor(handle, size) {
    this.handle = handle;
    this.fileSize = size;
  }
  async size() {
    return BigInt(this.fileSize);
  }
  async read(offset, size) {
    const n = Number(size);
    const start = Number(offset);
    if (start + n > this.fileSize) {
      throw new Error(`read of ${n} bytes at ${start} passes the end (${this.fileSize})`);
    }
    const buffer = new Uint8Array(n);
    let done = 0;
    while (done < n) {
      const { bytesRead } = await this.handle.read(buffer, done, n - done, start + done);
      if (bytesRead === 0) throw new Error(`unexpected end of file at ${start + done}`);
      done += bytesRead;
    }
    return buffer;
  }
}

// BigInts as strings and typed arrays as arrays, so that JSON can hold decoded messages.
function plain(value) {
  if (typeof value === "bigint") return value.toString();
  if (ArrayBuffer.isView(value)) return Array.from(value, plain);
  if (Array.isArray(value)) return value.map(plain);
  if (value !== null && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, plain(v)]));
  }
  return value;
}

const decoders = new Map(); // channel id -> (bytes) => object
function decoderFor(channel, schemasById) {
  if (decoders.has(channel.id)) return decoders.get(channel.id);
  let fn;
  const schema = schemasById.get(channel.schemaId);
  if (!decode) {
    fn = () => undefined;
  } else if (channel.messageEncoding !== "cdr") {
    throw new Error(`${channel.topic}: message encoding "${channel.messageEncoding}", expected "cdr"`);
  } else if (schema === undefined) {
    throw new Error(`${channel.topic}: no schema (schema id ${channel.schemaId})`);
  } else if (schema.encoding !== "omgidl") {
    throw new Error(`${channel.topic}: schema encoding "${schema.encoding}", expected "omgidl"`);
  } else {
    const text = new TextDecoder().decode(schema.data);
    const reader = new MessageReader(schema.name, parseIDL(text));
    fn = (bytes) => reader.readMessage(bytes);
  }
  decoders.set(channel.id, fn);
  return fn;
}

async function readIndexed(handle, size) {
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle, size),
    decompressHandlers,
  });
  const topics = {};
  const samples = {};
  let messages = 0;
  let lastLogTime = -1n;
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(m.channelId);
    if (channel === undefined) throw new Error(`message on unknown channel ${m.channelId}`);
    if (m.logTime < lastLogTime) throw new Error(`messages out of log-time order at ${m.logTime}`);
    lastLogTime = m.logTime;
    const decoded = decoderFor(channel, reader.schemasById)(m.data);
    topics[channel.topic] = (topics[channel.topic] ?? 0) + 1;
    if (!(channel.topic in samples)) samples[channel.topic] = plain(decoded ?? null);
    ++messages;
  }
  let metadata = 0;
  for await (const _ of reader.readMetadata()) ++metadata;
  const statistics = reader.statistics;
  if (statistics !== undefined && statistics.messageCount !== BigInt(messages)) {
    throw new Error(`Statistics count ${statistics.messageCount} messages, read ${messages}`);
  }
  return {
    messages,
    topics,
    samples,
    metadata,
    chunks: reader.chunkIndexes.length,
    library: reader.header.library,
    profile: reader.header.profile,
  };
}

async function readStream(handle, size) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  const topics = {};
  const channels = new Map();
  let messages = 0;
  const block = new Uint8Array(1 << 20);
  for (let offset = 0; offset < size; ) {
    const { bytesRead } = await handle.read(block, 0, block.length, offset);
    if (bytesRead === 0) throw new Error(`unexpected end of file at ${offset}`);
    offset += bytesRead;
    reader.append(block.subarray(0, bytesRead));
    for (let record; (record = reader.nextRecord()); ) {
      if (record.type === "Channel") channels.set(record.id, record);
      if (record.type === "Message") {
        const channel = channels.get(record.channelId);
        if (channel === undefined) throw new Error(`stream: message on unknown channel ${record.channelId}`);
        topics[channel.topic] = (topics[channel.topic] ?? 0) + 1;
        ++messages;
      }
    }
  }
  if (!reader.done()) throw new Error("stream: the file ends before its footer and closing magic");
  return { messages, topics };
}

function compare(result, expected) {
  const problems = [];
  if (expected.messages !== undefined && expected.messages !== result.messages) {
    problems.push(`messages: expected ${expected.messages}, read ${result.messages}`);
  }
  for (const [topic, n] of Object.entries(expected.topics ?? {})) {
    if (result.topics[topic] !== n) problems.push(`topic ${topic}: expected ${n}, read ${result.topics[topic]}`);
  }
  for (const [topic, fields] of Object.entries(expected.first ?? {})) {
    const got = result.samples[topic];
    for (const [field, want] of Object.entries(fields)) {
      const have = got === undefined ? undefined : got[field];
      if (JSON.stringify(have) !== JSON.stringify(want)) {
        problems.push(`${topic}.${field}: expected ${JSON.stringify(want)}, decoded ${JSON.stringify(have)}`);
      }
    }
  }
  return problems;
}

try {
  const handle = await open(bagPath, "r");
  try {
    const { size } = await handle.stat();
    const indexed = await readIndexed(handle, size);
    const stream = await readStream(handle, size);
    if (stream.messages !== indexed.messages) {
      throw new Error(`indexed reader read ${indexed.messages} messages, stream reader ${stream.messages}`);
    }
    const result = { file: bagPath, bytes: size, ...indexed, stream_messages: stream.messages };
    if (expectPath !== undefined) {
      const problems = compare(result, JSON.parse(readFileSync(expectPath, "utf8")));
      result.expectation = problems.length === 0 ? "met" : problems;
      process.stdout.write(JSON.stringify(result, null, 2) + "\n");
      if (problems.length > 0) process.exit(1);
    } else {
      process.stdout.write(JSON.stringify(result, null, 2) + "\n");
    }
  } finally {
    await handle.close();
  }
} catch (e) {
  process.stderr.write(`mcap-check: ${bagPath}: ${e?.stack ?? e}\n`);
  process.exit(1);
}
