// tt-view's page: a Foxglove WebSocket client of tt-view's json channels that draws the mechanism and plots it.
// Messages update the state as they arrive; the drawing runs once per display frame (requestAnimationFrame),
// whatever the topic rates. Geometry and conventions: PHYSICS.md §1 (base node b_i, platform node p_i;
// actuator i joins b_i to p_{i+1}, spring i joins b_i to p_i, cable i joins p_i to p_{i+1}).
"use strict";

const SUBPROTOCOL = "foxglove.websocket.v1";
const TOPICS = ["tt/rig/description", "tt/rig/state", "tt/plan/setpoint", "tt/plan/goal_status", "tt/twin/truth",
                "tt/health"];
const PLOT_WINDOW_S = 10;     // plots show this much history
const PLOT_STEP_S = 0.01;     // and keep at most one point per series per 10 ms (of the sample's stamp)
const TRAIL_S = 3;            // centroid trail and goal path shown for this long
// The fast topics (1 kHz) are decoded at most once per 10 ms of their receive time: the page draws at the
// display's rate, and parsing every sample would keep a slow browser behind the rig. Every other topic is
// decoded whole (statuses, the description, health).
const DECIMATED = { "tt/rig/state": 10_000_000n, "tt/twin/truth": 10_000_000n, "tt/plan/setpoint": 10_000_000n };
const COLORS = ["#60a5fa", "#f472b6", "#facc15"];  // actuator / cable / series 0, 1, 2

const $ = (id) => document.getElementById(id);

// ------------------------------------------------------------------------------------------------ state

const state = {
  connected: false,
  control: false,
  messages: 0,
  perTopic: {},
  description: null,
  rig: null,          // latest RigState
  truth: null,        // latest TwinTruth (twin or emulator only: the true cable tensions)
  goals: new Map(),   // goal_id -> latest GoalStatus
  lastGoal: null,     // the GoalStatus most recently received
  health: new Map(),  // process_name -> latest Health
  setpoints: [],      // recent {t, r} (stamp s, position_base), oldest first
  unscored: [],       // estimates {t, r} waiting for the setpoint after their stamp (tracking error)
  trail: [],          // recent measured centroids {t, r}
  frames: 0,
  drawn: null,        // the centroid and stamp drawn in the last frame (read back by the headless test)
  latencies: [],      // ms from a RigState's stamp to the frame that drew it (wall-time rigs only)
  lastDrawnSeq: null,
};

// A plot: one series per actuator or cable, points at most PLOT_STEP_S apart, PLOT_WINDOW_S long.
function makePlot(canvasId, title, unit, scale = 1) {
  return { canvas: $(canvasId), title, unit, scale, series: [[], [], []], note: "" };
}
const plots = {
  length: makePlot("plot-length", "actuator length", "m"),
  force: makePlot("plot-force", "actuator force", "N"),
  tension: makePlot("plot-tension", "top-cable tension", "N"),
  error: makePlot("plot-error", "tracking error |r_estimate - r_setpoint|", "mm", 1000),
};
plots.error.series = [[]];
plots.tension.note = "no tension source yet (tt/twin/truth)";

function pushPoint(plot, i, t, y) {
  const s = plot.series[i];
  if (s.length > 0 && t - s[s.length - 1].t < PLOT_STEP_S && t >= s[s.length - 1].t) return;
  if (s.length > 0 && t < s[s.length - 1].t) s.length = 0;  // time went back (a new sim-time run): start over
  s.push({ t, y: y * plot.scale });
  while (s.length > 0 && s[0].t < t - PLOT_WINDOW_S) s.shift();
}

const seconds = (stampNs) => stampNs / 1e9;

function onRigState(m) {
  state.rig = m;
  const t = seconds(m.header.stamp_ns);
  for (let i = 0; i < 3; ++i) {
    pushPoint(plots.length, i, t, m.length_measured[i]);
    pushPoint(plots.force, i, t, m.force_measured[i]);
  }
  if (!m.pose_valid) return;
  const r = m.position_estimate_base;
  keepRecent(state.trail, { t, r });
  state.unscored.push({ t, r });
  scoreTracking();
}

function onSetpoint(m) {
  keepRecent(state.setpoints, { t: seconds(m.header.stamp_ns), r: m.position_base });
  scoreTracking();
}

// The tracking error of each estimate once the setpoints on both sides of its stamp have arrived.
function scoreTracking() {
  const s = state.setpoints;
  const newest = s.length > 0 ? s[s.length - 1].t : -Infinity;
  while (state.unscored.length > 0 && state.unscored[0].t <= newest) {
    const { t, r } = state.unscored.shift();
    const sp = setpointAt(t);
    if (sp) pushPoint(plots.error, 0, t, Math.hypot(r[0] - sp.r[0], r[1] - sp.r[1], r[2] - sp.r[2]));
  }
  // Without a goal streaming no setpoint comes after them: keep only the latest 2 s or so.
  if (state.unscored.length > 2000) state.unscored.splice(0, state.unscored.length - 2000);
}

function onTruth(m) {
  state.truth = m;
  plots.tension.note = "";
  const t = seconds(m.header.stamp_ns);
  for (let i = 0; i < 3; ++i) pushPoint(plots.tension, i, t, m.cable_tension[i]);
}

function keepRecent(list, item) {
  if (list.length > 0 && item.t < list[list.length - 1].t) list.length = 0;
  list.push(item);
  while (list.length > 0 && list[0].t < item.t - TRAIL_S) list.shift();
}

// The setpoint position for instant t, interpolated between the two setpoints around it (the planner's grid
// is not the rig's), or null when t is not within a stream of setpoints: the error is only plotted while a
// goal streams.
function setpointAt(t) {
  const s = state.setpoints;
  let lo = 0, hi = s.length - 1, found = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (s[mid].t <= t) { found = mid; lo = mid + 1; } else { hi = mid - 1; }
  }
  if (found < 0 || found + 1 >= s.length) return null;
  const a = s[found], b = s[found + 1];
  if (b.t - a.t > 0.05) return null;
  const f = (t - a.t) / (b.t - a.t);
  return { r: a.r.map((x, i) => x + f * (b.r[i] - x)) };
}

const handlers = {
  "tt/rig/description": (m) => { state.description = m; },
  "tt/rig/state": onRigState,
  "tt/plan/setpoint": onSetpoint,
  "tt/plan/goal_status": (m) => { state.goals.set(m.goal_id, m); state.lastGoal = m; },
  "tt/twin/truth": onTruth,
  "tt/health": (m) => { state.health.set(m.process_name, m); },
};

// ------------------------------------------------------------------------ Foxglove WebSocket protocol

const connection = { ws: null, subscriptions: new Map(), clientChannels: {} };

function connect() {
  const ws = new WebSocket(`ws://${location.host}/`, [SUBPROTOCOL]);
  ws.binaryType = "arraybuffer";
  connection.ws = ws;
  ws.onopen = () => { state.connected = true; };
  ws.onclose = () => {
    state.connected = false;
    connection.subscriptions.clear();
    setTimeout(connect, 1000);  // tt-view restarted, or the network hiccupped
  };
  ws.onmessage = (event) => (typeof event.data === "string" ? onText(JSON.parse(event.data)) : onBinary(event.data));
}

function onText(message) {
  switch (message.op) {
    case "serverInfo":
      state.control = (message.capabilities || []).includes("clientPublish");
      if (state.control) advertiseControl();
      $("control").hidden = !state.control;
      $("read-only").hidden = state.control;
      break;
    case "advertise": subscribe(message.channels); break;
    case "status": log(message.level >= 2 ? "error" : "info", message.message); break;
    default: break;
  }
}

function subscribe(channels) {
  const subscriptions = [];
  for (const c of channels) {
    const topic = c.topic.startsWith("json/") ? c.topic.slice(5) : null;
    if (c.encoding !== "json" || !TOPICS.includes(topic)) continue;
    const id = connection.subscriptions.size + 1;
    connection.subscriptions.set(id, topic);
    subscriptions.push({ id, channelId: c.id });
  }
  connection.ws.send(JSON.stringify({ op: "subscribe", subscriptions }));
}

const decoder = new TextDecoder();
const lastDecoded = {};  // topic -> receive time (ns) of the last message decoded
function onBinary(buffer) {
  const view = new DataView(buffer);
  if (view.getUint8(0) !== 0x01) return;  // only message data is subscribed to
  const topic = connection.subscriptions.get(view.getUint32(1, true));
  if (!topic) return;
  state.messages += 1;
  state.perTopic[topic] = (state.perTopic[topic] || 0) + 1;
  const received = view.getBigUint64(5, true);
  if (DECIMATED[topic] && lastDecoded[topic] !== undefined && received - lastDecoded[topic] < DECIMATED[topic]
      && received >= lastDecoded[topic]) return;
  lastDecoded[topic] = received;
  handlers[topic](JSON.parse(decoder.decode(new Uint8Array(buffer, 13))));
}

// --allow-control: RigControl and Goal as JSON on client channels (clientPublish), as ttctl sends them.
function advertiseControl() {
  connection.clientChannels = { "tt/rig/control": 1, "tt/plan/goal": 2 };
  connection.ws.send(JSON.stringify({ op: "advertise", channels: [
    { id: 1, topic: "tt/rig/control", encoding: "json", schemaName: "tt::RigControl" },
    { id: 2, topic: "tt/plan/goal", encoding: "json", schemaName: "tt::Goal" },
  ] }));
}

function publish(topic, message) {
  const body = new TextEncoder().encode(JSON.stringify(message));
  const frame = new Uint8Array(5 + body.length);
  frame[0] = 0x01;
  new DataView(frame.buffer).setUint32(1, connection.clientChannels[topic], true);
  frame.set(body, 5);
  connection.ws.send(frame);
}

function goalFromPicker() {
  const id = `view-${Date.now()}-${Math.floor(Math.random() * 1e6)}`;
  const periods = Math.max(1, Math.round(Number($("goal-periods").value) || 3));
  switch ($("goal-kind").value) {
    // ttctl's defaults: the paper's eq. 31 and eq. 32 (clients/ttctl/goal.cpp)
    case "circle": return { goal_id: id, kind: "circle_eq31", centre_xy: [0, 0], radii: [0.2, 0.1], height: 0.4,
                            period: 1, number_of_periods: periods };
    case "line": return { goal_id: id, kind: "line_eq32", centre_xy: [0, 0], radii: [0.1, 0], height: 0.7,
                          period: 1, number_of_periods: periods };
    case "move-to": {
      const target = $("goal-target").value.split(",").map(Number);
      if (target.length !== 3 || target.some((x) => !Number.isFinite(x))) {
        log("error", "move to: the target is X,Y,Z in metres");
        return null;
      }
      return { goal_id: id, kind: "move_to", target_base: target, duration: 0 };
    }
    default: return { goal_id: id, kind: "hold", duration: 0 };
  }
}

function wireControls() {
  for (const button of document.querySelectorAll("button[data-request]")) {
    button.onclick = () => publish("tt/rig/control", { request: button.dataset.request, reason: "tt-view page" });
  }
  $("goal-send").onclick = () => {
    const goal = goalFromPicker();
    if (goal) publish("tt/plan/goal", goal);
  };
  $("goal-cancel").onclick = () => {
    const running = [...state.goals.values()].find((g) => g.state === "executing" || g.state === "accepted");
    if (running) publish("tt/plan/goal", { goal_id: running.goal_id, kind: "cancel" });
    else log("info", "no goal is running");
  };
}

function log(level, text) {
  const line = `${new Date().toISOString().slice(11, 23)} ${level}: ${text}\n`;
  const el = $("log");
  el.textContent = (line + el.textContent).slice(0, 4000);
}

// ------------------------------------------------------------------------------------- the mechanism

const camera = { azimuth: -0.55, elevation: 0.45, distance: 1.6, target: [0, 0, 0.24] };

function project(p, w, h) {
  const ca = Math.cos(camera.azimuth), sa = Math.sin(camera.azimuth);
  const ce = Math.cos(camera.elevation), se = Math.sin(camera.elevation);
  const q = [p[0] - camera.target[0], p[1] - camera.target[1], p[2] - camera.target[2]];
  const x = -sa * q[0] + ca * q[1];                          // camera right
  const y = -se * ca * q[0] - se * sa * q[1] + ce * q[2];    // camera up
  const depth = camera.distance - (ce * ca * q[0] + ce * sa * q[1] + se * q[2]);
  const f = 1.35 * h;
  return [w / 2 + (f * x) / depth, h / 2 - (f * y) / depth];
}

// Platform-to-base rotation of the unit quaternion (w, x, y, z), applied to v.
function rotate(qwxyz, v) {
  const [w, x, y, z] = qwxyz;
  const t = [2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])];
  return [v[0] + w * t[0] + (y * t[2] - z * t[1]), v[1] + w * t[1] + (z * t[0] - x * t[2]),
          v[2] + w * t[2] + (x * t[1] - y * t[0])];
}

function geometry() {
  const d = state.description ? state.description.platform_node_radius : 0.2;
  const D = state.description ? state.description.base_node_radius : 0.5;
  const g = [0, (2 * Math.PI) / 3, (4 * Math.PI) / 3];
  const base = g.map((a) => [D * Math.cos(a), D * Math.sin(a), 0]);
  const rig = state.rig;
  const r = rig && rig.pose_valid ? rig.position_estimate_base : [0, 0, 0.5];
  const q = rig && rig.pose_valid ? rig.orientation_estimate_wxyz : [1, 0, 0, 0];
  const platform = g.map((a) => {
    const u = rotate(q, [d * Math.cos(a + Math.PI / 6), d * Math.sin(a + Math.PI / 6), 0]);
    return [r[0] + u[0], r[1] + u[1], r[2] + u[2]];
  });
  return { base, platform, r };
}

// The forces of the plot window, so the colours tell the three actuators apart over a goal: blue at the least,
// red at the most (at least a 10 N span).
function forceRange() {
  let lo = Infinity, hi = -Infinity;
  for (const s of plots.force.series) for (const p of s) { lo = Math.min(lo, p.y); hi = Math.max(hi, p.y); }
  if (!Number.isFinite(lo)) return [0, 100];
  const mid = (lo + hi) / 2, half = Math.max(5, (hi - lo) / 2);
  return [mid - half, mid + half];
}

// Blue (at lo) through green and yellow to red (at hi), by hue.
function heat(value, [lo, hi]) {
  const x = Math.max(0, Math.min(1, (value - lo) / (hi - lo)));
  return `hsl(${Math.round(220 * (1 - x))}, 85%, 55%)`;
}

// Red at or below the least allowed tension, green from twice the unloaded k D on.
function tensionColour(tension) {
  const min = state.description ? state.description.cable_tension_min : 0;
  const nominal = state.description ? state.description.spring_stiffness * state.description.base_node_radius : 50;
  const x = Math.max(0, Math.min(1, (tension - min) / Math.max(1e-9, nominal - min)));
  return `rgb(${Math.round(239 - 205 * x)},${Math.round(68 + 129 * x)},${Math.round(68 + 26 * x)})`;
}

function line(ctx, a, b, colour, width, dash = []) {
  ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.setLineDash(dash);
  ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
  ctx.setLineDash([]);
}

function zigzag(ctx, a, b, colour) {
  const n = 14, dx = b[0] - a[0], dy = b[1] - a[1], len = Math.hypot(dx, dy) || 1;
  const nx = -dy / len * 4, ny = dx / len * 4;
  ctx.strokeStyle = colour; ctx.lineWidth = 1.2; ctx.beginPath(); ctx.moveTo(a[0], a[1]);
  for (let i = 1; i < n; ++i) {
    const s = i % 2 ? 1 : -1;
    ctx.lineTo(a[0] + (dx * i) / n + s * nx, a[1] + (dy * i) / n + s * ny);
  }
  ctx.lineTo(b[0], b[1]); ctx.stroke();
}

function polyline(ctx, points, colour, width, w, h) {
  if (points.length < 2) return;
  ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.beginPath();
  points.forEach((p, i) => { const s = project(p.r, w, h); if (i === 0) ctx.moveTo(s[0], s[1]); else ctx.lineTo(s[0], s[1]); });
  ctx.stroke();
}

function label(ctx, at, text, colour = "#dfe6ee") {
  ctx.font = "11px ui-monospace, monospace"; ctx.fillStyle = "rgba(17,21,27,0.75)";
  const w = ctx.measureText(text).width;
  ctx.fillRect(at[0] + 6, at[1] - 10, w + 6, 14);
  ctx.fillStyle = colour; ctx.fillText(text, at[0] + 9, at[1] + 1);
}

function drawScene() {
  const canvas = $("scene"), ctx = canvas.getContext("2d"), w = canvas.width, h = canvas.height;
  ctx.clearRect(0, 0, w, h);
  const P = (p) => project(p, w, h);
  // floor grid, 0.1 m
  for (let i = -6; i <= 6; ++i) {
    line(ctx, P([i / 10, -0.6, 0]), P([i / 10, 0.6, 0]), i === 0 ? "#3b4656" : "#232b36", 1);
    line(ctx, P([-0.6, i / 10, 0]), P([0.6, i / 10, 0]), i === 0 ? "#3b4656" : "#232b36", 1);
  }
  const { base, platform, r } = geometry();
  const fill = (nodes, colour) => {
    ctx.fillStyle = colour; ctx.beginPath();
    nodes.forEach((n, i) => { const s = P(n); if (i === 0) ctx.moveTo(s[0], s[1]); else ctx.lineTo(s[0], s[1]); });
    ctx.closePath(); ctx.fill();
  };
  fill(base, "rgba(148,163,184,0.18)");
  for (let i = 0; i < 3; ++i) line(ctx, P(base[i]), P(base[(i + 1) % 3]), "#64748b", 2);
  line(ctx, P(r), P([r[0], r[1], 0]), "#334155", 1, [3, 4]);  // the centroid's foot on the floor

  polyline(ctx, state.setpoints, "rgba(245,158,11,0.8)", 6, w, h);  // wide, so the trail on top leaves it visible
  polyline(ctx, state.trail, "#38bdf8", 2, w, h);

  const rig = state.rig, truth = state.truth, forces = forceRange();
  for (let i = 0; i < 3; ++i) zigzag(ctx, P(base[i]), P(platform[i]), "#a3a3a3");
  fill(platform, "rgba(56,189,248,0.22)");
  for (let i = 0; i < 3; ++i) {
    const a = P(platform[i]), b = P(platform[(i + 1) % 3]);
    const tension = truth ? truth.cable_tension[i] : null;
    line(ctx, a, b, tension === null ? "#94a3b8" : tensionColour(tension), 3);
    if (tension !== null) label(ctx, [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2 - 8], `T${i + 1} ${tension.toFixed(1)} N`);
  }
  for (let i = 0; i < 3; ++i) {
    const a = P(base[i]), b = P(platform[(i + 1) % 3]);
    const force = rig ? rig.force_measured[i] : 0;
    line(ctx, a, b, rig ? heat(force, forces) : "#475569", 7);
    line(ctx, a, b, "rgba(255,255,255,0.25)", 1.5);
    if (rig) label(ctx, [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2], `f${i + 1} ${force.toFixed(1)} N`, COLORS[i]);
  }
  for (const n of [...base, ...platform]) {
    const s = P(n); ctx.fillStyle = "#e2e8f0"; ctx.beginPath(); ctx.arc(s[0], s[1], 3.5, 0, 2 * Math.PI); ctx.fill();
  }
  const c = P(r); ctx.fillStyle = "#38bdf8"; ctx.beginPath(); ctx.arc(c[0], c[1], 4.5, 0, 2 * Math.PI); ctx.fill();

  if (rig) {
    state.drawn = { centroid: r, stamp_ns: rig.header.stamp_ns, seq: rig.header.seq };
    noteLatency(rig);
  }
  $("readout").textContent = rig
    ? `r = (${r.map((x) => (x * 1000).toFixed(1).padStart(7)).join(", ")}) mm\n` +
      `l = (${rig.length_measured.map((x) => x.toFixed(4)).join(", ")}) m\n` +
      `f = (${rig.force_measured.map((x) => x.toFixed(1)).join(", ")}) N\n` +
      `actuator colours: ${forces[0].toFixed(0)} N (blue) to ${forces[1].toFixed(0)} N (red)`
    : "waiting for tt/rig/state";
}

// Stamp-to-drawing latency of each RigState drawn for the first time; meaningful when the rig stamps with the
// wall clock (wall time base) on this host.
function noteLatency(rig) {
  if (rig.header.seq === state.lastDrawnSeq) return;
  state.lastDrawnSeq = rig.header.seq;
  const nowNs = (performance.timeOrigin + performance.now()) * 1e6;
  const ms = (nowNs - rig.header.stamp_ns) / 1e6;
  if (ms > -1000 && ms < 60000) {
    state.latencies.push(ms);
    if (state.latencies.length > 5000) state.latencies.shift();
  }
}

// ------------------------------------------------------------------------------------------------ plots

function drawPlot(plot) {
  const ctx = plot.canvas.getContext("2d"), w = plot.canvas.width, h = plot.canvas.height;
  const left = 52, right = 10, top = 20, bottom = 18;
  ctx.clearRect(0, 0, w, h);
  ctx.font = "12px system-ui, sans-serif"; ctx.fillStyle = "#dfe6ee";
  ctx.fillText(`${plot.title} [${plot.unit}]`, left, 14);
  const all = plot.series.flat();
  if (all.length === 0) {
    ctx.fillStyle = "#7d8a99"; ctx.fillText(plot.note || "no data yet", left + 10, h / 2 + 4);
    return;
  }
  const tEnd = Math.max(...plot.series.map((s) => (s.length ? s[s.length - 1].t : -Infinity)));
  const tStart = tEnd - PLOT_WINDOW_S;
  let lo = Infinity, hi = -Infinity;
  for (const p of all) { lo = Math.min(lo, p.y); hi = Math.max(hi, p.y); }
  const pad = Math.max((hi - lo) * 0.1, Math.abs(hi) * 1e-3, 1e-6);
  lo = lo >= 0 ? Math.max(0, lo - pad) : lo - pad;  // a magnitude (the tracking error) stays above 0
  hi += pad;
  const X = (t) => left + ((t - tStart) / PLOT_WINDOW_S) * (w - left - right);
  const Y = (y) => top + (1 - (y - lo) / (hi - lo)) * (h - top - bottom);
  ctx.strokeStyle = "#2a3340"; ctx.lineWidth = 1; ctx.fillStyle = "#7d8a99"; ctx.font = "10px ui-monospace, monospace";
  for (let k = 0; k <= 3; ++k) {
    const y = lo + ((hi - lo) * k) / 3;
    ctx.beginPath(); ctx.moveTo(left, Y(y)); ctx.lineTo(w - right, Y(y)); ctx.stroke();
    ctx.fillText(y.toPrecision(4), 2, Y(y) + 3);
  }
  for (let s = Math.ceil(tStart); s <= tEnd; ++s) {
    ctx.beginPath(); ctx.moveTo(X(s), top); ctx.lineTo(X(s), h - bottom); ctx.stroke();
    const ago = Math.round(tEnd - s);
    ctx.fillText(ago === 0 ? "now" : `-${ago} s`, X(s) - 10, h - 5);
  }
  plot.series.forEach((series, i) => {
    if (series.length < 2) return;
    ctx.strokeStyle = plot.series.length === 1 ? "#38bdf8" : COLORS[i]; ctx.lineWidth = 1.6; ctx.beginPath();
    series.forEach((p, j) => (j === 0 ? ctx.moveTo(X(p.t), Y(p.y)) : ctx.lineTo(X(p.t), Y(p.y))));
    ctx.stroke();
  });
}

// ------------------------------------------------------------------------------------- header and probe

function setBadge(el, text, kind) { el.textContent = text; el.className = `badge ${kind}`; }

const MODE_KIND = { enabled: "ok", disabled: "off", fault: "bad", estop: "bad" };
const GOAL_KIND = { accepted: "warn", executing: "ok", succeeded: "ok", aborted: "bad", rejected: "bad", cancelled: "warn" };

function drawHeader() {
  setBadge($("connection"), state.connected ? "connected" : "disconnected", state.connected ? "ok" : "bad");
  const rig = state.rig;
  if (rig) {
    setBadge($("mode"), rig.mode, MODE_KIND[rig.mode] || "warn");
    setBadge($("pose-kind"), rig.pose_estimate_kind, rig.pose_estimate_kind === "dynamic" ? "ok" : "warn");
  }
  const g = state.lastGoal;
  if (g) {
    setBadge($("goal"), `${g.goal_id}: ${g.state}`, GOAL_KIND[g.state] || "off");
    $("goal-progress").value = g.progress;
  }
  if (state.description) $("backend").textContent = `${state.description.backend} · v${state.description.version}`;
  const alarms = [];
  if (rig && (rig.fault_flags !== 0 || rig.fault_text)) alarms.push(`rig: ${rig.fault_text || `fault flags ${rig.fault_flags}`}`);
  if (g && (g.state === "aborted" || g.state === "rejected") && g.reason) alarms.push(`goal ${g.goal_id}: ${g.reason}`);
  for (const [name, hl] of state.health) {
    if (hl.mode === "degraded" || hl.mode === "failed") alarms.push(`${name}: ${hl.mode}${hl.last_error ? `: ${hl.last_error}` : ""}`);
  }
  $("alarms").hidden = alarms.length === 0;
  $("alarms").textContent = alarms.join(" · ");
}

function percentile(values, p) {
  if (values.length === 0) return null;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor((p / 100) * sorted.length))];
}

// What the page shows, as data, for a headless check (chromium --dump-dom) and for a person debugging.
function writeProbe() {
  const plotInfo = {};
  for (const [name, plot] of Object.entries(plots)) {
    const s = plot.series[0];
    plotInfo[name] = { points: plot.series.reduce((n, x) => n + x.length, 0), last_t: s.length ? s[s.length - 1].t : null };
  }
  $("probe").textContent = JSON.stringify({
    connected: state.connected, control: state.control, messages: state.messages, topics: state.perTopic,
    mode: state.rig ? state.rig.mode : null, goal: state.lastGoal ? state.lastGoal.state : null, frames: state.frames,
    drawn: state.drawn, plots: plotInfo,
    latency_ms: { p50: percentile(state.latencies, 50), p99: percentile(state.latencies, 99), n: state.latencies.length },
  });
}

function frame() {
  state.frames += 1;
  drawScene();
  for (const plot of Object.values(plots)) drawPlot(plot);
  drawHeader();
  writeProbe();
  requestAnimationFrame(frame);
}

function wireCamera() {
  const canvas = $("scene");
  let drag = null;
  canvas.onpointerdown = (e) => { drag = { x: e.clientX, y: e.clientY }; canvas.setPointerCapture(e.pointerId); };
  canvas.onpointerup = () => { drag = null; };
  canvas.onpointermove = (e) => {
    if (!drag) return;
    camera.azimuth -= (e.clientX - drag.x) * 0.008;
    camera.elevation = Math.max(-0.2, Math.min(1.5, camera.elevation + (e.clientY - drag.y) * 0.008));
    drag = { x: e.clientX, y: e.clientY };
  };
  canvas.onwheel = (e) => { e.preventDefault(); camera.distance = Math.max(0.8, Math.min(6, camera.distance * (1 + e.deltaY * 0.001))); };
}

wireControls();
wireCamera();
connect();
requestAnimationFrame(frame);
