// tunesim dashboard page: one WebSocket brings STATE rows, events and frame notices at ~30 Hz;
// controls and parameters go to the dashboard's small JSON API, which forwards them to the daemon.
"use strict";
const $ = (id) => document.getElementById(id);
const WINDOW_POINTS = 1500;                 // 15 s of STATE at the daemon's default 100 Hz
const WHEELS = ["FL", "FR", "RL", "RR"];
const WHEEL_COLOURS = ["#1f5fbf", "#e07b00", "#2a9d3a", "#9b3fb5"];
const dash = { tick: -1, summary: null, charts: {}, frames: 0, plotted: [], rev: -1, config: null };
window.dash = dash;                         // read by the tests and the latency bench

async function api(path, body) {
  const opts = body === undefined ? {} : { method: "POST", headers: { "Content-Type": "application/json" },
                                           body: JSON.stringify(body) };
  const r = await fetch(path, opts);
  const j = await r.json().catch(() => ({}));
  if (!r.ok) throw new Error(j.detail || r.statusText);
  return j;
}
const esc = (t) => String(t).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
const fmt = (v, d = 3) => (typeof v === "number" ? (Math.abs(v) >= 1e4 ? v.toExponential(3) : +v.toFixed(d)) : v);

// ---------------------------------------------------------------- plots
let col = {};                               // row field -> column index
const data = { t: [], ticks: [], cols: {} };
dash.data = data;
const CHARTS = [
  { id: "speed", title: "Speed (km/h)", series: [{ label: "speed", field: "speed_m_per_s", k: 3.6, stroke: "#1d2330" }] },
  { id: "engine", title: "Engine (rpm) and gear", series: [
      { label: "rpm", field: "engine_rpm", stroke: "#c0392b" },
      { label: "gear", field: "gear", stroke: "#555", scale: "gear", dash: [4, 3] }],
    axes2: { scale: "gear", side: 1, label: "gear" } },
  { id: "compression", title: "Suspension compression (0 extended … 1 bump stop)", wheel: "compression_" },
  { id: "normal", title: "Normal force per wheel (N)", wheel: "normal_force_n_" },
  { id: "slip", title: "Slip ratio per wheel", wheel: "slip_ratio_" },
  { id: "slipangle", title: "Slip angle per wheel (deg)", wheel: "slip_angle_rad_", k: 180 / Math.PI },
];

function makeCharts() {
  const width = Math.max(360, $("plots").clientWidth - 16);
  for (const c of CHARTS) {
    if (c.wheel) c.series = WHEELS.map((w, i) => ({ label: w, field: c.wheel + i, k: c.k, stroke: WHEEL_COLOURS[i] }));
    const box = document.createElement("div");
    box.className = "plot"; box.id = "plot-" + c.id;
    box.innerHTML = `<h3>${c.title}</h3>`;
    $("plots").appendChild(box);
    const axes = [{ label: "sim time (s)", size: 30 }, { size: 60 }];
    if (c.axes2) axes.push({ scale: c.axes2.scale, side: 1, label: c.axes2.label, grid: { show: false }, size: 40 });
    const scales = { x: { time: false } };
    if (c.axes2) scales[c.axes2.scale] = { range: [-1, 8] };
    const opts = { width, height: 150, scales, axes, legend: { live: true },
      series: [{ label: "t (s)" }].concat(c.series.map((s) => ({ label: s.label, stroke: s.stroke, width: 1.5,
        scale: s.scale || "y", dash: s.dash }))) };
    for (const s of c.series) data.cols[s.field] = data.cols[s.field] || [];
    dash.charts[c.id] = new uPlot(opts, [[]].concat(c.series.map(() => [])), box);
  }
}

function addRows(rows) {
  for (const r of rows) {
    data.t.push(r[col.sim_time_s]); data.ticks.push(r[col.tick]);
    for (const f in data.cols) data.cols[f].push(r[col[f]]);
  }
  const extra = data.t.length - WINDOW_POINTS;
  if (extra > 0) { data.t.splice(0, extra); data.ticks.splice(0, extra); for (const f in data.cols) data.cols[f].splice(0, extra); }
}

// Redraw at most once per displayed frame, however many batches arrived: a slow (loaded) browser
// then skips frames instead of queueing messages and falling ever further behind.
let pendingTick = null;
function redraw() {
  if (pendingTick !== null) {
    const lastTick = pendingTick;
    pendingTick = null;
    for (const c of CHARTS) {
      const series = c.series.map((s) => (s.k ? data.cols[s.field].map((v) => v * s.k) : data.cols[s.field].slice()));
      dash.charts[c.id].setData([data.t.slice()].concat(series));
    }
    // The tick is on the plot once the browser has painted it: stamp it then (latency bench).
    requestAnimationFrame(() => {
      dash.plotted.push([lastTick, Date.now()]);
      if (dash.plotted.length > 5000) dash.plotted.splice(0, 1000);
    });
  }
  requestAnimationFrame(redraw);
}

// ---------------------------------------------------------------- live updates
function onSummary(s) {
  if (!s) return;
  dash.summary = s; dash.tick = s.tick;
  $("tick").textContent = s.tick; $("simtime").textContent = s.sim_time_s.toFixed(3);
  const mode = ["realtime", "factor ×" + s.speed_factor, "max"][s.run_mode] || s.run_mode;
  $("runstate").textContent = s.paused ? "PAUSED" : "running, " + mode;
  $("replaymode").textContent = ["live", "recording", "REPLAYING"][s.replay_mode] || "";
  if (s.tuning_revision < 0) return;       // from STATUS only (paused, no STATE yet)
  $("revision").textContent = s.tuning_revision;
  if (dash.rev !== -1 && s.tuning_revision !== dash.rev) loadTuning();
  dash.rev = s.tuning_revision;
}

function onEvents(events) {
  for (const e of events) {
    if (e.name === "DESYNC") showDesync(e.desync || {}, e.tick);
    if (e.name === "REPLAY_FINISHED" || e.name === "TAKEOVER") loadHistory();
  }
}

function showDesync(d, tick) {
  const at = d.tick !== undefined ? d.tick : tick;
  const fields = (d.fields || []).slice(0, 6).map((f) =>
    esc(`${f.component || d.component}.${f.field}: recorded ${f.recorded}, replayed ${f.replayed}`)).join("<br>");
  $("desync").innerHTML = `<b>DESYNC at tick ${at}</b>, component <b>${esc(d.component || "?")}</b>` +
    (d.summary ? ` — ${esc(d.summary)}` : "") + (fields ? "<br>" + fields : "");
  $("desync").hidden = false;
  dash.desync = { tick: at, component: d.component, fields: d.fields };
  placeMarker($("desyncmark"), at); $("desyncmark").hidden = false;
}

function onFrame(f) {
  if (f.error) { $("frameinfo").textContent = "frame: " + f.error; return; }
  if (!f.id) return;
  const img = new Image();
  img.onload = () => { $("frame").src = img.src; dash.frames++; dash.frameTick = f.tick; };
  img.src = "/frame.png?id=" + f.id;
  $("frameinfo").textContent = `tick ${f.tick}, ${f.width}×${f.height}, rendered in ${f.render_ms.toFixed(1)} ms`;
}

function connect() {
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
  ws.onopen = () => { $("conn").textContent = "live"; $("conn").className = "ok"; };
  ws.onclose = () => { $("conn").textContent = "disconnected, retrying…"; $("conn").className = "bad";
                       setTimeout(connect, 1000); };
  ws.onmessage = (m) => {
    const msg = JSON.parse(m.data);
    onSummary(msg.summary);
    if (msg.rows) { addRows(msg.rows); pendingTick = msg.rows[msg.rows.length - 1][col.tick]; }
    if (msg.events) onEvents(msg.events);
    if (msg.frame) onFrame(msg.frame);
  };
}

// ---------------------------------------------------------------- controls
function say(el, text, error) { el.textContent = text; el.className = "msg" + (error ? " error" : ""); }
async function control(action, body, el = $("controlmsg")) {
  try {
    const r = await api("/api/control/" + action, body || {});
    const p = r.payload || {};
    say(el, action === "step" ? `stepped ${p.from_tick} → ${p.to_tick}` : `${action}: ok at tick ${r.tick}`);
    return r;
  } catch (e) { say(el, `${action}: ${e.message}`, true); }
}
function bindControls() {
  $("pause").onclick = () => control("pause");
  $("play").onclick = () => control("play");
  $("step").onclick = () => control("step", { count: parseInt($("stepcount").value, 10) });
  $("reset").onclick = () => control("reset");
  $("applymode").onclick = () => control("run_mode", { mode: $("runmode").value, factor: parseFloat($("factor").value) });
  $("camera").onchange = () => api("/api/camera/" + $("camera").value, {}).catch((e) => say($("controlmsg"), e.message, true));
  $("scrub").oninput = () => { $("scrubtick").textContent = $("scrub").value; };
  $("revert").onclick = async () => { await control("revert", { tick: +$("scrub").value }, $("timelinemsg")); loadHistory(); };
  $("replay").onclick = () => control("replay", { from_tick: +$("scrub").value, to_tick: -1 }, $("timelinemsg"));
  $("refreshhist").onclick = loadHistory;
}

// ---------------------------------------------------------------- timeline
let hist = null;
function placeMarker(el, tick) {
  if (!hist || hist.last_tick <= hist.first_tick) return;
  el.style.left = (100 * (tick - hist.first_tick) / (hist.last_tick - hist.first_tick)) + "%";
}
async function loadHistory() {
  try { hist = await api("/api/history"); } catch (e) { say($("timelinemsg"), e.message, true); return; }
  const s = $("scrub");
  s.min = hist.first_tick; s.max = Math.max(hist.first_tick, hist.last_tick); s.value = hist.current_tick;
  $("scrubtick").textContent = hist.current_tick;
  $("histinfo").textContent = `ticks ${hist.first_tick}…${hist.last_tick}, ${hist.snapshot_count} snapshots ` +
    `every ${hist.snapshot_interval_ticks}, ${hist.mode}`;
  const ticks = $("snapticks"); ticks.innerHTML = "";
  const every = hist.snapshot_interval_ticks || 0, span = hist.last_tick - hist.first_tick;
  if (every > 0 && span > 0) {
    const stride = Math.max(every, Math.ceil(span / 200 / every) * every);   // at most ~200 marks
    for (let t = Math.ceil(hist.first_tick / every) * every; t <= hist.last_tick; t += stride) {
      const m = document.createElement("span"); placeMarker(m, t); m.title = "snapshot at tick " + t; ticks.appendChild(m);
    }
  }
  if (dash.desync) placeMarker($("desyncmark"), dash.desync.tick);
}

// ---------------------------------------------------------------- tuning
function paramRow(p) {
  const row = document.createElement("div");
  row.className = "param"; row.dataset.key = p.key;
  const range = p.range || "";
  row.innerHTML = `<label title="${esc(p.help)}">${p.name.replace(/_/g, " ")} <span class="unit">${p.unit === "1" ? "" : "[" + p.unit + "]"}</span>
    <span class="range">${range}, default ${p.default}</span></label><span></span><span class="err" data-key="${p.key}"></span>`;
  const slot = row.children[1];
  const num = document.createElement("input");
  num.dataset.key = p.key;
  if (p.kind === "array") { num.type = "text"; num.value = p.default.join(", "); row.children[0].after(num); slot.remove(); }
  else {
    num.type = "number"; num.step = "any"; num.value = p.default; slot.appendChild(num);
    if (p.min !== null && p.max !== null) {
      const sl = document.createElement("input");
      sl.type = "range"; sl.dataset.key = p.key; sl.min = p.min; sl.step = (p.max - p.min) / 1000;
      sl.max = p.max_exclusive ? p.max - (p.max - p.min) / 1000 : p.max; sl.value = p.default;
      sl.oninput = () => { num.value = +(+sl.value).toPrecision(6); };
      sl.onchange = () => applyParam(p, num.value, row);
      row.insertBefore(sl, row.querySelector(".err"));
      sl.style.gridColumn = "1 / 3";
    }
  }
  num.onchange = () => applyParam(p, num.value, row);
  return row;
}
async function applyParam(p, text, row) {
  const err = row.querySelector(".err");
  const value = p.kind === "array" ? text.split(/[\s,]+/).filter(Boolean).map(Number) : Number(text);
  if (p.kind !== "array" && (text.trim() === "" || !isFinite(value))) {
    err.textContent = `${p.key} = '${text}' is not a number; allowed ${p.range} ${p.unit}`; return;
  }
  try {
    const r = await api("/api/tuning", { key: p.key, value });
    err.textContent = (r.warnings && r.warnings.length) ? "warning: " + r.warnings.join("; ") : "";
    row.classList.add("changed");
    if (typeof r.revision === "number") { dash.rev = r.revision; $("revision").textContent = r.revision; loadTuning(); }
  } catch (e) {
    err.textContent = e.message + (e.message.includes(p.range) ? "" : ` (allowed ${p.range} ${p.unit})`);
    row.querySelectorAll("input").forEach((i) => i.blur());
    loadTuning();                           // the daemon kept its value: show it again
  }
}
function setParamValues(toml) {
  // designer_toml is flat "[section]" / "name = value" lines: enough to show the values in force.
  let section = "";
  for (const line of toml.split("\n")) {
    const s = line.match(/^\s*\[([\w.]+)\]/); if (s) { section = s[1]; continue; }
    const kv = line.match(/^\s*(\w+)\s*=\s*(.+?)\s*(#.*)?$/); if (!kv) continue;
    const key = section + "." + kv[1];
    const row = document.querySelector(`.param[data-key="${key}"]`); if (!row) continue;
    const v = kv[2].replace(/[\[\]]/g, "");
    for (const inp of row.querySelectorAll("input")) {
      if (document.activeElement === inp) continue;
      inp.value = inp.type === "text" ? v : parseFloat(v);
    }
  }
}
async function loadTuning() {
  let t; try { t = await api("/api/tuning"); } catch (e) { return; }
  dash.tuning = t;
  if (t.designer_toml) setParamValues(t.designer_toml);
  const rep = t.report || {}, warnings = [];
  // Warnings: binding limits (daemon), clamp and stability warnings (solver), anywhere in the report.
  const collect = (o, k) => {
    if (Array.isArray(o) && /warning|binding|clamp/.test(k)) o.forEach((w) => {
      if (typeof w === "string") warnings.push(w);
      else if (w && w.binds) warnings.push(`clamp binds: ${w.parameter || w.clamp}: requested ${fmt(w.requested_n_s_per_m)}` +
                                           ` N s/m, allowed ${fmt(w.limit_n_s_per_m)} N s/m`);
    });
    else if (o && typeof o === "object") for (const [kk, v] of Object.entries(o)) collect(v, kk);
  };
  collect({ binding_limits: (t.derived || {}).binding_limits, warnings: t.warnings }, "");
  collect(rep, "");
  const rows = [];
  const walk = (o, pre) => { for (const [k, v] of Object.entries(o || {})) {
    if (v && typeof v === "object" && !Array.isArray(v)) walk(v, pre + k + ".");
    else if (!Array.isArray(v) || typeof v[0] !== "object") rows.push([pre + k, Array.isArray(v) ? v.map((x) => fmt(x)).join(", ") : fmt(v)]); } };
  const section = (title, o) => { if (o && Object.keys(o).length) { rows.push([title, null]); walk(o, ""); } };
  section("Derived values", rep.derived);
  section("Stability (RK4 at the daemon's step)", rep.stability);
  if (!rep.derived) section("Physics in force", (t.derived || {}).physics);
  if (t.report_error) warnings.push("report: " + t.report_error);
  $("derived").innerHTML = rows.slice(0, 60).map(([k, v]) => v === null ? `<tr><th colspan="2">${esc(k)}</th></tr>`
    : `<tr><td>${esc(k)}</td><td>${esc(v)}</td></tr>`).join("");
  if (dash.config.tune_plot) { $("tuneplot").src = "/api/tuning/plot.png?rev=" + t.revision; $("tuneplot").hidden = false; }
  $("warnings").innerHTML = [...new Set(warnings)].map((w) => `<div>${esc(w)}</div>`).join("");
}

async function start() {
  const cfg = await api("/api/config");
  dash.config = cfg;
  cfg.row_fields.forEach((f, i) => { col[f] = i; });
  $("instance").textContent = "instance " + cfg.instance;
  for (const c of cfg.cameras) $("camera").add(new Option(c, c));
  let section = "";
  for (const p of cfg.parameters) {
    if (p.section !== section) {
      section = p.section;
      const h = document.createElement("div"); h.className = "section"; h.textContent = section; $("paramlist").appendChild(h);
    }
    $("paramlist").appendChild(paramRow(p));
  }
  makeCharts(); bindControls(); connect(); requestAnimationFrame(redraw); loadTuning(); loadHistory();
  setInterval(() => { if (document.activeElement !== $("scrub")) loadHistory(); }, 2000);
}
start();
