// The onedemo teach pendant's page: plain JavaScript over the JSON API (docs/pendant.md). No build step.
// The page carries no token: the server traded the printed link's token for an HttpOnly session cookie, which
// every request of the page (fetch, the event stream, the video) sends by itself.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const $ = (id) => document.getElementById(id);
const stats = { latencies: [], frames: 0, arrivals: [], images: 0, docs: 0 };
window.pendantStats = stats;

let info = null;        // GET /api/info
let live = null;        // the latest live document
let previous = null;    // facts of the previous drawing (set of keys)
const recent = new Map(); // fact key -> {kind: "added"|"removed", until: ms, fact}
let goalScene = null;   // a scene kept by "this is the goal" or the sketch
let sketch = null;      // {name: [x, y, z]} of the goal sketch
let busy = false;
let answeredSeq = 0;    // the state number of the last answer: older streamed states do not redraw the strip
// the drag of the TCP: the mode, a drag in progress, the point asked for, one request at a time (the latest waits)
const drag = { on: false, active: false, target: null, inflight: false, pending: null, sent: 0, answered: 0 };
window.pendantDrag = drag;

// --- the API ------------------------------------------------------------------------------------------------

async function api(method, path, body) {
  const options = { method, headers: {}, credentials: "same-origin" };
  if (body !== undefined) {
    options.headers["Content-Type"] = "application/json";
    options.body = JSON.stringify(body);
  }
  const response = await fetch(path, options);
  const value = await response.json().catch(() => ({ error: response.statusText }));
  if (response.status === 401) throw new Error("not connected: open the link onedemo teach printed");
  if (!response.ok) throw new Error(value.error || response.statusText);
  return value;
}

function say(text, ok) {
  const m = $("message");
  m.textContent = text || "";
  m.className = ok ? "ok" : "";
}

async function act(method, path, body) {
  busy = true;
  document.body.classList.add("busy");
  try {
    const value = await api(method, path, body);
    say("");
    if (value && value.next !== undefined) {
      answeredSeq = value.seq;
      drawStrip(value);
    }
    return value;
  } catch (err) {
    say(err.message);
    return null;
  } finally {
    busy = false;
    document.body.classList.remove("busy");
  }
}

// --- the live stream ----------------------------------------------------------------------------------------

function connect() {
  const source = new EventSource("/api/live");
  source.onmessage = (event) => {
    const doc = JSON.parse(event.data);
    live = doc;
    stats.docs += 1;
    drawAll(doc);
    if (!sketch && info) copySketch();
    if (doc.wall_ms) {
      // from the sample of the pose in the physics thread to the paint that shows its network
      requestAnimationFrame(() => {
        stats.latencies.push(Date.now() - doc.wall_ms);
        if (stats.latencies.length > 5000) stats.latencies.shift();
      });
    }
  };
  source.onerror = () => { $("status").textContent = "reconnecting…"; };
}

function drawAll(doc) {
  drawStatus(doc);
  if (doc.seq >= answeredSeq) drawStrip(doc);
  drawTop($("top"), doc.poses, doc, false);
  drawSide(doc);
  drawNetwork(doc);
}

function drawStatus(doc) {
  if (info && info.arm) followHeight(doc);
  const held = doc.held ? `holding ${doc.held}` : (doc.gripper_closed ? "closed" : "open");
  const p = doc.gripper_pose.slice(0, 3).map((v) => (100 * v).toFixed(1)).join(", ");
  $("status").textContent = `t = ${doc.t_s.toFixed(2)} s · gripper ${held} at (${p}) cm`;
  const g = $("gripper");
  g.textContent = doc.gripper_closed ? "gripper: open" : "gripper: close";
  g.classList.toggle("closed", doc.gripper_closed);
  const s = $("startstop");
  s.textContent = doc.recording ? "stop" : "start";
  s.classList.toggle("recording", doc.recording);
  $("waypoint").disabled = !doc.recording;
  $("segment").textContent = doc.recording
    ? `recording: ${doc.waypoints} waypoint${doc.waypoints === 1 ? "" : "s"} so far`
    : "no demonstration in progress";
}

// --- the strip: what to do next ---------------------------------------------------------------------------

const STEP_TARGETS = { start: "startstop", stop: "startstop", waypoint: "waypoint", gripper: "gripper", plan: "plan", run: "run" };

function drawStrip(doc) {
  const order = ["start", "move", "waypoint", "gripper", "stop", "plan", "run"];
  const at = order.indexOf(doc.next);
  for (const li of document.querySelectorAll("#strip li")) {
    const i = order.indexOf(li.dataset.step);
    li.classList.toggle("next", i === at);
    li.classList.toggle("done", doc.recording ? i < at : at >= 5 && i < 5 && doc.skills > 0);
  }
  for (const id of new Set(Object.values(STEP_TARGETS))) $(id).classList.toggle("next", STEP_TARGETS[doc.next] === id);
  $("top").classList.toggle("next", doc.next === "move");
  document.querySelector(".pad").classList.toggle("next", doc.next === "move");
}

// --- the live image -----------------------------------------------------------------------------------------

async function video() {
  // motion JPEG read with fetch and drawn on the canvas: every image counted as it arrives (window.pendantStats)
  const canvas = $("live");
  const context = canvas.getContext("2d");
  const response = await fetch("/api/video", { credentials: "same-origin" });
  if (!response.ok || !response.body) return;
  const reader = response.body.getReader();
  let buffer = new Uint8Array(0);
  let drawing = false, pending = null, lastImage = -1;
  const show = async (jpeg) => {
    if (drawing) { pending = jpeg; return; }
    drawing = true;
    try {
      const bitmap = await createImageBitmap(new Blob([jpeg], { type: "image/jpeg" }));
      context.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
      bitmap.close();
    } finally {
      drawing = false;
      if (pending) { const next = pending; pending = null; show(next); }
    }
  };
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    const joined = new Uint8Array(buffer.length + value.length);
    joined.set(buffer);
    joined.set(value, buffer.length);
    buffer = joined;
    for (;;) {
      const head = findHead(buffer);
      if (!head) break;
      const end = head.start + head.length;
      if (buffer.length < end) break;
      stats.frames += 1;
      stats.arrivals.push(performance.now());
      if (stats.arrivals.length > 2000) stats.arrivals.shift();
      if (head.image !== lastImage) { stats.images += 1; lastImage = head.image; }
      show(buffer.slice(head.start, end));
      buffer = buffer.slice(end);
    }
  }
}

function findHead(bytes) {
  // "--frame\r\nContent-Type: …\r\nContent-Length: N\r\nX-Frame: K\r\n\r\n", then N bytes of JPEG
  const text = new TextDecoder("latin1").decode(bytes.subarray(0, Math.min(bytes.length, 300)));
  const at = text.indexOf("--frame");
  const stop = text.indexOf("\r\n\r\n", at);
  if (at < 0 || stop < 0) return null;
  const lines = text.slice(at, stop);
  const length = Number((/Content-Length: (\d+)/i.exec(lines) || [])[1]);
  const image = Number((/X-Frame: (\d+)/i.exec(lines) || [])[1] || 0);
  return Number.isFinite(length) ? { start: stop + 4, length, image } : null;
}

// --- the top view -------------------------------------------------------------------------------------------

const VIEW = { x0: 0.1, x1: 0.7, y0: -0.375, y1: 0.375, w: 360, h: 300 };
let fitted = false;

function fitView(poses) {
  // the view spans every object and spot with a margin, keeping the 6:5 shape of the drawing
  const names = Object.keys(poses).filter((n) => n !== "gripper" && info.nodes.some((m) => m.name === n && m.kind !== "gripper"));
  if (!names.length) return;
  const xs = names.map((n) => poses[n][0]), ys = names.map((n) => poses[n][1]);
  if (info.arm) { xs.push(info.arm.base[0]); ys.push(info.arm.base[1]); }  // the arm's base in view too
  const cx = (Math.min(...xs) + Math.max(...xs)) / 2, cy = (Math.min(...ys) + Math.max(...ys)) / 2;
  let hx = (Math.max(...xs) - Math.min(...xs)) / 2 + 0.09, hy = (Math.max(...ys) - Math.min(...ys)) / 2 + 0.09;
  if (hy / hx > VIEW.w / VIEW.h) hx = hy * VIEW.h / VIEW.w; else hy = hx * VIEW.w / VIEW.h;
  Object.assign(VIEW, { x0: cx - hx, x1: cx + hx, y0: cy - hy, y1: cy + hy });
  fitted = true;
}

function toView(x, y) {
  // world x grows away from the robot (up in the view), world y to the left
  const u = ((VIEW.y1 - y) / (VIEW.y1 - VIEW.y0)) * VIEW.w;
  const v = ((VIEW.x1 - x) / (VIEW.x1 - VIEW.x0)) * VIEW.h;
  return [u, v];
}

function fromView(u, v) {
  return [VIEW.x1 - (v / VIEW.h) * (VIEW.x1 - VIEW.x0), VIEW.y1 - (u / VIEW.w) * (VIEW.y1 - VIEW.y0)];
}

const COLOURS = { yellow: "#f2c318", red: "#d9412b", green: "#3c9d4e", blue: "#2f6fd0" };

function el(name, attrs, parent) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs || {})) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function nodeColour(name) {
  return COLOURS[name.toLowerCase()] || "#8ecae6";
}

function drawTop(svg, poses, doc, editable) {
  svg.replaceChildren();
  if (!info) return;
  if (!fitted) fitView(poses);
  const METRE = VIEW.w / (VIEW.y1 - VIEW.y0);
  el("rect", { x: 0, y: 0, width: VIEW.w, height: VIEW.h, fill: "#efe9dc", "data-testid": editable ? "" : "table" }, svg);
  const nodes = info.nodes.slice().sort((a, b) => (poses[a.name] ? poses[a.name][2] : 0) - (poses[b.name] ? poses[b.name][2] : 0));
  for (const node of nodes) {
    const pose = poses[node.name];
    if (!pose || node.kind === "gripper") continue;
    const [u, v] = toView(pose[0], pose[1]);
    const w = node.size[1] * METRE, h = node.size[0] * METRE;
    const g = el("g", { "data-testid": (editable ? "sketch-" : "node-") + node.name, "data-node": node.name, class: "topnode" }, svg);
    if (node.kind === "spot") {
      el("rect", { x: u - w / 2, y: v - h / 2, width: w, height: h, fill: "#fff", stroke: "#888", "stroke-dasharray": "4 3" }, g);
      el("text", { x: u, y: v + h / 2 + 11, "font-size": 10, "text-anchor": "middle", fill: "#555" }, g).textContent = node.name;
    } else {
      const level = Math.max(0, Math.round((pose[2] - node.size[2] / 2) / node.size[2]));
      el("rect", { x: u - w / 2 + level * 3, y: v - h / 2 - level * 3, width: w, height: h, fill: nodeColour(node.name), stroke: "#222", rx: 2 }, g);
      el("text", { x: u + level * 3, y: v + 3 - level * 3, "font-size": 9, "text-anchor": "middle", fill: "#fff" }, g).textContent = node.name;
    }
  }
  if (!editable && doc) {
    if (doc.arm && doc.arm.length) drawArm(svg, doc.arm, METRE);
    if (drag.target) {
      const [u, v] = toView(drag.target[0], drag.target[1]);
      el("circle", { cx: u, cy: v, r: 7, fill: "none", stroke: "#1f6feb", "stroke-width": 2, "stroke-dasharray": "3 2", "data-testid": "drag-target", "pointer-events": "none" }, svg);
    }
    for (const w of doc.segment || []) {
      const [u, v] = toView(w[0], w[1]);
      el("circle", { cx: u, cy: v, r: 3, fill: "#1f6feb", opacity: 0.7 }, svg);
    }
    const gp = doc.gripper_pose;
    const [u, v] = toView(gp[0], gp[1]);
    const g = el("g", { "data-testid": "gripper-marker", "pointer-events": "none" }, svg);
    el("circle", { cx: u, cy: v, r: 9, fill: "none", stroke: doc.gripper_closed ? "#000" : "#f4a261", "stroke-width": 3 }, g);
    el("line", { x1: u - 12, y1: v, x2: u + 12, y2: v, stroke: "#000" }, g);
    el("line", { x1: u, y1: v - 12, x2: u, y2: v + 12, stroke: "#000" }, g);
  }
}

const LINKS = [  // base to shoulder, upper arm, forearm, wrist, tool: width in metres and shade
  [0.09, "#8a939d"], [0.07, "#7d8793"], [0.06, "#a4adb7"], [0.05, "#5f6873"], [0.03, "#2b3139"],
];

function drawArm(svg, points, metre) {
  // the arm seen from above: its links between base, shoulder, elbow, wrist, flange and TCP (the state's "arm")
  const g = el("g", { "data-testid": "arm", "pointer-events": "none", opacity: 0.7 }, svg);
  const uv = points.map((p) => toView(p[0], p[1]));
  el("circle", { cx: uv[0][0], cy: uv[0][1], r: 0.06 * metre, fill: "#c3c9d0", stroke: "#4a525c" }, g);
  const names = (info.arm && info.arm.points) || [];
  for (let i = 1; i < uv.length; i++) {
    const [width, shade] = LINKS[i - 1];
    el("line", { x1: uv[i - 1][0], y1: uv[i - 1][1], x2: uv[i][0], y2: uv[i][1], stroke: shade,
      "stroke-width": Math.max(3, width * metre), "stroke-linecap": "round",
      "data-testid": "arm-link", "data-to": names[i] || "" }, g);
  }
  for (const [u, v] of uv.slice(1, -1)) el("circle", { cx: u, cy: v, r: 3, fill: "#2b3139" }, g);
}

function drawSide(doc) {
  // the arm from the side, in the vertical plane through its base and the TCP: how high the elbow and the TCP are
  const svg = $("side");
  if (!svg || !info || !info.arm || !doc.arm || !doc.arm.length) return;
  svg.replaceChildren();
  const W = 640, H = 190, base = doc.arm[0], tcp = doc.arm[doc.arm.length - 1];
  let ux = tcp[0] - base[0], uy = tcp[1] - base[1];
  const n = Math.hypot(ux, uy);
  if (n < 1e-6) { ux = 1; uy = 0; } else { ux /= n; uy /= n; }
  const scale = 210;  // pixels a metre: 0.8 m above the table, the highest a TCP goes, fills the drawing
  const at = (p) => [30 + ((p[0] - base[0]) * ux + (p[1] - base[1]) * uy) * scale, H - 10 - (p[2] - info.table_z) * scale];
  el("line", { x1: 0, y1: H - 10, x2: W, y2: H - 10, stroke: "#b89b72", "stroke-width": 4 }, svg);
  const g = el("g", { "data-testid": "side-arm" }, svg);
  const pts = doc.arm.map(at);
  el("polyline", { points: pts.map((p) => p.join(",")).join(" "), fill: "none", stroke: "#6b7580", "stroke-width": 7, "stroke-linecap": "round", "stroke-linejoin": "round" }, g);
  for (const [x, y] of pts) el("circle", { cx: x, cy: y, r: 3, fill: "#2b3139" }, g);
  const [tx, ty] = pts[pts.length - 1];
  el("text", { x: tx + 8, y: ty + 4, "font-size": 10, fill: "#333" }, svg).textContent = `TCP ${(100 * (tcp[2] - info.table_z)).toFixed(1)} cm above the table`;
  if (drag.target) {
    const [gx, gy] = at(drag.target);
    el("circle", { cx: gx, cy: gy, r: 6, fill: "none", stroke: "#1f6feb", "stroke-width": 2, "stroke-dasharray": "3 2" }, svg);
  }
  if (doc.joints_deg) {
    el("text", { x: W - 6, y: 12, "font-size": 10, "text-anchor": "end", fill: "#555", "data-testid": "joints" }, svg).textContent =
      "joints " + doc.joints_deg.map((v) => v.toFixed(0) + "°").join(" ");
  }
}

// --- dragging the TCP ---------------------------------------------------------------------------------------

function dragHeight() {
  return info.table_z + Number($("height").value) / 1000;
}

function dragTo(x, y, z) {
  // the arm follows the pointer: one request at a time, the latest point waits for the answer
  drag.target = [x, y, z];
  if (live) { drawTop($("top"), live.poses, live, false); drawSide(live); }
  if (drag.inflight) { drag.pending = drag.target; return; }
  sendDrag(drag.target);
}

async function sendDrag(point) {
  drag.inflight = true;
  drag.sent += 1;
  const value = await act("POST", "/api/drag", { x: point[0], y: point[1], z: point[2] });
  drag.inflight = false;
  drag.answered += 1;
  if (value && !value.reached) say(value.message);
  if (drag.pending) {
    const next = drag.pending;
    drag.pending = null;
    sendDrag(next);
  } else if (!drag.active) {
    drag.target = null;
    if (live) { drawTop($("top"), live.poses, live, false); drawSide(live); }
  }
}

function dragFromPointer(event) {
  const [u, v] = svgPoint($("top"), event);
  const [x, y] = fromView(u, v);
  dragTo(x, y, dragHeight());
}

function here() {
  // the TCP's point as the page knows it: the point being dragged to, else the live TCP
  return drag.target ? drag.target : live ? live.gripper_pose.slice(0, 3) : null;
}

function setDragMode(on) {
  drag.on = on;
  const b = $("dragmode");
  b.classList.toggle("on", on);
  b.textContent = on ? "drag the TCP: on" : "drag the TCP: off";
  $("height").disabled = !on;
  $("top").classList.toggle("dragging", on);
}

function wireDrag() {
  const top = $("top");
  $("dragmode").addEventListener("click", () => setDragMode(!drag.on));
  top.addEventListener("pointerdown", (e) => {
    if (!drag.on) return;
    e.preventDefault();
    drag.active = true;
    top.setPointerCapture(e.pointerId);
    dragFromPointer(e);
  });
  top.addEventListener("pointermove", (e) => { if (drag.active) dragFromPointer(e); });
  top.addEventListener("pointerup", (e) => {
    if (!drag.active) return;
    dragFromPointer(e);
    drag.active = false;
  });
  top.addEventListener("wheel", (e) => {
    // the wheel raises and lowers the dragged TCP by a centimetre a notch
    if (!drag.on || !here()) return;
    e.preventDefault();
    const h = $("height");
    h.value = String(Number(h.value) + (e.deltaY < 0 ? 10 : -10));
    const [x, y] = here();
    dragTo(x, y, dragHeight());
  }, { passive: false });
  $("height").addEventListener("input", () => {
    $("heightvalue").textContent = `${(Number($("height").value) / 10).toFixed(1)} cm`;
    const p = here();
    if (drag.on && p) dragTo(p[0], p[1], dragHeight());
  });
}

function followHeight(doc) {
  // the height slider shows the TCP's height while nobody drags
  const h = $("height");
  if (drag.target || document.activeElement === h) return;
  h.value = String(Math.round(1000 * (doc.gripper_pose[2] - info.table_z)));
  $("heightvalue").textContent = `${(100 * (doc.gripper_pose[2] - info.table_z)).toFixed(1)} cm`;
}

function topClick(event) {
  if (busy || drag.on) return;
  const target = event.target.closest("[data-node]");
  if (target) {
    act("POST", "/api/move_above", { node: target.getAttribute("data-node") });
    return;
  }
  const svg = $("top");
  const point = svgPoint(svg, event);
  const [x, y] = fromView(point[0], point[1]);
  act("POST", "/api/move_above", { x, y });
}

function svgPoint(svg, event) {
  const pt = svg.createSVGPoint();
  pt.x = event.clientX;
  pt.y = event.clientY;
  const p = pt.matrixTransform(svg.getScreenCTM().inverse());
  return [p.x, p.y];
}

// --- the semantic network -----------------------------------------------------------------------------------

const STATIC = /^is_an?_/;

function factKey(f) {
  return f.join(" ");
}

function drawNetwork(doc) {
  const now = Date.now();
  const facts = doc.facts.filter((f) => !STATIC.test(f[0]));
  const keys = new Set(facts.map(factKey));
  if (previous) {
    for (const f of facts) if (!previous.has(factKey(f))) recent.set(factKey(f), { kind: "added", until: now + 2500, fact: f });
    for (const k of previous) if (!keys.has(k)) recent.set(k, { kind: "removed", until: now + 2500, fact: k.split(" ") });
  }
  previous = keys;
  for (const [k, r] of recent) if (r.until < now || (r.kind === "removed" && keys.has(k)) || (r.kind === "added" && !keys.has(k))) recent.delete(k);

  const svg = $("net");
  svg.replaceChildren();
  const layout = doc.layout || {};
  const names = Object.keys(layout);
  if (!names.length) return;
  const cols = Math.max(...names.map((n) => layout[n][0])) + 1;
  const rows = Math.max(...names.map((n) => layout[n][1])) + 1;
  const W = 520, H = 330, R = 20;
  const dx = cols > 1 ? Math.min(160, (W - 60 - 140) / (cols - 1)) : 0;
  const dy = rows > 1 ? Math.min(80, (H - 60) / (rows - 1)) : 0;
  const at = (n) => [60 + layout[n][0] * dx, H - 30 - layout[n][1] * dy];
  const defs = el("defs", {}, svg);
  for (const [id, colour] of [["arrow", "#666"], ["arrow-added", "#1a7f37"], ["arrow-removed", "#cf222e"]]) {
    const marker = el("marker", { id, viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 7, markerHeight: 7, orient: "auto-start-reverse" }, defs);
    el("path", { d: "M 0 0 L 10 5 L 0 10 z", fill: colour }, marker);
  }
  const edges = el("g", {}, svg);
  const drawn = facts.map((f) => [f, recent.has(factKey(f)) ? "added" : "present"]);
  for (const r of recent.values()) if (r.kind === "removed") drawn.push([r.fact, "removed"]);
  for (const [f, state] of drawn) {
    if (f.length !== 3 || !layout[f[1]] || !layout[f[2]]) continue;
    const [ax, ay] = at(f[1]), [bx, by] = at(f[2]);
    const len = Math.hypot(bx - ax, by - ay) || 1;
    const ux = (bx - ax) / len, uy = (by - ay) / len;
    const bend = 0.22 * len;
    const mx = (ax + bx) / 2 - uy * bend, my = (ay + by) / 2 + ux * bend;
    const x0 = ax + ux * R, y0 = ay + uy * R, x1 = bx - ux * (R + 2), y1 = by - uy * (R + 2);
    const g = el("g", { class: state === "present" ? "edge" : "edge " + state, "data-fact": factKey(f) }, edges);
    el("path", { d: `M${x0},${y0} Q${mx},${my} ${x1},${y1}`, "marker-end": `url(#${state === "present" ? "arrow" : "arrow-" + state})` }, g);
    el("text", { x: (x0 + 2 * mx + x1) / 4, y: (y0 + 2 * my + y1) / 4 + 3 }, g).textContent = f[0];
  }
  for (const n of names) {
    const [x, y] = at(n);
    const kind = doc.nodes[n] ? doc.nodes[n].kind : "object";
    const g = el("g", { class: "node", "data-testid": "net-" + n }, svg);
    const fill = kind === "gripper" ? "#f4a261" : kind === "spot" ? "#d9d9d9" : nodeColour(n);
    el("circle", { cx: x, cy: y, r: R, fill }, g);
    el("text", { x, y: y + 3, class: kind === "object" ? "light" : "" }, g).textContent = n;
    const unary = facts.filter((f) => f.length === 2 && f[1] === n);
    for (const r of recent.values()) if (r.kind === "removed" && r.fact.length === 2 && r.fact[1] === n) unary.push(r.fact);
    unary.forEach((f, i) => {
      const removed = !keys.has(factKey(f));
      const cls = removed ? "unary removed" : recent.has(factKey(f)) ? "unary added" : "unary";
      el("text", { x: x + R + 4, y: y - 4 + 11 * i, class: cls }, g).textContent = f[0];
    });
  }
  const list = $("changes");
  list.replaceChildren();
  for (const r of recent.values()) {
    const li = document.createElement("li");
    li.className = r.kind;
    li.textContent = (r.kind === "added" ? "+ (" : "− (") + r.fact.join(" ") + ")";
    list.appendChild(li);
  }
}

// --- skill cards --------------------------------------------------------------------------------------------

function card(skill) {
  const div = document.createElement("div");
  div.className = "card";
  div.setAttribute("data-testid", "skill-card");
  div.setAttribute("data-skill", skill.name);
  const h = document.createElement("h3");
  const name = document.createElement("span");
  name.textContent = skill.name;
  name.setAttribute("data-testid", "skill-name");
  const count = document.createElement("span");
  count.className = "count";
  count.textContent = `${skill.demonstrations} demonstration${skill.demonstrations === 1 ? "" : "s"}`;
  const tools = document.createElement("span");
  tools.className = "tools";
  const rename = button("rename", "rename", async () => {
    const wanted = prompt("New name for " + skill.name, skill.name);
    if (wanted && wanted !== skill.name) showLibrary(await act("POST", "/api/skill/rename", { skill: skill.name, name: wanted }));
  });
  const remove = button("delete", "delete", async () => {
    if (confirm("Delete " + skill.name + "?")) showLibrary(await act("POST", "/api/skill/delete", { skill: skill.name }));
  });
  tools.append(rename, remove);
  h.append(name, count, tools);
  div.appendChild(h);
  div.appendChild(para("takes " + (skill.takes.join("; ") || "nothing")));
  div.appendChild(para("needs:"));
  const pre = document.createElement("ul");
  skill.needs.forEach((words, i) => {
    const li = document.createElement("li");
    li.textContent = words;
    li.setAttribute("data-testid", "need");
    if (i < skill.preconditions.length) {
      const pddl = skill.preconditions[i];
      li.appendChild(button("strike", "strike", async () => {
        showLibrary(await act("POST", "/api/skill/strike", { skill: skill.name, precondition: pddl }));
      }, "strike"));
    }
    pre.appendChild(li);
  });
  for (const struck of skill.struck_words) {
    const li = document.createElement("li");
    li.className = "struck";
    li.textContent = struck + " (struck out by you)";
    pre.appendChild(li);
  }
  div.appendChild(pre);
  div.appendChild(para("afterwards:"));
  const eff = document.createElement("ul");
  for (const words of skill.afterwards) {
    const li = document.createElement("li");
    li.textContent = words;
    li.setAttribute("data-testid", "afterwards");
    eff.appendChild(li);
  }
  div.appendChild(eff);
  const frame = para(skill.frame.sentence);
  frame.setAttribute("data-testid", "frame");
  div.appendChild(frame);
  for (const w of skill.warnings) {
    const p = para("note: " + w);
    p.className = "warning";
    div.appendChild(p);
  }
  const details = document.createElement("details");
  const summary = document.createElement("summary");
  summary.textContent = "details (PDDL)";
  summary.setAttribute("data-testid", "details");
  const code = document.createElement("pre");
  code.textContent = skill.pddl;  // the action exactly as domain.pddl has it
  details.append(summary, code);
  div.appendChild(details);
  return div;
}

function para(text) {
  const p = document.createElement("p");
  p.style.margin = "2px 0";
  p.textContent = text;
  return p;
}

function button(label, testid, onclick, cls) {
  const b = document.createElement("button");
  b.textContent = label;
  b.setAttribute("data-testid", testid);
  if (cls) b.className = cls;
  b.addEventListener("click", onclick);
  return b;
}

function showLibrary(lib) {
  if (!lib) return;
  const cards = $("cards");
  cards.replaceChildren();
  if (!lib.skills.length) cards.appendChild(para("No skills yet. Press start, guide the gripper, press stop."));
  for (const skill of lib.skills) cards.appendChild(card(skill));
  const info = $("libinfo");
  info.replaceChildren();
  info.append(`${lib.skills.length} skill${lib.skills.length === 1 ? "" : "s"}, ${lib.logs.length} demonstration log${lib.logs.length === 1 ? "" : "s"} · `);
  info.appendChild(download("domain.pddl"));
}

function download(name) {
  const a = document.createElement("a");
  a.href = "/api/download/" + name;
  a.textContent = name;
  a.setAttribute("download", name.split("/").pop());
  a.setAttribute("data-testid", "download-" + name);
  return a;
}

// --- the task -----------------------------------------------------------------------------------------------

function fillFactBuilder() {
  const labels = Object.keys(info.predicates).filter((l) => !STATIC.test(l));
  const select = $("factlabel");
  select.replaceChildren();
  for (const l of labels) {
    const o = document.createElement("option");
    o.value = l;
    o.textContent = `${l} — ${info.predicates[l].replace("{0}", "A").replace("{1}", "B")}`;
    select.appendChild(o);
  }
  for (const id of ["factarg1", "factarg2"]) {
    const s = $(id);
    s.replaceChildren();
    if (id === "factarg2") s.appendChild(new Option("—", ""));
    for (const n of info.nodes) s.appendChild(new Option(n.name, n.name));
  }
}

function addFact() {
  const label = $("factlabel").value;
  const binary = (info.predicates[label] || "").includes("{1}");
  const args = [$("factarg1").value].concat(binary ? [$("factarg2").value] : []).filter(Boolean);
  const text = `(${[label].concat(args).join(" ")})`;
  const area = $("goalfacts");
  area.value = (area.value.trim() + " " + text).trim();
  goalScene = null;
  $("goalkept").textContent = "";
}

async function keepGoal() {
  const scene = await act("GET", "/api/scene");
  if (!scene) return;
  goalScene = scene;
  $("goalkept").textContent = "kept: the cell as it is now is the goal (now reset or rearrange the cell)";
}

function copySketch() {
  if (!live) return;
  sketch = {};
  for (const n of info.nodes) if (live.poses[n.name]) sketch[n.name] = live.poses[n.name].slice();
  drawSketch();
}

function drawSketch() {
  if (sketch) drawTop($("sketch"), sketch, null, true);
}

function sketchDrag() {
  const svg = $("sketch");
  let dragging = null;
  svg.addEventListener("pointerdown", (e) => {
    const g = e.target.closest("[data-node]");
    if (!g || !sketch) return;
    const node = info.nodes.find((n) => n.name === g.getAttribute("data-node"));
    if (node.kind !== "object") return;
    dragging = node;
    svg.setPointerCapture(e.pointerId);
  });
  svg.addEventListener("pointermove", (e) => {
    if (!dragging) return;
    const [u, v] = svgPoint(svg, e);
    const [x, y] = fromView(u, v);
    sketch[dragging.name] = [x, y, 0.5, 0, 0, 0, 1];
    drawSketch();
  });
  svg.addEventListener("pointerup", () => {
    if (!dragging) return;
    dropInSketch(dragging);
    dragging = null;
    drawSketch();
  });
}

function dropInSketch(node) {
  // a dropped cube lands on the highest object under its centre, or on the table (centred on a spot under it)
  const [x, y] = sketch[node.name];
  let z = info.table_z + node.size[2] / 2, px = x, py = y;
  for (const other of info.nodes) {
    const p = sketch[other.name];
    if (!p || other.name === node.name) continue;
    const inside = Math.abs(p[0] - x) < other.size[0] / 2 && Math.abs(p[1] - y) < other.size[1] / 2;
    if (!inside) continue;
    if (other.kind === "object" && p[2] + other.size[2] / 2 + node.size[2] / 2 > z) {
      z = p[2] + other.size[2] / 2 + node.size[2] / 2;
      px = p[0]; py = p[1];
    } else if (other.kind === "spot" && z <= info.table_z + node.size[2] / 2 + 1e-9) {
      px = p[0]; py = p[1];
    }
  }
  sketch[node.name] = [px, py, z, 0, 0, 0, 1];
}

async function useSketch() {
  if (!sketch) copySketch();
  const scene = await act("GET", "/api/scene");
  if (!scene) return;
  for (const [name, pose] of Object.entries(sketch)) if (scene.poses[name] && name !== "gripper") scene.poses[name] = pose;
  goalScene = scene;
  $("goalkept").textContent = "kept: the sketch is the goal";
}

async function plan() {
  const facts = $("goalfacts").value.trim();
  const body = {};
  if (facts) body.goal_facts = facts;
  if (goalScene) body.goal_scene = goalScene;
  if (!facts && !goalScene) { say("set a goal first: keep the cell, use the sketch, or choose facts"); return; }
  $("runresult").replaceChildren();
  const result = await act("POST", "/api/plan", body);
  const box = $("planresult");
  box.replaceChildren();
  if (!result) return;
  $("run").disabled = result.status !== "solved";
  if (result.status === "solved") {
    box.appendChild(para(`plan of ${result.steps.length} step${result.steps.length === 1 ? "" : "s"}:`));
    const ol = document.createElement("ol");
    result.words.forEach((w) => { const li = document.createElement("li"); li.textContent = w; ol.appendChild(li); });
    box.appendChild(ol);
  } else {
    const p = para(`no plan (${result.status}): ${result.reason}`);
    p.className = "failed";
    box.appendChild(p);
    for (const line of result.diagnosis) box.appendChild(para(line));
  }
  const dl = $("downloads");
  dl.replaceChildren();
  for (const name of result.downloads.filter((n) => /^(program\.(drl|script)|plan\.(txt|json)|problem\.pddl)$/.test(n))) {
    dl.appendChild(download(name));
    dl.append(" ");
  }
}

async function run() {
  const box = $("runresult");
  box.replaceChildren(para("running in the physics cell, every step checked…"));
  const result = await act("POST", "/api/run");
  box.replaceChildren();
  if (!result) return;
  const ol = document.createElement("ol");
  ol.className = "steps";
  for (const s of result.steps || []) {
    const li = document.createElement("li");
    li.className = s.status;
    li.textContent = `${s.skill}(${s.args.join(", ")}): ${s.status === "completed" ? "every check passed" : s.status + " — " + s.failed.join("; ")}`;
    ol.appendChild(li);
  }
  box.appendChild(ol);
  const verdict = para(result.goal_reached ? "goal reached" : "goal not reached: " + (result.reason || "") + " " + (result.unmet || []).join(" "));
  verdict.className = result.goal_reached ? "reached" : "failed";
  verdict.setAttribute("data-testid", "verdict");
  box.appendChild(verdict);
}

// --- buttons and keys ---------------------------------------------------------------------------------------

async function startStop() {
  if (live && live.recording) {
    const result = await act("POST", "/api/segment/stop");
    if (result) {
      say(`learned ${result.skills.map((s) => s.name).join(", ")}`, true);
      showLibrary(await act("GET", "/api/library"));
    }
  } else {
    await act("POST", "/api/segment/start");
  }
}

function jog(axis, sign) {
  if (busy) return;
  const body = {};
  body[axis] = axis === "dyaw" ? (sign * Number($("turn").value) * Math.PI) / 180 : sign * Number($("step").value);
  act("POST", "/api/jog", body);
}

function wire() {
  $("gripper").addEventListener("click", () => act("POST", "/api/gripper", { closed: !(live && live.gripper_closed) }));
  $("waypoint").addEventListener("click", () => act("POST", "/api/waypoint"));
  $("startstop").addEventListener("click", startStop);
  $("reset").addEventListener("click", () => act("POST", "/api/reset"));
  for (const b of document.querySelectorAll("[data-jog]")) {
    b.addEventListener("click", () => jog(b.getAttribute("data-jog"), Number(b.getAttribute("data-sign"))));
  }
  $("top").addEventListener("click", topClick);
  $("thisgoal").addEventListener("click", keepGoal);
  $("sketchreset").addEventListener("click", copySketch);
  $("usesketch").addEventListener("click", useSketch);
  $("addfact").addEventListener("click", addFact);
  $("plan").addEventListener("click", plan);
  $("run").addEventListener("click", run);
  sketchDrag();
  wireDrag();
  const keys = {
    ArrowUp: ["dx", 1], ArrowDown: ["dx", -1], ArrowLeft: ["dy", 1], ArrowRight: ["dy", -1],
    PageUp: ["dz", 1], PageDown: ["dz", -1], q: ["dyaw", 1], e: ["dyaw", -1],
  };
  document.addEventListener("keydown", (e) => {
    if (/^(INPUT|TEXTAREA|SELECT)$/.test(e.target.tagName)) return;
    if (keys[e.key]) { e.preventDefault(); jog(...keys[e.key]); }
    else if (e.key === "g") $("gripper").click();
    else if (e.key === "w") $("waypoint").click();
    else if (e.key === "s") $("startstop").click();
  });
}

async function main() {
  wire();
  video().catch(() => {});  // at once, before anything else: the latest image comes first
  info = await act("GET", "/api/info");
  if (!info) { $("status").textContent = "not connected: open the link onedemo teach printed"; return; }
  fillFactBuilder();
  if (info.mode === "camera") {
    // a real cell: the person guides the robot by hand; the page watches and gives the three buttons
    for (const b of document.querySelectorAll("[data-jog], #reset, #run")) b.hidden = true;
    $("top").style.cursor = "default";
    $("top").removeEventListener("click", topClick);
  }
  if (!info.arm) {
    // no simulated arm (a real cell): no drag, no drawing of the arm
    $("side").style.display = "none";
    document.querySelector(".drag").style.display = "none";
  }
  if (!info.render) {
    $("live").hidden = true;
    const p = $("nolive");
    p.hidden = false;
    p.textContent = info.render_note || "no live image";
  }
  connect();
  showLibrary(await act("GET", "/api/library"));
  copySketch();
}

main();
