#!/usr/bin/env node
// Takes a screenshot of the bridge's live map with headless Chromium over the DevTools protocol:
//   screenshot.mjs CHROMIUM URL OUT.png [--until-closed] [--width W --height H]
// opens URL, waits until the page says "disconnected" (the mission ended) or 10 minutes, then
// captures the page. For docs/images/live_map.png.
import { spawn } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import WebSocket from "ws";

const [chromium, url, out] = process.argv.slice(2);
const arg = (n, d) => { const i = process.argv.indexOf(n); return i >= 0 ? process.argv[i + 1] : d; };
const width = Number(arg("--width", "1100")), height = Number(arg("--height", "800"));
const profile = fs.mkdtempSync(path.join(os.tmpdir(), "sbnav-chromium-"));
const port = 9300 + (process.pid % 500);
const child = spawn(chromium, ["--headless", "--no-sandbox", "--disable-gpu", `--remote-debugging-port=${port}`,
  `--user-data-dir=${profile}`, `--window-size=${width},${height}`, "about:blank"],
  // Its singleton socket folder goes in the profile too, which is removed at the end.
  { stdio: "ignore", env: { ...process.env, TMPDIR: profile } });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
try {
  let target;
  for (let i = 0; i < 100 && !target; i++) {
    await sleep(200);
    try {
      const list = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
      target = list.find((t) => t.type === "page");
    } catch { /* not up yet */ }
  }
  if (!target) throw new Error("chromium did not start");
  const cdp = new WebSocket(target.webSocketDebuggerUrl);
  await new Promise((r) => cdp.on("open", r));
  let id = 0;
  const pending = new Map();
  cdp.on("message", (m) => { const j = JSON.parse(m); if (pending.has(j.id)) { pending.get(j.id)(j); pending.delete(j.id); } });
  const call = (method, params = {}) => new Promise((r) => { pending.set(++id, r); cdp.send(JSON.stringify({ id, method, params })); });
  await call("Emulation.setDeviceMetricsOverride", { width, height, deviceScaleFactor: 1, mobile: false });
  await call("Page.navigate", { url });
  const until = Date.now() + 600000;
  for (;;) {
    await sleep(500);
    const r = await call("Runtime.evaluate", { expression: "document.getElementById('state').textContent", returnByValue: true });
    const state = r.result?.result?.value;
    if (state === "disconnected" || Date.now() > until) break;
  }
  await sleep(700);  // one more draw
  const shot = await call("Page.captureScreenshot", { format: "png" });
  fs.writeFileSync(out, Buffer.from(shot.result.data, "base64"));
  console.log(`wrote ${out}`);
  cdp.close();
} finally {
  child.kill("SIGTERM");
  await sleep(500);
  fs.rmSync(profile, { recursive: true, force: true });
}
process.exit(0);
