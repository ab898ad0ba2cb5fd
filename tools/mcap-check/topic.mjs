#!/usr/bin/env node
// The messages of one topic of an MCAP file, decoded, one JSON line each ({topic, logTime,
// message}: 64-bit integers as decimal strings), read through the file's index with @mcap/core
// and decoded with @foxglove/omgidl-serialization (or @foxglove/rosmsg2-serialization for a
// ros2msg schema). A quicker reader than check.mjs for a test that needs one topic of a long
// recording (check.mjs validates and decodes every record).
//
// Usage: node topic.mjs FILE.mcap TOPIC   Exit 1 with "mcap-check topic: <reason>" on an error.
import { readFileSync } from "node:fs";
import { plain } from "./plain.mjs";

function die(message) {
  process.stderr.write(`mcap-check topic: ${message}\n`);
  process.exit(1);
}

const [path, topic] = process.argv.slice(2);
if (!path || !topic) die("usage: node topic.mjs FILE.mcap TOPIC");
let core, parseIDL, MessageReader, parseRosMsg, Ros2Reader, fzstd, lz4;
try {
  core = await import("@mcap/core");
  ({ parseIDL } = await import("@foxglove/omgidl-parser"));
  ({ MessageReader } = await import("@foxglove/omgidl-serialization"));
  ({ parse: parseRosMsg } = await import("@foxglove/rosmsg"));
  ({ MessageReader: Ros2Reader } = await import("@foxglove/rosmsg2-serialization"));
  fzstd = await import("fzstd");
  ({ default: lz4 } = await import("lz4js"));
} catch (err) {
  die(`cannot load the npm packages (${err.message}); run tools/setup.sh`);
}
let bytes;
try {
  bytes = new Uint8Array(readFileSync(path));
} catch (err) {
  die(`cannot read ${path}: ${err.message}`);
}
const reader = await core.McapIndexedReader.Initialize({
  readable: { size: async () => BigInt(bytes.byteLength), read: async (o, n) => bytes.subarray(Number(o), Number(o + n)) },
  decompressHandlers: {
    zstd: (b, n) => fzstd.decompress(b, new Uint8Array(Number(n))),
    lz4: (b, n) => lz4.decompress(b, Number(n)),
  },
}).catch((err) => die(`${path}: ${err.message}`));
const decoders = new Map();
for (const [id, ch] of reader.channelsById) {
  if (ch.topic !== topic) continue;
  const schema = reader.schemasById.get(ch.schemaId);
  const text = new TextDecoder().decode(schema.data);
  decoders.set(id, schema.encoding === "ros2msg" ? new Ros2Reader(parseRosMsg(text, { ros2: true }))
                                                 : new MessageReader(schema.name, parseIDL(text)));
}
if (decoders.size === 0) die(`${path} has no topic '${topic}'`);
for await (const m of reader.readMessages({ topics: [topic] }))
  process.stdout.write(JSON.stringify({ topic, logTime: m.logTime.toString(), message: plain(decoders.get(m.channelId).readMessage(m.data)) }) + "\n");
