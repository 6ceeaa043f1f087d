#include "live_page.hpp"

namespace sbnav::bridge {

const std::string& live_page_html() {
  static const std::string page = R"HTML(<!doctype html>
<html><head><meta charset="utf-8"><title>sbnav live map</title>
<style>
 body { margin: 0; font: 14px sans-serif; background: #0d1b2a; color: #e0e1dd; }
 #bar { padding: 6px 10px; background: #1b263b; }
 #legend span { margin-right: 14px; white-space: nowrap; }
 canvas { display: block; }
</style></head>
<body><div id="bar"><b>sbnav live map</b> <span id="state">connecting</span>
 <span id="counts"></span><div id="legend"></div></div>
<canvas id="map"></canvas>
<script>
// Tracks of every foxglove.LocationFix channel, drawn in metres north/east of the first fix's
// latitude and longitude (a local tangent plane: the missions span a few kilometres).
"use strict";
const canvas = document.getElementById("map"), ctx = canvas.getContext("2d");
const tracks = new Map();  // topic -> {points: [[e, n]], color}
const palette = ["#4cc9f0", "#f77f00", "#90be6d", "#f94144", "#c77dff", "#ffd166", "#adb5bd", "#43aa8b"];
let origin = null, messages = 0;
function local(lat, lon) {
  const r = 6378137.0, k = Math.PI / 180;
  if (!origin) origin = [lat, lon];
  return [(lon - origin[1]) * k * r * Math.cos(origin[0] * k), (lat - origin[0]) * k * r];
}
function draw() {
  canvas.width = window.innerWidth; canvas.height = window.innerHeight - document.getElementById("bar").offsetHeight;
  ctx.fillStyle = "#0d1b2a"; ctx.fillRect(0, 0, canvas.width, canvas.height);
  let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
  for (const t of tracks.values()) for (const p of t.points) for (let i = 0; i < 2; i++) { lo[i] = Math.min(lo[i], p[i]); hi[i] = Math.max(hi[i], p[i]); }
  if (!isFinite(lo[0])) return;
  const span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 10), m = 40;
  const s = Math.min(canvas.width - 2 * m, canvas.height - 2 * m) / span;
  const cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
  const X = (e) => canvas.width / 2 + (e - cx) * s, Y = (n) => canvas.height / 2 - (n - cy) * s;
  // A scale bar of a round length.
  const bar = Math.pow(10, Math.floor(Math.log10(span / 4)));
  ctx.strokeStyle = "#e0e1dd"; ctx.fillStyle = "#e0e1dd"; ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(m, canvas.height - m); ctx.lineTo(m + bar * s, canvas.height - m); ctx.stroke();
  ctx.fillText(bar + " m", m, canvas.height - m - 6); ctx.fillText("N \u2191", canvas.width - m, m);
  for (const t of tracks.values()) {
    ctx.strokeStyle = t.color; ctx.lineWidth = t.topic.endsWith("/truth/fix") ? 1 : 2;
    ctx.setLineDash(t.topic.endsWith("/truth/fix") ? [4, 3] : []);
    ctx.beginPath();
    t.points.forEach((p, i) => i ? ctx.lineTo(X(p[0]), Y(p[1])) : ctx.moveTo(X(p[0]), Y(p[1])));
    ctx.stroke();
    const last = t.points[t.points.length - 1];
    if (last) { ctx.fillStyle = t.color; ctx.beginPath(); ctx.arc(X(last[0]), Y(last[1]), 4, 0, 7); ctx.fill(); }
  }
  ctx.setLineDash([]);
}
function legend() {
  document.getElementById("legend").innerHTML = [...tracks.values()].map(
    (t) => `<span style="color:${t.color}">&#9632; ${t.topic.replace(/^foxglove\//, "").replace(/\/fix$/, "")}</span>`).join("");
}
const ws = new WebSocket(`ws://${location.host}/`, ["foxglove.websocket.v1"]);
ws.binaryType = "arraybuffer";
const subs = new Map();  // subscription id -> {topic, channel}
const fixChannels = new Set();
let nextSub = 1;
ws.onopen = () => { document.getElementById("state").textContent = "connected"; };
ws.onclose = () => { document.getElementById("state").textContent = "disconnected"; draw(); };
ws.onmessage = (ev) => {
  if (typeof ev.data === "string") {
    const m = JSON.parse(ev.data);
    if (m.op === "advertise") {
      // ?all=1: every channel (a bridge that waits for its clients opens a topic once they
      // all subscribed to it); by default only what the map draws.
      const all = new URLSearchParams(location.search).get("all") === "1";
      const want = m.channels.filter((c) => all || c.schemaName === "foxglove.LocationFix");
      for (const c of want) if (c.schemaName === "foxglove.LocationFix") fixChannels.add(c.id);
      const list = want.map((c) => { const id = nextSub++; subs.set(id, { topic: c.topic, channel: c.id }); return { id, channelId: c.id }; });
      if (list.length) ws.send(JSON.stringify({ op: "subscribe", subscriptions: list }));
    }
    return;
  }
  const v = new DataView(ev.data);
  if (v.getUint8(0) !== 1) return;
  const sub = subs.get(v.getUint32(1, true));
  if (!sub || !fixChannels.has(sub.channel)) return;
  const topic = sub.topic;
  const fix = JSON.parse(new TextDecoder().decode(new Uint8Array(ev.data, 13)));
  if (!isFinite(fix.latitude) || !isFinite(fix.longitude)) return;
  if (!tracks.has(topic)) { tracks.set(topic, { topic, points: [], color: palette[tracks.size % palette.length] }); legend(); }
  tracks.get(topic).points.push(local(fix.latitude, fix.longitude));
  messages++;
};
setInterval(() => { draw(); document.getElementById("counts").textContent = `${messages} fixes`; }, 250);
window.onresize = draw;
</script></body></html>
)HTML";
  return page;
}

}  // namespace sbnav::bridge
