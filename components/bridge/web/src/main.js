// The Singularis web view: served by `singularis bridge` at http://ADDRESS:PORT/, it connects back
// to the same port with the Foxglove WebSocket protocol (@foxglove/ws-protocol's FoxgloveClient),
// draws the arm from /robot_description and /joint_states, plots the position error and the
// joint torques (the torque commands' `error` and `tau`), the singular-region factors over their
// thresholds (region_state), shows the active controller (the commands' `source`) with a button
// per member of the deployment's switch groups (serverInfo metadata `switch_groups`), which asks
// the bridge for the switch (clientPublish on singularis/switch/request: the bridge sends it as
// `singularis switch` does). The same page replays a recording: the bridge's --recording
// (/recording.mcap) or a local file, read with @mcap/core.
import { FoxgloveClient } from "@foxglove/ws-protocol";
import { ArmView } from "./arm.js";
import { makeDecoder, stampNs } from "./decode.js";
import { Plot } from "./plots.js";
import { openRecording } from "./replay.js";

const $ = (id) => document.getElementById(id);
const arm = new ArmView($("view"));
const REGION_NAMES = ["wrist", "elbow", "shoulder", "generic"];
const plots = {
  error: new Plot($("plot-error"), { series: ["|e| position"], min: 0 }),
  torque: new Plot($("plot-torque"), { series: ["τ1", "τ2", "τ3", "τ4", "τ5", "τ6"] }),
  regions: new Plot($("plot-regions"), {
    series: REGION_NAMES,
    bands: [{ lo: -1, hi: 1, color: "rgba(220, 80, 80, 0.22)" }],
    clamp: [-4, 4],
    min: -4,
    max: 4,
  }),
};
plots.torque.legend($("legend-torque"));
plots.regions.legend($("legend-regions"));

// What the page shows, for people and for the browser test (window.singularisView).
const view = {
  mode: "live",
  connected: false,
  serverInfo: null,
  channels: [],
  received: {},
  active: [],         // controllers that wrote the newest commands
  groups: {},         // switch group -> members
  messages: [],       // status messages from the bridge
  simTime: null,
  replay: null,       // {start, end, t, playing}
};

function show(text) {
  view.messages.push(text);
  if (view.messages.length > 20) view.messages.shift();
  $("messages").textContent = view.messages.slice(-3).join("\n");
}

// One decoded message, live or replayed.
const latestSource = new Map(); // torque topic -> controller name of its newest command
function dispatch(topic, schemaName, m, count = true) {
  if (count) view.received[topic] = (view.received[topic] ?? 0) + 1;
  if (topic === "/robot_description") {
    arm.setUrdf(m.data);
  } else if (schemaName === "sensor_msgs/msg/JointState") {
    arm.setJointState(stampNs(m.header.stamp).toString(), m.name, Array.from(m.position));
  } else if (schemaName === "singularis::msg::JointTorqueCommand") {
    const t = m.stamp.time;
    const e = m.error;
    plots.error.add(t, [Math.hypot(e[0], e[1], e[2]) * 1000]);
    plots.torque.add(t, Array.from(m.tau).slice(0, Math.min(6, m.dof)));
    latestSource.set(topic, m.source);
    setActive([...latestSource.values()].filter((s) => s));
  } else if (schemaName === "singularis::msg::RegionState") {
    const values = REGION_NAMES.map(() => null);
    for (let k = 0; k < m.count; ++k) {
      const r = m.regions[k];
      if (r.kind < values.length && r.threshold > 0) values[r.kind] = r.factor / r.threshold;
    }
    plots.regions.add(m.stamp.time, values);
  }
}

function setActive(names) {
  const key = names.join(",");
  if (key === view.active.join(",")) return;
  view.active = names;
  $("active").textContent = `active: ${names.length ? names.join(", ") : "–"}`;
  for (const b of document.querySelectorAll("#controllers button"))
    b.classList.toggle("active", names.includes(b.dataset.name));
}

// ---- live: the bridge's WebSocket -----------------------------------------------------------
let client = null;
let latestJointState = null; // {c, bytes}: the newest /joint_states, decoded at the next frame

function decodeAndDispatch(c, bytes) {
  try {
    dispatch(c.channel.topic, c.channel.schemaName, c.decode(bytes), false);
  } catch (err) {
    show(`${c.channel.topic}: cannot decode: ${err.message}`);
  }
}
let switchChannel = null;
const liveChannels = new Map(); // channel id -> {channel, decode}
const bySubscription = new Map();
const WANTED = new Set([
  "std_msgs/msg/String",
  "sensor_msgs/msg/JointState",
  "singularis::msg::JointTorqueCommand",
  "singularis::msg::RegionState",
]);

function wanted(channel) {
  return channel.topic === "/robot_description" || (channel.schemaName !== "std_msgs/msg/String" && WANTED.has(channel.schemaName));
}

function buttons(metadata) {
  const groups = {};
  for (const g of (metadata?.switch_groups ?? "").split(";").filter((s) => s)) {
    const [name, members] = g.split("=");
    groups[name] = members.split(",");
  }
  view.groups = groups;
  const box = $("controllers");
  for (const b of box.querySelectorAll("button")) b.remove();
  const canPublish = view.serverInfo?.capabilities?.includes("clientPublish");
  for (const members of Object.values(groups))
    for (const name of members) {
      const b = document.createElement("button");
      b.textContent = name;
      b.dataset.name = name;
      b.disabled = !canPublish;
      b.title = canPublish ? `switch to ${name}` : "this bridge does not take switch requests (--read-only)";
      b.addEventListener("click", () => requestSwitch(name));
      box.appendChild(b);
    }
  setActive(view.active.length ? view.active : (metadata?.start_active ?? "").split(",").filter((s) => s));
}

function requestSwitch(name) {
  if (!client) return;
  if (switchChannel == null)
    switchChannel = client.advertise({
      topic: "singularis/switch/request",
      encoding: "json",
      schemaName: "singularis::msg::SwitchRequest",
    });
  client.sendMessage(switchChannel, new TextEncoder().encode(JSON.stringify({ activate: [name] })));
  show(`asked to activate ${name}`);
}

function connect() {
  // At most 60 messages a second per channel (the bridge thins the rest: ?rate=60): a page on a
  // busy machine keeps up with a 1 kHz loop; the arm and the plots need no more.
  const url = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/?rate=60`;
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  client = new FoxgloveClient({ ws });
  switchChannel = null;
  liveChannels.clear();
  bySubscription.clear();
  client.on("open", () => {
    view.connected = true;
    $("state").textContent = `connected to ${location.host}`;
  });
  client.on("serverInfo", (info) => {
    view.serverInfo = info;
    const md = info.metadata ?? {};
    $("state").textContent = `${md.deployment ?? "bridge"} · domain ${md.domain ?? "?"} · ${md.time_mode ?? ""}`;
    buttons(md);
  });
  client.on("status", (s) => show(s.message));
  client.on("time", ({ timestamp }) => {
    view.simTime = timestamp.toString();
    const epoch = BigInt(view.serverInfo?.metadata?.log_time_epoch_ns ?? "0");
    if (view.mode === "live" && epoch > 0n) $("clock").textContent = `t = ${(Number(timestamp - epoch) / 1e9).toFixed(3)} s (simulated)`;
  });
  client.on("advertise", (list) => {
    for (const channel of list) {
      view.channels.push({ topic: channel.topic, schemaName: channel.schemaName });
      if (!wanted(channel)) continue;
      let decode;
      try {
        decode = makeDecoder(channel);
      } catch (err) {
        show(`${channel.topic}: ${err.message}`);
        continue;
      }
      liveChannels.set(channel.id, { channel, decode });
      bySubscription.set(client.subscribe(channel.id), channel.id);
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    if (view.mode !== "live") return;
    const c = liveChannels.get(bySubscription.get(subscriptionId));
    if (!c) return;
    // Keep up with a 1 kHz loop: the arm needs only the newest joint state of each frame (decoded
    // when the frame is drawn), the plots one sample per 5 ms of the frames' time (their pixel
    // resolution over a 10 s window); the rest is not decoded.
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    view.received[c.channel.topic] = (view.received[c.channel.topic] ?? 0) + 1;
    if (c.channel.schemaName === "sensor_msgs/msg/JointState") {
      latestJointState = { c, bytes };
      return;
    }
    if (c.channel.topic !== "/robot_description") {
      if (c.last !== undefined && timestamp >= c.last && timestamp - c.last < 5000000n) return;
      c.last = timestamp;
    }
    decodeAndDispatch(c, bytes);
  });
  client.on("close", () => {
    view.connected = false;
    $("state").textContent = "disconnected: reconnecting…";
    setTimeout(connect, 2000);
  });
  client.on("error", () => {});
}

// ---- replay: a recording ------------------------------------------------------------------------
let recording = null;
async function startReplay(loadBytes, label) {
  view.mode = "replay";
  $("mode").textContent = `replay: ${label}`;
  try {
    recording = await openRecording(await loadBytes(), WANTED, makeDecoder);
  } catch (err) {
    show(`cannot replay ${label}: ${err.message}`);
    view.mode = "live";
    $("mode").textContent = "live";
    return;
  }
  for (const p of Object.values(plots)) p.clear();
  latestSource.clear();
  for (const m of recording.description) dispatch("/robot_description", "std_msgs/msg/String", m);
  view.replay = { start: recording.start, end: recording.end, t: recording.start, playing: true, index: 0, count: recording.messages.length };
  $("replay-play").disabled = $("slider").disabled = $("replay-live").disabled = false;
  $("replay-play").textContent = "pause";
  lastWall = performance.now();
}

let lastWall = performance.now();
function stepReplay() {
  const r = view.replay;
  if (view.mode !== "replay" || !r) return;
  const now = performance.now();
  if (r.playing) r.t += BigInt(Math.round((now - lastWall) * 1e6));
  lastWall = now;
  if (r.t > r.end) (r.t = r.end), (r.playing = false), ($("replay-play").textContent = "play");
  const msgs = recording.messages;
  let joints = null;
  const lastByTopic = r.lastByTopic ?? (r.lastByTopic = new Map());
  while (r.index < msgs.length && msgs[r.index].logTime <= r.t) {
    const m = msgs[r.index++];
    view.received[m.topic] = (view.received[m.topic] ?? 0) + 1;
    // As live: the newest joint state of the frame, the plots every 5 ms of log time.
    if (m.schemaName === "sensor_msgs/msg/JointState") {
      joints = m;
      continue;
    }
    const last = lastByTopic.get(m.topic);
    if (last !== undefined && m.logTime >= last && m.logTime - last < 5000000n) continue;
    lastByTopic.set(m.topic, m.logTime);
    try {
      dispatch(m.topic, m.schemaName, m.decode(), false);
    } catch (err) {
      show(`${m.topic}: cannot decode: ${err.message}`);
    }
  }
  if (joints)
    try {
      dispatch(joints.topic, joints.schemaName, joints.decode(), false);
    } catch (err) {
      show(`${joints.topic}: cannot decode: ${err.message}`);
    }
  $("slider").value = String(Number(((r.t - r.start) * 1000n) / (r.end - r.start || 1n)));
  $("clock").textContent = `t = ${(Number(r.t - r.start) / 1e9).toFixed(3)} s of ${(Number(r.end - r.start) / 1e9).toFixed(3)} s`;
}

function seek(fraction) {
  const r = view.replay;
  if (!r) return;
  r.t = r.start + ((r.end - r.start) * BigInt(Math.round(fraction * 1000))) / 1000n;
  for (const p of Object.values(plots)) p.clear();
  // Replay the last 10 s before t into the plots, then go on from t.
  const from = r.t - 10000000000n;
  const msgs = recording.messages;
  let lo = 0, hi = msgs.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (msgs[mid].logTime < from) lo = mid + 1;
    else hi = mid;
  }
  r.index = lo;
  r.lastByTopic = new Map();
}

$("replay-file").addEventListener("change", (e) => {
  const file = e.target.files[0];
  if (file) startReplay(async () => new Uint8Array(await file.arrayBuffer()), file.name);
});
$("replay-served").addEventListener("click", () =>
  startReplay(async () => {
    const r = await fetch("/recording.mcap");
    if (!r.ok) throw new Error(await r.text());
    return new Uint8Array(await r.arrayBuffer());
  }, "recording.mcap"),
);
$("replay-play").addEventListener("click", () => {
  const r = view.replay;
  if (!r) return;
  if (!r.playing && r.t >= r.end) seek(0);
  r.playing = !r.playing;
  $("replay-play").textContent = r.playing ? "pause" : "play";
});
$("slider").addEventListener("input", (e) => seek(Number(e.target.value) / 1000));
$("replay-live").addEventListener("click", () => {
  view.mode = "live";
  view.replay = null;
  $("mode").textContent = "live";
  for (const p of Object.values(plots)) p.clear();
  latestSource.clear();
  $("replay-play").disabled = $("slider").disabled = $("replay-live").disabled = true;
});
fetch("/recording.mcap", { method: "HEAD" }).then((r) => ($("replay-served").disabled = !r.ok)).catch(() => {});

let lastPlot = 0;
function animate(now) {
  if (latestJointState && view.mode === "live") {
    const { c, bytes } = latestJointState;
    latestJointState = null;
    decodeAndDispatch(c, bytes);
  }
  stepReplay();
  if (now - lastPlot > 200) {  // plots at 5 Hz: what the eye follows, a fraction of the CPU
    lastPlot = now;
    for (const p of Object.values(plots)) p.draw();
  }
  requestAnimationFrame(animate);
}
requestAnimationFrame(animate);
connect();

window.singularisView = {
  state: () => ({
    mode: view.mode,
    connected: view.connected,
    capabilities: view.serverInfo?.capabilities ?? [],
    channels: view.channels,
    received: view.received,
    active: view.active,
    groups: view.groups,
    messages: view.messages,
    simTime: view.simTime,
    frames: arm.frames,
    rendered: arm.rendered,
    robotLoaded: arm.robot != null,
    replay: view.replay && { start: view.replay.start.toString(), end: view.replay.end.toString(), t: view.replay.t.toString(), index: view.replay.index, count: view.replay.count },
  }),
};
