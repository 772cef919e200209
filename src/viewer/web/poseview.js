// poseview page: draws the snapshots the server pushes (Server-Sent Events on /api/events, first one
// from /api/pose.json). Joint positions come computed from the server; this file only projects them
// (orthographic, 2D canvas: no WebGL, no libraries) and fills the panel. Plain ES2017, works offline.
"use strict";

const UNCERTAINTY_FULL_M = 0.15;  // σ at which a joint is drawn fully red
const VIEWS = { front: [0, 0.15], side: [Math.PI / 2, 0.15], top: [0, Math.PI / 2] };

const canvas = document.getElementById("figure");
const ctx = canvas.getContext("2d");
let camera = { yaw: VIEWS.front[0], pitch: VIEWS.front[1] };
let latest = null;
let scale = null;        // pixels per metre, fixed per figure so the body does not breathe
let figureKey = "";
let drawPending = false;
let seeking = false;

function uncertaintyColour(sigma) {
  // green (certain) -> yellow -> red (σ >= UNCERTAINTY_FULL_M)
  const t = Math.max(0, Math.min(1, (sigma || 0) / UNCERTAINTY_FULL_M));
  const r = t < 0.5 ? Math.round(80 + 350 * t) : 255;
  const g = t < 0.5 ? 210 : Math.round(210 - 320 * (t - 0.5));
  return `rgb(${r},${g},70)`;
}

function project(p, centre, w, h) {
  const x = p[0] - centre[0], y = p[1] - centre[1], z = p[2] - centre[2];
  const c = Math.cos(camera.yaw), s = Math.sin(camera.yaw);
  const xr = c * x + s * y, depth = -s * x + c * y;
  const up = Math.cos(camera.pitch) * z + Math.sin(camera.pitch) * depth;
  const d = -Math.sin(camera.pitch) * z + Math.cos(camera.pitch) * depth;
  return { x: w / 2 + xr * scale, y: h / 2 - up * scale, depth: d };
}

function resize() {
  const r = canvas.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.max(1, Math.round(r.width * dpr));
  canvas.height = Math.max(1, Math.round(r.height * dpr));
  scale = null;
  requestDraw();
}

function drawGrid(centre, floor, w, h) {
  ctx.strokeStyle = "#262d38";
  ctx.lineWidth = 1;
  for (let i = -5; i <= 5; ++i) {
    for (const [a, b] of [[[i * 0.5, -2.5], [i * 0.5, 2.5]], [[-2.5, i * 0.5], [2.5, i * 0.5]]]) {
      const p = project([centre[0] + a[0], centre[1] + a[1], floor], centre, w, h);
      const q = project([centre[0] + b[0], centre[1] + b[1], floor], centre, w, h);
      ctx.beginPath(); ctx.moveTo(p.x, p.y); ctx.lineTo(q.x, q.y); ctx.stroke();
    }
  }
}

function draw() {
  drawPending = false;
  const w = canvas.width, h = canvas.height;
  ctx.fillStyle = "#10141a";
  ctx.fillRect(0, 0, w, h);
  const pts = latest && latest.points ? latest.points.filter(p => p.p) : [];
  if (!latest || pts.length !== latest.points.length || pts.length === 0) return;
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  for (const p of pts) for (let k = 0; k < 3; ++k) { min[k] = Math.min(min[k], p.p[k]); max[k] = Math.max(max[k], p.p[k]); }
  const centre = [(min[0] + max[0]) / 2, (min[1] + max[1]) / 2, (min[2] + max[2]) / 2];
  const key = latest.model_id + ":" + pts.length;
  if (scale === null || key !== figureKey) {
    const extent = Math.max(max[0] - min[0], max[1] - min[1], max[2] - min[2], 0.5);
    scale = 0.8 * Math.min(w, h) / extent;
    figureKey = key;
  }
  drawGrid(centre, min[2], w, h);
  const screen = pts.map(p => project(p.p, centre, w, h));
  const lw = Math.max(2, Math.min(w, h) / 160);
  ctx.lineCap = "round";
  ctx.strokeStyle = "#e8ecf2";
  ctx.lineWidth = lw;
  // far bones first, so the near ones cover them
  const bones = pts.map((p, i) => i).filter(i => pts[i].parent >= 0)
    .sort((a, b) => (screen[b].depth + screen[pts[b].parent].depth) - (screen[a].depth + screen[pts[a].parent].depth));
  for (const i of bones) {
    const a = screen[pts[i].parent], b = screen[i];
    ctx.beginPath(); ctx.moveTo(a.x, a.y); ctx.lineTo(b.x, b.y); ctx.stroke();
  }
  for (let i = 0; i < pts.length; ++i) {
    ctx.fillStyle = uncertaintyColour(pts[i].sigma_m);
    ctx.beginPath(); ctx.arc(screen[i].x, screen[i].y, lw * 1.6, 0, 2 * Math.PI); ctx.fill();
  }
}

function requestDraw() {
  if (!drawPending) { drawPending = true; window.requestAnimationFrame(draw); }
}

function text(id, value) { document.getElementById(id).textContent = value; }

function fillList(id, items, make) {
  const ul = document.getElementById(id);
  while (ul.children.length > items.length) ul.removeChild(ul.lastChild);
  items.forEach((item, i) => {
    if (!ul.children[i]) ul.appendChild(document.createElement("li"));
    make(ul.children[i], item);
  });
}

function showActivity(a, li) {
  if (!li.firstChild) li.innerHTML = "<span></span><div class=\"bar\"><i></i></div><span></span>";
  li.children[0].textContent = a.name;
  li.children[1].firstChild.style.width = (100 * a.weight).toFixed(1) + "%";
  li.children[2].textContent = (100 * a.weight).toFixed(0) + "%";
}

function showSite(site, li) {
  if (!li.firstChild) li.innerHTML = "<span></span><span class=\"state\"></span>";
  li.id = "site-" + site.name;
  li.dataset.state = site.state;
  li.children[0].textContent = site.name + (site.age_s !== undefined ? `  (${(site.age_s * 1000).toFixed(0)} ms)` : "");
  li.children[1].textContent = site.state;
}

function show(s) {
  latest = s;
  document.body.dataset.seq = s.seq;
  text("model", s.model_id ? "model " + s.model_id : "no skeleton yet");
  text("window-class", s.window_class || "–");
  text("frame-class", s.frame_class || "–");
  fillList("activities", s.activities, (li, a) => showActivity(a, li));
  fillList("sites", s.sites, (li, site) => showSite(site, li));
  text("latency", s.has_pose ? (s.latency_us / 1000).toFixed(2) + " ms" : "–");
  text("age", s.has_pose ? (s.pose_age_s * 1000).toFixed(0) + " ms" : "–");
  text("rate", s.pose_rate_hz.toFixed(0) + " poses/s");
  text("flags", s.status.join(" · "));
  const problem = document.getElementById("problem");
  problem.hidden = !s.problem && s.has_pose;
  problem.textContent = s.problem || (s.has_pose ? "" : "waiting for poses…");
  const player = document.getElementById("player");
  player.hidden = s.source.kind !== "log";
  if (s.source.kind === "log") {
    text("play", s.source.paused ? "play" : "pause");
    text("position", `${s.source.position_s.toFixed(1)} / ${s.source.duration_s.toFixed(1)} s` + (s.source.ended ? " (end)" : ""));
    const seek = document.getElementById("seek");
    seek.max = s.source.duration_s.toFixed(2);
    if (!seeking) seek.value = s.source.position_s.toFixed(2);
  }
  requestDraw();
}

function connected(state) {
  document.body.dataset.connection = state;
  text("connection", state);
}

function player(body) {
  return fetch("api/player", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) })
    .then(r => r.ok ? r.json().then(show) : r.text().then(t => text("flags", t)));
}

function connect() {
  fetch("api/pose.json").then(r => {
    if (!r.ok) throw new Error("HTTP " + r.status);
    return r.json();
  }).then(show).catch(e => connected("refused: " + e.message));
  if (!window.EventSource) {  // very old browsers: poll
    setInterval(() => fetch("api/pose.json").then(r => r.json()).then(show), 100);
    return;
  }
  const events = new EventSource("api/events");
  events.onopen = () => connected("connected");
  events.onmessage = e => show(JSON.parse(e.data));
  events.onerror = () => connected("reconnecting…");
}

let drag = null;
canvas.addEventListener("pointerdown", e => { drag = { x: e.clientX, y: e.clientY }; canvas.setPointerCapture(e.pointerId); });
canvas.addEventListener("pointermove", e => {
  if (!drag) return;
  camera.yaw -= (e.clientX - drag.x) * 0.01;
  camera.pitch = Math.max(-Math.PI / 2, Math.min(Math.PI / 2, camera.pitch + (e.clientY - drag.y) * 0.01));
  drag = { x: e.clientX, y: e.clientY };
  requestDraw();
});
canvas.addEventListener("pointerup", () => { drag = null; });
for (const b of document.querySelectorAll("#views button")) {
  b.addEventListener("click", () => { [camera.yaw, camera.pitch] = VIEWS[b.dataset.view]; requestDraw(); });
}
document.getElementById("play").addEventListener("click", () => player({ paused: !(latest && latest.source.paused) }));
const seek = document.getElementById("seek");
seek.addEventListener("input", () => { seeking = true; });
seek.addEventListener("change", () => { seeking = false; player({ seek_s: parseFloat(seek.value) }); });

(function legend() {
  const bar = document.getElementById("legend-bar"), c = bar.getContext("2d");
  for (let x = 0; x < bar.width; ++x) { c.fillStyle = uncertaintyColour(UNCERTAINTY_FULL_M * x / (bar.width - 1)); c.fillRect(x, 0, 1, bar.height); }
  text("legend-max", "σ ≥ " + (UNCERTAINTY_FULL_M * 100).toFixed(0) + " cm");
})();
const initialView = new URLSearchParams(window.location.search).get("view");
if (VIEWS[initialView]) [camera.yaw, camera.pitch] = VIEWS[initialView];
window.addEventListener("resize", resize);
resize();
connect();
