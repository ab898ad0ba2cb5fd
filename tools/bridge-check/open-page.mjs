#!/usr/bin/env node
// Keeps the web view open in Debian's headless Chromium (playwright-core) for bench/bridge: loads
// URL, writes --ready FILE once the page has the robot, then every 200 ms reads the newest drawn
// joint state (window.singularisView.state().rendered: its stamp, the bridge's reception of the
// sample in receive mode, and when the page drew it) until SIGTERM or SIGINT, and prints one JSON
// line {lagsMs: [draw time - stamp, ...], frames, pageErrors}.
//
// Usage: node open-page.mjs URL [--ready FILE] [--chromium PATH]
import { writeFileSync } from "node:fs";

let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch (err) {
  process.stderr.write(`open-page: cannot load playwright-core (${err.message}); run tools/setup.sh\n`);
  process.exit(1);
}
const args = process.argv.slice(2);
let readyFile = null, executablePath = "/usr/bin/chromium";
const positional = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === "--ready") readyFile = args[++i];
  else if (args[i] === "--chromium") executablePath = args[++i];
  else positional.push(args[i]);
}
const browser = await chromium.launch({
  executablePath,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"],
});
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
const pageErrors = [];
page.on("pageerror", (e) => pageErrors.push(String(e)));
await page.goto(positional[0], { waitUntil: "load", timeout: 30000 });
await page.waitForFunction(() => window.singularisView.state().robotLoaded, null, { timeout: 30000 });
if (readyFile) writeFileSync(readyFile, "ready\n");
const lags = [];
let last = null, frames = 0, stop = false;
for (const sig of ["SIGTERM", "SIGINT"]) process.on(sig, () => (stop = true));
while (!stop) {
  await new Promise((r) => setTimeout(r, 200));
  if (stop) break;
  const s = await page.evaluate(() => window.singularisView.state()).catch(() => null);
  if (!s) continue;
  frames = s.frames;
  const r = s.rendered;
  if (r && r.stamp !== last) {
    last = r.stamp;
    lags.push(r.drawnAtMs - Number(BigInt(r.stamp) / 1000n) / 1000);
  }
}
await browser.close();
process.stdout.write(JSON.stringify({ lagsMs: lags, frames, pageErrors }) + "\n");
process.exit(0);
