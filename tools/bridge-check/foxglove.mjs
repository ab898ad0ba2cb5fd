#!/usr/bin/env node
// Drives what Foxglove's app does with singularis bridge besides subscribing, through
// @foxglove/ws-protocol's FoxgloveClient (as the app's WebSocket player does): it reads the
// serverInfo capabilities, subscribes to the robot's channels (/robot_description, /joint_states,
// /tf: ros2msg, decoded with @foxglove/rosmsg2-serialization) and to the torque commands
// (omgidl), records the server's time messages, asks for every parameter (getParameters) and
// tries to set one (setParameters), and, once --switch-after joint states have come, advertises
// singularis/switch/request with encoding json (what the Publish panel does) and publishes
// {"activate": [NAME]} for each --switch NAME in turn (one after the answer to the previous),
// plus a publish on a topic the bridge does not take. One JSON line per event:
//   {serverInfo}, {channel}, {time: ns}, {message: {topic, logTime, value}} (the decoded sample:
//   64-bit integers as strings), {status: {level, message}}, {parameters: [...], id},
//   {published: {topic, payload, at: joint states seen}}
// then {"summary": {...}} when the server closes the connection.
//
// Usage: node foxglove.mjs URL OUT.jsonl [--ready FILE] [--switch NAME]... [--switch-after N]
import { createWriteStream, writeFileSync } from "node:fs";
import { plain } from "../mcap-check/plain.mjs";

function die(message) {
  process.stderr.write(`bridge-check foxglove: ${message}\n`);
  process.exit(1);
}

let FoxgloveClient, WebSocket, parseIDL, IdlReader, parseRosMsg, Ros2Reader;
try {
  const wsProtocol = await import("@foxglove/ws-protocol");
  FoxgloveClient = wsProtocol.FoxgloveClient ?? wsProtocol.default.FoxgloveClient;
  ({ default: WebSocket } = await import("ws"));
  ({ parseIDL } = await import("@foxglove/omgidl-parser"));
  ({ MessageReader: IdlReader } = await import("@foxglove/omgidl-serialization"));
  ({ parse: parseRosMsg } = await import("@foxglove/rosmsg"));
  ({ MessageReader: Ros2Reader } = await import("@foxglove/rosmsg2-serialization"));
} catch (err) {
  die(`cannot load the npm packages (${err.message}); run tools/setup.sh`);
}

const args = process.argv.slice(2);
const positional = [];
let readyFile = null;
const switches = [];
let switchAfter = 200;
for (let i = 0; i < args.length; ++i) {
  if (args[i] === "--ready") readyFile = args[++i];
  else if (args[i] === "--switch") switches.push(args[++i]);
  else if (args[i] === "--switch-after") switchAfter = Number(args[++i]);
  else positional.push(args[i]);
}
if (positional.length !== 2) die("usage: node foxglove.mjs URL OUT.jsonl [--ready FILE] [--switch NAME]... [--switch-after N]");
const [url, outPath] = positional;
const out = createWriteStream(outPath);
const emit = (o) => out.write(JSON.stringify(o) + "\n");

const WANT = ["/robot_description", "/joint_states", "/tf", "torque"];
const socket = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws: socket });
const channels = new Map();
const bySub = new Map();
const counts = {};
let jointStates = 0;
let times = 0;
let ready = false;
let switchChannel = null;
let pending = [...switches];
let waitingAnswer = false;

function publishNext() {
  if (waitingAnswer || pending.length === 0) return;
  if (switchChannel == null) {
    switchChannel = client.advertise({ topic: "singularis/switch/request", encoding: "json", schemaName: "singularis::msg::SwitchRequest" });
    // A topic the bridge does not take: refused with a status.
    client.advertise({ topic: "torque", encoding: "json", schemaName: "singularis::msg::JointTorqueCommand" });
  }
  const name = pending.shift();
  const payload = JSON.stringify({ activate: [name] });
  waitingAnswer = true;
  client.sendMessage(switchChannel, new TextEncoder().encode(payload));
  emit({ published: { topic: "singularis/switch/request", payload, at: jointStates } });
}

client.on("error", (err) => die(`connection error: ${err?.message ?? err}`));
client.on("serverInfo", (info) => {
  emit({ serverInfo: info });
  if (info.capabilities.includes("parameters")) {
    client.getParameters([], "all");
    client.setParameters([{ name: "/paper/law", value: "dls" }], "set");
  }
});
client.on("status", (s) => {
  emit({ status: { level: s.level, message: s.message } });
  if (waitingAnswer && /^(switched|singularis switch)/.test(s.message)) {
    waitingAnswer = false;
    publishNext();
  }
});
client.on("time", ({ timestamp }) => {
  ++times;
  emit({ time: timestamp.toString() });
});
client.on("parameterValues", ({ parameters, id }) => emit({ parameters, id }));
client.on("advertise", (list) => {
  for (const channel of list) {
    emit({ channel });
    if (!WANT.includes(channel.topic)) continue;
    let reader;
    try {
      reader = channel.schemaEncoding === "ros2msg" ? new Ros2Reader(parseRosMsg(channel.schema, { ros2: true }))
                                                   : new IdlReader(channel.schemaName, parseIDL(channel.schema));
    } catch (err) {
      die(`channel ${channel.topic}: schema ${channel.schemaName} (${channel.schemaEncoding}) does not parse: ${err.message}`);
    }
    channels.set(channel.id, { channel, reader });
    counts[channel.topic] = 0;
    bySub.set(client.subscribe(channel.id), channel.id);
  }
  if (!ready && readyFile && WANT.every((t) => [...channels.values()].some((c) => c.channel.topic === t))) {
    ready = true;
    socket.once("pong", () => writeFileSync(readyFile, "ready\n"));
    socket.ping();
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const c = channels.get(bySub.get(subscriptionId));
  if (!c) die(`message for unknown subscription ${subscriptionId}`);
  const value = c.reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  ++counts[c.channel.topic];
  const v = plain(value);
  if (c.channel.topic === "torque") emit({ message: { topic: "torque", logTime: timestamp.toString(), value: { stamp: v.stamp, source: v.source } } });
  else emit({ message: { topic: c.channel.topic, logTime: timestamp.toString(), value: v } });
  if (c.channel.topic === "/joint_states" && ++jointStates === switchAfter) publishNext();
});
client.on("close", () => {
  out.end(JSON.stringify({ summary: { counts, times, jointStates, unsent: pending } }) + "\n", () => process.exit(0));
});
