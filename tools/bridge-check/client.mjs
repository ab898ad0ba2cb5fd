#!/usr/bin/env node
// A client of singularis bridge written with Foxglove's own packages: @foxglove/ws-protocol's
// FoxgloveClient over the `ws` WebSocket, @foxglove/omgidl-parser and
// @foxglove/omgidl-serialization's MessageReader for the advertised omgidl schemas, and
// @foxglove/rosmsg with @foxglove/rosmsg2-serialization for the ros2msg ones (the robot's
// /robot_description, /joint_states, /tf). For the tests and the figures (tests/bridge, bench/bridge).
//
// It connects, checks each advertised channel (encoding "cdr", schemaEncoding "omgidl" or
// "ros2msg", a schema that parses), subscribes to every channel, decodes every message, and writes one JSON line per
// message: {topic, logTime (the frame's timestamp, ns), recvNs (this process's wall clock at
// reception, ns since the Unix epoch), cycle (stamp.cycle of the decoded sample, when it has
// one), bytes (the payload, base64), message (the decoded sample: 64-bit integers as decimal
// strings, typed arrays as arrays, as tools/mcap-check prints them)}; then, when the server closes the connection, one line
// {"summary": {serverInfo, channels, received: {topic: n}, decodeErrors}}.
//
// Usage: node client.mjs URL OUT.jsonl [--ready FILE] [--expect A,B,...] [--skip A,B,...] [--no-bytes] [--no-decode]
//   --skip A,B     do not subscribe to these channels (still listed in the summary's channels)
//   --ready FILE   written once every --expect topic is advertised and the server has handled the
//                  subscriptions (it answered a ping sent after them)
//   --no-bytes     leave the payloads and decoded samples out of the lines (the figures need only the times)
//   --no-decode    do not decode the messages (bench/bridge: the transport's latency, not the decoder's)
// Exit 0 after the server closed the connection, 1 on an error (stderr: "bridge-check: ...").

import { createWriteStream, writeFileSync } from "node:fs";
import { performance } from "node:perf_hooks";
import { plain } from "../mcap-check/plain.mjs";

function die(message) {
  process.stderr.write(`bridge-check: ${message}\n`);
  process.exit(1);
}

let FoxgloveClient, WebSocket, parseIDL, MessageReader, parseRosMsg, Ros2Reader;
try {
  const wsProtocol = await import("@foxglove/ws-protocol");
  FoxgloveClient = wsProtocol.FoxgloveClient ?? wsProtocol.default.FoxgloveClient;
  ({ default: WebSocket } = await import("ws"));
  ({ parseIDL } = await import("@foxglove/omgidl-parser"));
  ({ MessageReader } = await import("@foxglove/omgidl-serialization"));
  ({ parse: parseRosMsg } = await import("@foxglove/rosmsg"));
  ({ MessageReader: Ros2Reader } = await import("@foxglove/rosmsg2-serialization"));
} catch (err) {
  die(`cannot load the npm packages (${err.message}); run tools/setup.sh (npm ci --prefix tools/bridge-check)`);
}

const args = process.argv.slice(2);
const positional = [];
let readyFile = null;
let expect = [];
let skip = [];
let withBytes = true;
let decode = true;
for (let i = 0; i < args.length; ++i) {
  if (args[i] === "--ready") readyFile = args[++i];
  else if (args[i] === "--expect") expect = args[++i].split(",").filter((s) => s.length > 0);
  else if (args[i] === "--skip") skip = args[++i].split(",").filter((s) => s.length > 0);
  else if (args[i] === "--no-bytes") withBytes = false;
  else if (args[i] === "--no-decode") decode = false;
  else positional.push(args[i]);
}
if (positional.length !== 2)
  die("usage: node client.mjs URL OUT.jsonl [--ready FILE] [--expect A,B] [--no-bytes] [--no-decode]");
const [url, outPath] = positional;

const out = createWriteStream(outPath);
const channels = new Map(); // channel id -> {channel, reader}
const bySubscription = new Map(); // subscription id -> channel id
const received = {};
let serverInfo = null;
let decodeErrors = 0;
let ready = false;

const wallNs = () => BigInt(Math.round((performance.timeOrigin + performance.now()) * 1e6));

const socket = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws: socket });
client.on("error", (err) => die(`connection error: ${err?.message ?? err}`));
client.on("serverInfo", (info) => {
  serverInfo = info;
});
client.on("status", (s) => process.stderr.write(`bridge-check: server status ${s.level}: ${s.message}\n`));
client.on("advertise", (list) => {
  for (const channel of list) {
    if (channel.encoding !== "cdr") die(`channel ${channel.topic}: encoding '${channel.encoding}', expected cdr`);
    if (channel.schemaEncoding !== "omgidl" && channel.schemaEncoding !== "ros2msg")
      die(`channel ${channel.topic}: schemaEncoding '${channel.schemaEncoding}', expected omgidl or ros2msg`);
    let reader;
    try {
      reader = channel.schemaEncoding === "omgidl" ? new MessageReader(channel.schemaName, parseIDL(channel.schema))
                                                   : new Ros2Reader(parseRosMsg(channel.schema, { ros2: true }));
    } catch (err) {
      die(`channel ${channel.topic}: schema '${channel.schemaName}' does not parse: ${err.message}`);
    }
    channels.set(channel.id, { channel, reader });
    received[channel.topic] = 0;
    if (!skip.includes(channel.topic)) bySubscription.set(client.subscribe(channel.id), channel.id);
  }
  const topics = new Set([...channels.values()].map((c) => c.channel.topic));
  if (!ready && readyFile && expect.every((t) => topics.has(t))) {
    ready = true;
    // The server handles a connection's frames in order: its pong to this ping proves that it
    // has handled the subscribe requests sent before it.
    socket.once("pong", () => writeFileSync(readyFile, "ready\n"));
    socket.ping();
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const recvNs = wallNs();
  const c = channels.get(bySubscription.get(subscriptionId));
  if (!c) die(`message for unknown subscription ${subscriptionId}`);
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  let cycle = null;
  let m = null;
  if (decode) try {
    m = c.reader.readMessage(bytes);
    if (m?.stamp?.cycle !== undefined) cycle = m.stamp.cycle.toString();
  } catch (err) {
    ++decodeErrors;
  }
  ++received[c.channel.topic];
  const line = { topic: c.channel.topic, logTime: timestamp.toString(), recvNs: recvNs.toString(), cycle };
  if (withBytes) {
    line.bytes = Buffer.from(bytes).toString("base64");
    line.message = plain(m);
  }
  out.write(JSON.stringify(line) + "\n");
});
client.on("close", () => {
  const summary = {
    serverInfo,
    channels: [...channels.values()].map((c) => c.channel),
    received,
    decodeErrors,
  };
  out.end(JSON.stringify({ summary }) + "\n", () => process.exit(0));
});
