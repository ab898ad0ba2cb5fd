#!/usr/bin/env node
// The web view in a real browser: Debian's Chromium (headless), driven by playwright-core
// (executablePath /usr/bin/chromium: no browser is downloaded), loads the page that
// singularis bridge serves, and checks what a person would see against what is on the wire.
//
// Live (default): a second client (@foxglove/ws-protocol's FoxgloveClient) subscribes to
// /joint_states beside the page and keeps every joint state by its header stamp; the page's
// rendered joint angles (read back from the three.js scene: window.singularisView.state().rendered,
// the angle of each joint object about its axis) are compared with the wire's at the same stamp,
// --samples times, after the button of controller --switch has been clicked (as soon as the
// page draws the running arm) and the page has shown it active (the torque commands' source)
// within 60 s; a screenshot is saved.
// Replay (--replay FILE.mcap): the page's "recording of this bridge" button replays the file the
// bridge serves; the rendered angles are compared with the file's /joint_states (read here with
// @mcap/core) at the same stamp.
//
// Usage: node browser.mjs URL OUT.json SHOT.png [--ready FILE] [--switch NAME] [--samples N]
//                         [--replay FILE.mcap] [--chromium PATH]
// Writes OUT.json: {samples: [{stamp, error, angles}], maxError, distinctStamps, switch: {...},
// console: [...], pageErrors: [...]}; exit 0 unless the browser or the page could not be driven.
import { readFileSync, writeFileSync } from "node:fs";

function die(message) {
  process.stderr.write(`bridge-check browser: ${message}\n`);
  process.exit(1);
}

let chromium, FoxgloveClient, WebSocket, parseRosMsg, Ros2Reader, McapIndexedReader, fzstd;
try {
  ({ chromium } = await import("playwright-core"));
  const wsProtocol = await import("@foxglove/ws-protocol");
  FoxgloveClient = wsProtocol.FoxgloveClient ?? wsProtocol.default.FoxgloveClient;
  ({ default: WebSocket } = await import("ws"));
  ({ parse: parseRosMsg } = await import("@foxglove/rosmsg"));
  ({ MessageReader: Ros2Reader } = await import("@foxglove/rosmsg2-serialization"));
  ({ McapIndexedReader } = await import("@mcap/core"));
  fzstd = await import("fzstd");
} catch (err) {
  die(`cannot load the npm packages (${err.message}); run tools/setup.sh`);
}

const args = process.argv.slice(2);
const positional = [];
let readyFile = null, switchTo = null, samples = 20, replay = null, executablePath = "/usr/bin/chromium";
for (let i = 0; i < args.length; ++i) {
  if (args[i] === "--ready") readyFile = args[++i];
  else if (args[i] === "--switch") switchTo = args[++i];
  else if (args[i] === "--samples") samples = Number(args[++i]);
  else if (args[i] === "--replay") replay = args[++i];
  else if (args[i] === "--chromium") executablePath = args[++i];
  else positional.push(args[i]);
}
if (positional.length !== 3) die("usage: node browser.mjs URL OUT.json SHOT.png [options]");
const [url, outPath, shotPath] = positional;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// The joint states to compare with: stamp (ns, string) -> {name: position}.
const truth = new Map();
function keep(m) {
  const stamp = (BigInt(m.header.stamp.sec) * 1000000000n + BigInt(m.header.stamp.nanosec)).toString();
  const p = {};
  m.name.forEach((n, i) => (p[n] = m.position[i]));
  truth.set(stamp, p);
}

let wire = null;
if (replay) {
  const bytes = new Uint8Array(readFileSync(replay));
  const reader = await McapIndexedReader.Initialize({
    readable: { size: async () => BigInt(bytes.byteLength), read: async (o, n) => bytes.subarray(Number(o), Number(o + n)) },
    decompressHandlers: { zstd: (b, n) => fzstd.decompress(b, new Uint8Array(Number(n))) },
  });
  const decoders = new Map();
  for (const [id, ch] of reader.channelsById) {
    if (ch.topic !== "/joint_states") continue;
    const schema = reader.schemasById.get(ch.schemaId);
    decoders.set(id, new Ros2Reader(parseRosMsg(new TextDecoder().decode(schema.data), { ros2: true })));
  }
  for await (const m of reader.readMessages({ topics: ["/joint_states"] })) keep(decoders.get(m.channelId).readMessage(m.data));
  if (truth.size === 0) die(`${replay} has no /joint_states`);
} else {
  const wsUrl = url.replace(/^http/, "ws");
  const socket = new WebSocket(wsUrl, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  wire = new FoxgloveClient({ ws: socket });
  const readers = new Map();
  await new Promise((resolve, reject) => {
    wire.on("error", (e) => reject(new Error(`wire client: ${e?.message ?? e}`)));
    wire.on("advertise", (list) => {
      for (const c of list)
        if (c.topic === "/joint_states") {
          readers.set(wire.subscribe(c.id), new Ros2Reader(parseRosMsg(c.schema, { ros2: true })));
          resolve();
        }
    });
  });
  wire.on("message", ({ subscriptionId, data }) => {
    const r = readers.get(subscriptionId);
    if (r) keep(r.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength)));
  });
}

const browser = await chromium.launch({
  executablePath,
  headless: true,
  // The flags that work on this kind of machine (no sandbox as root, no GPU, nothing fetched).
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"],
});
const result = { samples: [], console: [], pageErrors: [], requests: [] };
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.on("console", (m) => result.console.push(`${m.type()}: ${m.text()}`));
  page.on("pageerror", (e) => result.pageErrors.push(String(e)));
  page.on("request", (r) => result.requests.push(r.url()));
  await page.goto(url, { waitUntil: "load", timeout: 30000 });
  const state = () => page.evaluate(() => window.singularisView.state());
  if (replay) {
    await page.waitForFunction(() => !document.getElementById("replay-served").disabled, null, { timeout: 20000 });
    await page.click("#replay-served");
    await page.waitForFunction(() => window.singularisView.state().mode === "replay" && window.singularisView.state().replay, null, { timeout: 60000 });
  } else {
    await page.waitForFunction(() => window.singularisView.state().robotLoaded, null, { timeout: 30000 });
    if (readyFile) writeFileSync(readyFile, "ready\n");
  }
  if (switchTo && !replay) {
    // First a rendered frame of the running deployment, then the click.
    await page.waitForFunction(() => window.singularisView.state().rendered, null, { timeout: 60000 });
    const before = await state();
    result.switch = { before: before.active, groups: before.groups, capabilities: before.capabilities };
    const t0 = Date.now();
    // A page on a loaded machine may answer late: generous bounds (the figure is reported).
    await page.click(`#controllers button[data-name="${switchTo}"]`, { timeout: 90000 });
    try {
      await page.waitForFunction((n) => window.singularisView.state().active.includes(n), switchTo, { timeout: 60000 });
      result.switch.activeAfterMs = Date.now() - t0;
    } catch {
      result.switch.activeAfterMs = null;
    }
    await sleep(500);
    const after = await state();
    result.switch.after = after.active;
    result.switch.messages = after.messages;
  }
  // The rendered angles against the joint states of the same stamp.
  const end = Date.now() + 90000;
  let maxError = 0;
  while (result.samples.length < samples && Date.now() < end) {
    await sleep(150);
    const s = await state();
    const r = s.rendered;
    if (!r || result.samples.some((x) => x.stamp === r.stamp)) continue;
    let t = truth.get(r.stamp);
    for (let k = 0; !t && k < 20; ++k) (await sleep(50)), (t = truth.get(r.stamp));
    if (!t) {
      result.samples.push({ stamp: r.stamp, error: null, angles: r.angles });
      continue;
    }
    let e = 0;
    for (const [name, q] of Object.entries(t)) {
      const a = r.angles[name];
      let d = a === undefined ? Infinity : Math.abs(a - q);
      d = Math.min(d, Math.abs(d - 2 * Math.PI));
      e = Math.max(e, d);
    }
    maxError = Math.max(maxError, e);
    result.samples.push({ stamp: r.stamp, error: e, angles: r.angles, truth: t });
  }
  result.maxError = maxError;
  result.distinctStamps = new Set(result.samples.map((s) => s.stamp)).size;
  result.compared = result.samples.filter((s) => s.error !== null).length;
  const last = await state();
  result.frames = last.frames;
  result.received = last.received;
  result.capabilities = last.capabilities;
  result.replay = last.replay;
  await page.screenshot({ path: shotPath });
} finally {
  await browser.close();
  if (wire) wire.close();
}
writeFileSync(outPath, JSON.stringify(result, null, 1));
process.exit(0);
