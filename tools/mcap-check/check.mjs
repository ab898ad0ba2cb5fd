#!/usr/bin/env node
// Conformance check of an MCAP file with the reference TypeScript implementation:
//   - @mcap/core McapStreamReader reads every record in file order (CRCs validated), and, when
//     the file has a summary with chunk indexes, McapIndexedReader reads every message again
//     through the index (chunk CRCs validated); both must agree;
//   - every channel's schema must be "omgidl" (parsed by @foxglove/omgidl-parser) or "ros2msg"
//     (the robot's ROS 2 channels: parsed by @foxglove/rosmsg) with message_encoding "cdr", and
//     every message is decoded by @foxglove/omgidl-serialization's or
//     @foxglove/rosmsg2-serialization's MessageReader (the readers Foxglove uses);
//   - the Statistics record, when present, must match what was read;
//   - Attachment records are listed (name, media type, size) in the summary line.
// Output: one JSON line per message {topic, channelId, schema, logTime, publishTime, sequence,
// message} (64-bit integers as decimal strings, typed arrays as arrays), then one line
// {"summary": {...}}. Exit 0 on success; exit 1 with "mcap-check: <reason>" on stderr otherwise.
//
// Usage: node check.mjs FILE.mcap [--quiet] [--bytes]   (--quiet: only the summary line; --bytes:
// each message line also carries its payload, base64, as "bytes", and one line
// {"channel": {topic, schemaName, schema}} per channel, the schema's text, comes first)

import { open } from "node:fs/promises";
import { createRequire } from "node:module";
import { plain } from "./plain.mjs";

function die(message) {
  process.stderr.write(`mcap-check: ${message}\n`);
  process.exit(1);
}

async function load() {
  try {
    const require = createRequire(import.meta.url);
    const core = await import("@mcap/core");
    const { parseIDL } = await import("@foxglove/omgidl-parser");
    const { MessageReader } = await import("@foxglove/omgidl-serialization");
    const { parse: parseRosMsg } = await import("@foxglove/rosmsg");
    const { MessageReader: Ros2Reader } = await import("@foxglove/rosmsg2-serialization");
    const lz4 = require("lz4js");
    const fzstd = await import("fzstd");
    return { core, parseIDL, MessageReader, parseRosMsg, Ros2Reader, lz4, fzstd };
  } catch (err) {
    die(
      `cannot load the npm packages (${err.message}); run tools/setup.sh ` +
        `(it runs npm ci --prefix tools/mcap-check)`,
    );
  }
}

const args = process.argv.slice(2);
const quiet = args.includes("--quiet");
const withBytes = args.includes("--bytes");
const files = args.filter((a) => !a.startsWith("--"));
if (files.length !== 1) die("usage: node check.mjs FILE.mcap [--quiet] [--bytes]");
const path = files[0];

const { core, parseIDL, MessageReader, parseRosMsg, Ros2Reader, lz4, fzstd } = await load();

const decompressHandlers = {
  lz4: (buffer, decompressedSize) => {
    const out = lz4.decompress(buffer, Number(decompressedSize));
    if (out.length !== Number(decompressedSize))
      throw new Error(`lz4 chunk gave ${out.length} bytes, expected ${decompressedSize}`);
    return out;
  },
  zstd: (buffer, decompressedSize) => {
    const out = fzstd.decompress(buffer, new Uint8Array(Number(decompressedSize)));
    if (out.length !== Number(decompressedSize))
      throw new Error(`zstd chunk gave ${out.length} bytes, expected ${decompressedSize}`);
    return out;
  },
};

let handle;
try {
  handle = await open(path, "r");
} catch (err) {
  die(`cannot open ${path}: ${err.message}`);
}
const size = (await handle.stat()).size;
const bytes = new Uint8Array(size);
await handle.read(bytes, 0, size, 0);

// Pass 1: stream reader over the whole file.
const schemas = new Map();
const channels = new Map();
const streamMessages = [];
let header;
let statistics;
let chunkCount = 0;
let metadataCount = 0;
const attachments = [];
let sawDataEnd = false;
let sawFooter = false;
try {
  const stream = new core.McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: true });
  stream.append(bytes);
  for (let record; (record = stream.nextRecord()); ) {
    switch (record.type) {
      case "Header":
        header = record;
        break;
      case "Schema":
        schemas.set(record.id, record);
        break;
      case "Channel":
        channels.set(record.id, record);
        break;
      case "Message":
        streamMessages.push(record);
        break;
      case "Chunk":
        chunkCount++;
        break;
      case "Metadata":
        metadataCount++;
        break;
      case "Attachment":
        attachments.push({ name: record.name, mediaType: record.mediaType, size: record.data.length });
        break;
      case "Statistics":
        statistics = record;
        break;
      case "DataEnd":
        sawDataEnd = true;
        break;
      case "Footer":
        sawFooter = true;
        break;
      default:
        break;
    }
  }
  if (!stream.done()) die(`${path}: the stream reader did not reach the end of the file (truncated?)`);
} catch (err) {
  die(`${path}: McapStreamReader failed: ${err.message}`);
}
if (!header) die(`${path}: no Header record`);
if (!sawDataEnd) die(`${path}: no DataEnd record`);
if (!sawFooter) die(`${path}: no Footer record`);

// Decoders per channel.
const readers = new Map();
for (const [id, channel] of channels) {
  const schema = schemas.get(channel.schemaId);
  if (!schema) die(`${path}: channel ${id} (${channel.topic}) has schema id ${channel.schemaId}, which is not defined`);
  if (schema.encoding !== "omgidl" && schema.encoding !== "ros2msg")
    die(`${path}: schema ${schema.id} encoding is "${schema.encoding}", expected "omgidl" or "ros2msg"`);
  if (channel.messageEncoding !== "cdr") die(`${path}: channel ${id} message encoding is "${channel.messageEncoding}", expected "cdr"`);
  try {
    const text = new TextDecoder().decode(schema.data);
    readers.set(id, schema.encoding === "omgidl" ? new MessageReader(schema.name, parseIDL(text))
                                                 : new Ros2Reader(parseRosMsg(text, { ros2: true })));
  } catch (err) {
    die(`${path}: schema ${schema.id} (${schema.name}) does not parse as ${schema.encoding}: ${err.message}`);
  }
  if (withBytes && !quiet) {
    const schemaText = new TextDecoder().decode(schema.data);
    console.log(JSON.stringify({ channel: { topic: channel.topic, schemaName: schema.name, schemaEncoding: schema.encoding, schema: schemaText } }));
  }
}

function decode(record) {
  const channel = channels.get(record.channelId);
  if (!channel) die(`${path}: message on undefined channel ${record.channelId}`);
  let message;
  try {
    message = readers.get(record.channelId).readMessage(record.data);
  } catch (err) {
    die(`${path}: cannot decode message seq ${record.sequence} on ${channel.topic}: ${err.message}`);
  }
  return {
    topic: channel.topic,
    channelId: record.channelId,
    schema: schemas.get(channel.schemaId).name,
    logTime: record.logTime.toString(),
    publishTime: record.publishTime.toString(),
    sequence: record.sequence,
    message: plain(message),
    ...(withBytes ? { bytes: Buffer.from(record.data).toString("base64") } : {}),
  };
}

const key = (r) => `${r.channelId}/${r.sequence}/${r.logTime}`;
const decodedStream = streamMessages.map(decode);

// Pass 2: the indexed reader, when the file is indexed.
let indexed = false;
let output = decodedStream;
let indexedChunks = 0;
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
let reader;
try {
  reader = await core.McapIndexedReader.Initialize({ readable, decompressHandlers });
} catch (err) {
  reader = undefined;  // no summary: the stream pass is the check
  if (statistics) die(`${path}: the file has a Statistics record but McapIndexedReader failed: ${err.message}`);
}
if (reader && reader.chunkIndexes.length > 0) {
  indexed = true;
  indexedChunks = reader.chunkIndexes.length;
  const viaIndex = [];
  try {
    for await (const record of reader.readMessages({ validateCrcs: true })) viaIndex.push(record);
  } catch (err) {
    die(`${path}: McapIndexedReader.readMessages failed: ${err.message}`);
  }
  if (viaIndex.length !== streamMessages.length)
    die(`${path}: indexed reader found ${viaIndex.length} messages, stream reader ${streamMessages.length}`);
  const streamKeys = new Map(streamMessages.map((r) => [key(r), r]));
  for (const r of viaIndex) {
    const s = streamKeys.get(key(r));
    if (!s) die(`${path}: message ${key(r)} found through the index but not in the stream`);
    if (Buffer.compare(Buffer.from(s.data), Buffer.from(r.data)) !== 0) die(`${path}: message ${key(r)} differs between readers`);
  }
  for (let i = 1; i < viaIndex.length; i++)
    if (viaIndex[i].logTime < viaIndex[i - 1].logTime) die(`${path}: indexed reader returned messages out of log-time order`);
  if (reader.chunkIndexes.length !== chunkCount)
    die(`${path}: ${reader.chunkIndexes.length} chunk indexes for ${chunkCount} chunks`);
  output = viaIndex.map(decode);
}

// Statistics must match what was read.
if (statistics) {
  const counts = {};
  for (const r of streamMessages) counts[r.channelId] = (counts[r.channelId] ?? 0) + 1;
  const fail = (what, want, got) => die(`${path}: Statistics ${what} is ${want}, the file holds ${got}`);
  if (statistics.messageCount !== BigInt(streamMessages.length)) fail("messageCount", statistics.messageCount, streamMessages.length);
  if (statistics.channelCount !== channels.size) fail("channelCount", statistics.channelCount, channels.size);
  if (statistics.schemaCount !== schemas.size) fail("schemaCount", statistics.schemaCount, schemas.size);
  if (statistics.chunkCount !== chunkCount) fail("chunkCount", statistics.chunkCount, chunkCount);
  if (statistics.metadataCount !== metadataCount) fail("metadataCount", statistics.metadataCount, metadataCount);
  if (statistics.attachmentCount !== attachments.length)
    fail("attachmentCount", statistics.attachmentCount, attachments.length);
  for (const [id, n] of statistics.channelMessageCounts)
    if (n !== BigInt(counts[id] ?? 0)) fail(`channelMessageCounts[${id}]`, n, counts[id] ?? 0);
  if (streamMessages.length > 0) {
    const times = streamMessages.map((r) => r.logTime);
    const min = times.reduce((a, b) => (b < a ? b : a));
    const max = times.reduce((a, b) => (b > a ? b : a));
    if (statistics.messageStartTime !== min) fail("messageStartTime", statistics.messageStartTime, min);
    if (statistics.messageEndTime !== max) fail("messageEndTime", statistics.messageEndTime, max);
  }
}

if (!quiet) for (const line of output) process.stdout.write(JSON.stringify(line) + "\n");
const perTopic = {};
for (const r of output) perTopic[r.topic] = (perTopic[r.topic] ?? 0) + 1;
process.stdout.write(
  JSON.stringify({
    summary: {
      file: path,
      profile: header.profile,
      library: header.library,
      messages: output.length,
      channels: channels.size,
      schemas: schemas.size,
      chunks: chunkCount,
      metadata: metadataCount,
      attachments,
      indexed,
      indexedChunks,
      statistics: statistics ? plain(statistics) : null,
      perTopic,
    },
  }) + "\n",
);
await handle.close();
