#!/usr/bin/env node
// Drives sbnav's Foxglove bridge with Foxglove's official WebSocket client
// (@foxglove/ws-protocol's FoxgloveClient over the `ws` package) and decodes every message from
// the schema its channel advertised: CDR with @foxglove/omgidl-parser + omgidl-serialization,
// JSON with JSON.parse. Modes:
//
//   client URL --out FILE            connect (retrying until the bridge is up), subscribe to every
//                                    channel as it is advertised, decode everything, and write the
//                                    counts and the position pairs when the server closes
//   verify CLIENT.json SUMMARY.json  per DDS topic, what the client decoded equals what the
//     --datum LAT,LON,ALT            recorder recorded (summary.json of sbnav run); 0 dropped;
//                                    every estimator's LocationFix round-trips to its NavEstimate
//                                    within 1 mm through the datum
//   load URL --clients N --stalled K --out FILE
//                                    N clients at once, K of which stop reading their socket at the
//                                    mission's first message (subscribed to all they saw by then)
//   faults URL --out FILE            garbage frames, an unknown op, an unknown channel id, a binary
//                                    frame, an oversize frame, a client that leaves mid-frame, a
//                                    non-WebSocket peer; then a new client must still be served
import fs from "node:fs";
import net from "node:net";
import wsProtocol from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const args = process.argv.slice(2);
const mode = args[0];
const opt = (name, def) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : def;
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// One connection that subscribes to every channel and decodes every message.
class Watcher {
  constructor(url, { stalled = false } = {}) {
    this.url = url;
    this.stalled = stalled;
    this.channels = new Map(); // id -> channel
    this.everAdvertised = new Map(); // id -> channel, unadvertised ones included
    this.readers = new Map(); // channel id -> decode(bytes)
    this.subs = new Map(); // subscription id -> channel
    this.counts = {};
    this.errors = [];
    this.statuses = [];
    this.nav = []; // [vehicle path, estimator, stamp_ns, x_m, y_m]
    this.fixes = []; // [topic, stamp sec, nsec, lat, lon]
    this.health = []; // "component@stamp_ns" of every Health
    this.serverInfo = null;
    this.received = 0;
  }

  decoder(c) {
    if (c.encoding === "json") return (b) => JSON.parse(new TextDecoder().decode(b));
    if (c.encoding !== "cdr" || c.schemaEncoding !== "omgidl") throw new Error(`${c.topic}: encoding ${c.encoding}/${c.schemaEncoding}`);
    const reader = new MessageReader(c.schemaName, parseIDL(c.schema));
    return (b) => reader.readMessage(b);
  }

  connect() {
    return new Promise((resolve, reject) => {
      const ws = new WebSocket(this.url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
      this.ws = ws;
      const client = new FoxgloveClient({ ws });
      this.client = client;
      client.on("open", () => resolve(this));
      client.on("error", (e) => {
        if (!this.serverInfo) reject(e);
        else this.errors.push(`socket: ${e.message ?? e}`);
      });
      client.on("serverInfo", (i) => { this.serverInfo = i; });
      client.on("status", (s) => this.statuses.push(s));
      client.on("advertise", (channels) => {
        for (const c of channels) {
          this.channels.set(c.id, c);
          this.everAdvertised.set(c.id, c);
          try {
            this.readers.set(c.id, this.decoder(c));
          } catch (e) {
            this.errors.push(`${c.topic}: schema: ${e.message}`);
          }
          const sub = client.subscribe(c.id);
          this.subs.set(sub, c);
        }
      });
      client.on("unadvertise", (ids) => { for (const id of ids) this.channels.delete(id); });
      client.on("message", ({ subscriptionId, data }) => this.onMessage(subscriptionId, data));
      client.on("close", (ev) => {
        this.closeCode = ev.code;
        if (this.onClose) this.onClose();
      });
    });
  }

  onMessage(subscriptionId, data) {
    const c = this.subs.get(subscriptionId);
    // A stalled client subscribes to what it saw advertised before the mission's first sensor
    // message, then never reads its socket again.
    if (this.stalled && this.ws._socket && !this.paused && c && c.topic.startsWith("rt/sbnav/") && c.topic !== "rt/sbnav/health") {
      this.paused = true;
      this.ws._socket.pause();
    }
    if (!c) {
      this.errors.push(`message for unknown subscription ${subscriptionId}`);
      return;
    }
    this.received++;
    this.counts[c.topic] = (this.counts[c.topic] ?? 0) + 1;
    const decode = this.readers.get(c.id);
    if (!decode) return;
    let m;
    try {
      m = decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    } catch (e) {
      if (this.errors.length < 20) this.errors.push(`${c.topic}: decode: ${e.message}`);
      return;
    }
    if (c.schemaName === "sbnav::msg::Health") {
      this.health.push(`${m.component_name}@${m.stamp_ns}`);
    } else if (c.schemaName === "sbnav::msg::NavEstimate") {
      const veh = c.topic.replace(/^rt\/sbnav\//, "").replace(/\/[^/]+$/, "");
      this.nav.push([veh, m.estimator, String(m.stamp_ns), m.x_m, m.y_m]);
    } else if (c.schemaName === "foxglove.LocationFix") {
      this.fixes.push([c.topic, m.timestamp.sec, m.timestamp.nsec, m.latitude, m.longitude]);
    }
  }

  closed() {
    return new Promise((resolve) => {
      if (this.closeCode !== undefined) resolve();
      else this.onClose = resolve;
    });
  }

  result() {
    return {
      serverInfo: this.serverInfo,
      channels: [...this.everAdvertised.values()].map((c) => ({ id: c.id, topic: c.topic, encoding: c.encoding, schemaName: c.schemaName })),
      counts: this.counts,
      received: this.received,
      errors: this.errors,
      statuses: this.statuses,
      closeCode: this.closeCode,
      nav: this.nav,
      fixes: this.fixes,
      health: this.health,
    };
  }
}

async function connectRetrying(url, options, timeoutS) {
  const until = Date.now() + timeoutS * 1000;
  for (;;) {
    try {
      return await new Watcher(url, options).connect();
    } catch (e) {
      if (Date.now() > until) throw new Error(`no bridge at ${url} within ${timeoutS} s: ${e.message ?? e}`);
      await sleep(100);
    }
  }
}

// WGS-84 geodetic -> local NED about the datum, through ECEF (what sbnav::LocalFrame does with
// GeographicLib's LocalCartesian), for the round trip of the LocationFix channels.
function localFrame([lat0, lon0, h0]) {
  const a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f), k = Math.PI / 180;
  const ecef = (lat, lon, h) => {
    const s = Math.sin(lat * k), n = a / Math.sqrt(1 - e2 * s * s);
    return [(n + h) * Math.cos(lat * k) * Math.cos(lon * k), (n + h) * Math.cos(lat * k) * Math.sin(lon * k), (n * (1 - e2) + h) * s];
  };
  const o = ecef(lat0, lon0, h0);
  const sp = Math.sin(lat0 * k), cp = Math.cos(lat0 * k), sl = Math.sin(lon0 * k), cl = Math.cos(lon0 * k);
  return (lat, lon) => {
    const p = ecef(lat, lon, h0), d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
    const east = -sl * d[0] + cl * d[1];
    const north = -sp * cl * d[0] - sp * sl * d[1] + cp * d[2];
    return [north, east];
  };
}

async function runClient() {
  const w = await connectRetrying(args[1], {}, Number(opt("--connect-timeout", "120")));
  await w.closed();
  fs.writeFileSync(opt("--out"), JSON.stringify(w.result()));
  console.log(`client: ${w.channels.size} channels, ${w.received} messages, ${w.errors.length} errors, closed with ${w.closeCode}`);
}

function verify() {
  const c = JSON.parse(fs.readFileSync(args[1]));
  const summary = JSON.parse(fs.readFileSync(args[2]));
  const toLocal = localFrame(opt("--datum", "43,131.9,0").split(",").map(Number));
  const problems = [...c.errors];
  const recorded = {};
  for (const [t, e] of Object.entries(summary.messages)) if (e.recorded !== undefined) recorded[t] = e.recorded;
  let topics = 0, messages = 0;
  // Health: the bridge stops after the recorder, so its own last Health messages reach the
  // client but not the bag. Every Health in the bag must have reached the client, and the
  // client may have more only of the bridge's own (--bag-health: `sbnav bag cat --json` lines).
  const bagHealth = opt("--bag-health");
  let healthExtra = 0;
  if (bagHealth) {
    // The stamps are read as text: JSON.parse would round int64 nanoseconds to a double.
    const inBag = new Set(fs.readFileSync(bagHealth, "utf8").split("\n").filter((l) => l.trim()).map((l) => {
      const stamp = l.match(/"message":\{"stamp_ns":(-?\d+)/)[1];
      return `${JSON.parse(l).message.component_name}@${stamp}`;
    }));
    const got = new Set(c.health);
    for (const k of inBag) if (!got.has(k)) problems.push(`rt/sbnav/health: ${k} recorded but not received`);
    for (const k of got) {
      if (inBag.has(k)) continue;
      if (k.startsWith("bridge@")) healthExtra++;
      else problems.push(`rt/sbnav/health: ${k} received but not recorded`);
    }
  }
  for (const [t, n] of Object.entries(recorded)) {
    const got = c.counts[t] ?? 0;
    topics++;
    messages += got;
    const extra = t === "rt/sbnav/health" ? healthExtra : 0;
    if (got !== n + extra) problems.push(`${t}: client decoded ${got}, recorder recorded ${n}`);
  }
  const advertised = new Set(c.channels.map((ch) => ch.topic));
  for (const t of Object.keys(recorded)) if (!advertised.has(t)) problems.push(`${t} recorded but not advertised`);
  const live = summary.live ?? {};
  if (live.dropped !== 0) problems.push(`bridge dropped ${live.dropped} message(s) on loopback`);
  if (summary.messages_lost !== 0) problems.push(`sbnav run lost ${summary.messages_lost} on DDS`);
  // Round trip: each estimator's fix against the NavEstimate of the same vehicle, estimator, stamp.
  const nav = new Map(c.nav.map(([v, e, s, x, y]) => [`foxglove/${v}/${e}/fix@${s}`, [x, y]]));
  let pairs = 0, worst = 0;
  const estimators = new Set();
  for (const [topic, sec, nsec, lat, lon] of c.fixes) {
    const key = `${topic}@${BigInt(sec) * 1000000000n + BigInt(nsec)}`;
    const xy = nav.get(key);
    if (!xy) continue; // gnss and truth fixes
    const [n, e] = toLocal(lat, lon);
    worst = Math.max(worst, Math.hypot(n - xy[0], e - xy[1]));
    pairs++;
    estimators.add(topic);
  }
  if (pairs === 0) problems.push("no LocationFix matched an estimate");
  if (worst > 1e-3) problems.push(`LocationFix round trip off by ${worst} m (> 1 mm)`);
  const out = { topics, messages, bridge_health_after_the_recorder: healthExtra, pairs, estimator_channels: [...estimators].sort(), worst_roundtrip_m: worst, problems };
  console.log(JSON.stringify(out, null, 1));
  if (problems.length) process.exit(1);
  console.log(`ok: ${topics} topics, ${messages} CDR messages decoded, counts equal the recorder's; ${pairs} fixes round-trip within ${(worst * 1000).toExponential(2)} mm`);
}

async function load() {
  const n = Number(opt("--clients", "10")), stalled = Number(opt("--stalled", "1"));
  const ws = [];
  for (let i = 0; i < n; i++) ws.push(connectRetrying(args[1], { stalled: i < stalled }, 120));
  const all = await Promise.all(ws);
  // The stalled ones cannot see the close: the others' ends say the mission is over.
  await Promise.all(all.slice(stalled).map((w) => w.closed()));
  const out = all.map((w, i) => ({ stalled: i < stalled, received: w.received, counts: w.counts, errors: w.errors, closeCode: w.closeCode }));
  for (const w of all) w.ws.terminate();
  fs.writeFileSync(opt("--out"), JSON.stringify(out));
  console.log(`load: ${n} clients, ${stalled} stalled; received ${out.map((o) => o.received).join(" ")}`);
}

// A raw TCP peer: for what no WebSocket client would send.
function rawTcp(url, bytes) {
  const u = new URL(url);
  return new Promise((resolve) => {
    const s = net.connect(Number(u.port), u.hostname, () => {
      s.write(bytes);
      s.destroy(); // gone mid-message
      resolve();
    });
    s.on("error", () => resolve());
  });
}

async function faults() {
  const url = args[1];
  const results = {};
  const expectStatus = async (name, send) => {
    const w = await connectRetrying(url, {}, 60);
    await sleep(200);
    const before = w.statuses.length;
    send(w.ws);
    const until = Date.now() + 5000;
    while (w.statuses.length === before && w.closeCode === undefined && Date.now() < until) await sleep(20);
    results[name] = { statuses: w.statuses.slice(before), closeCode: w.closeCode };
    w.ws.close();
  };
  await expectStatus("garbage_text", (ws) => ws.send("{{{ not json"));
  await expectStatus("not_an_object", (ws) => ws.send("[1,2,3]"));
  await expectStatus("unknown_op", (ws) => ws.send(JSON.stringify({ op: "launchTheMissiles" })));
  await expectStatus("unknown_channel", (ws) => ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 99999 }] })));
  await expectStatus("bad_ids", (ws) => ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: -1, channelId: "x" }] })));
  await expectStatus("binary_frame", (ws) => ws.send(Buffer.from([0x01, 0xff, 0x00, 0x13])));
  await expectStatus("unsupported_op", (ws) => ws.send(JSON.stringify({ op: "getParameters", parameterNames: [] })));
  await expectStatus("oversize_frame", (ws) => ws.send("x".repeat(Number(opt("--oversize", "1048576")))));
  // Disconnects mid-message: a WebSocket frame header that promises more than is sent.
  {
    const w = await connectRetrying(url, {}, 60);
    const frame = Buffer.from([0x81, 0xfe, 0x10, 0x00, 1, 2, 3, 4, 0x7b, 0x22]); // masked text, 4096 bytes announced
    w.ws._socket.write(frame);
    w.ws._socket.destroy();
    results.disconnect_mid_message = { done: true };
  }
  await rawTcp(url, "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Ver");
  await rawTcp(url, Buffer.from([0x16, 0x03, 0x01, 0x02, 0x00, 0x01, 0x00])); // a TLS hello: not HTTP
  // Without the subprotocol: refused.
  results.no_subprotocol = await new Promise((resolve) => {
    const ws = new WebSocket(url);
    ws.on("unexpected-response", (_req, res) => resolve({ refused: res.statusCode }));
    ws.on("open", () => { ws.close(); resolve({ refused: false }); });
    ws.on("error", (e) => resolve({ error: String(e.message) }));
  });
  await sleep(300);
  // Still serving: a new client gets serverInfo and the channels.
  const w = await connectRetrying(url, {}, 10);
  await sleep(500);
  results.still_serving = { serverInfo: w.serverInfo !== null, channels: w.channels.size };
  w.ws.close();
  const problems = [];
  for (const k of ["garbage_text", "not_an_object", "unknown_op", "unknown_channel", "bad_ids"]) {
    if (!results[k].statuses.some((s) => s.level === 2)) problems.push(`${k}: no error status`);
  }
  for (const k of ["binary_frame", "unsupported_op"]) {
    if (!results[k].statuses.length) problems.push(`${k}: no status`);
  }
  if (results.oversize_frame.closeCode !== 1009 && !results.oversize_frame.statuses.length)
    problems.push(`oversize_frame: neither a status nor a close 1009 (${results.oversize_frame.closeCode})`);
  if (!results.no_subprotocol.refused) problems.push("a client without the subprotocol was served");
  if (!results.still_serving.serverInfo) problems.push("the bridge no longer serves after the faults");
  results.problems = problems;
  fs.writeFileSync(opt("--out"), JSON.stringify(results, null, 1));
  console.log(JSON.stringify(results, null, 1));
  if (problems.length) process.exit(1);
  console.log("ok: every fault got a status or a close, and the bridge still serves");
}

const modes = { client: runClient, verify, load, faults };
if (!modes[mode]) {
  console.error("usage: foxglove-check.mjs client|verify|load|faults ...");
  process.exit(2);
}
Promise.resolve(modes[mode]()).then(
  () => process.exit(0),
  (e) => {
    console.error(`foxglove-check ${mode}: ${e.stack ?? e}`);
    process.exit(1);
  },
);
