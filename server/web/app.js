// The siloflow web view: one page, routed by its path, reading the server's /api/ (README, "Web
// view"). Every string from the server reaches the page as text (textContent), never as markup.
"use strict";

const G_CM_S2 = 981;  // g in cm/s², as in docs/model.md
const COLORS = ["#2f6db5", "#c27c0e", "#2d8a4e", "#b53a2f", "#7a4fb5", "#1a8f95", "#8a6d3b"];
const main = document.getElementById("main");
let live = null;          // the page's EventSource
let onEvent = () => {};   // the current view's handler of a live event
const charts = [];

// --- helpers ------------------------------------------------------------------------------
function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === null || v === undefined || v === false) continue;
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}
const fmt = (v, digits = 3) =>
  v === null || v === undefined || Number.isNaN(v) ? "—" : String(Number(Number(v).toPrecision(digits)));
const fixed = (v, d = 1) => (v === null || v === undefined ? "—" : Number(v).toFixed(d));
const stateName = (s) => String(s || "").replace("JOB_STATE_", "").toLowerCase();
const withError = (f) => (f && f.error ? `${fmt(f.value)} ± ${fmt(f.error, 2)}` : fmt(f && f.value));

class HttpError extends Error {
  constructor(status, message) { super(message); this.status = status; }
}

async function api(path) {
  const res = await fetch(path, { credentials: "same-origin" });
  const body = await res.json().catch(() => ({ error: `HTTP ${res.status}` }));
  if (!res.ok) throw new HttpError(res.status, body.error || `HTTP ${res.status}`);
  return body;
}

let reloadDue = null;  // one reload for a burst of new jobs (a sweep of 10^4 makes 10^4 events)
function reloadSoon() {
  if (!reloadDue) reloadDue = setTimeout(() => { reloadDue = null; route(); }, 1000);
}

function clearView() {
  onEvent = () => {};
  clearTimeout(reloadDue);
  reloadDue = null;
  while (charts.length) charts.pop().destroy();
  main.replaceChildren();
}

function showError(e) {
  if (e instanceof HttpError && e.status === 401) return showLogin();
  main.append(el("p", { class: "error" }, e.message));
}

function chart(parent, config) {
  const canvas = el("canvas");
  parent.append(el("div", { class: "chart" }, canvas));
  const c = new Chart(canvas, config);
  charts.push(c);
  return c;
}

function scatterConfig(xTitle, yTitle, datasets) {
  return {
    type: "scatter",
    data: { datasets },
    options: {
      animation: false, maintainAspectRatio: false, parsing: false,
      scales: { x: { title: { display: true, text: xTitle } }, y: { title: { display: true, text: yTitle } } },
      plugins: { legend: { labels: { boxWidth: 12, filter: (item) => item.text !== "" } } },
    },
  };
}
const points = (label, data, i) => ({ label, data, showLine: false, pointRadius: 3, backgroundColor: COLORS[i % COLORS.length], borderColor: COLORS[i % COLORS.length] });
const curve = (label, data, i) => ({ label, data, showLine: true, pointRadius: 0, borderWidth: 1.5, borderColor: COLORS[i % COLORS.length], backgroundColor: COLORS[i % COLORS.length] });
const sample = (lo, hi, f, n = 60) => Array.from({ length: n + 1 }, (_, k) => { const x = lo + (hi - lo) * k / n; return { x, y: f(x) }; });

// --- login and status -----------------------------------------------------------------------
function showLogin() {
  clearView();
  const input = el("input", { type: "password", id: "token", autocomplete: "current-password" });
  const message = el("p", { class: "muted" }, "This server asks for your siloflow token (the one in your CLI's config).");
  const form = el("form", { class: "login", onsubmit: async (ev) => {
    ev.preventDefault();
    const res = await fetch("/api/login", { method: "POST", body: input.value, credentials: "same-origin" });
    if (res.ok) return route();
    const body = await res.json().catch(() => ({}));
    message.replaceChildren(el("span", { class: "error" }, body.error || `HTTP ${res.status}`));
  } }, el("h1", {}, "Sign in"), message, el("label", { for: "token" }, "Token"), input, el("button", { type: "submit" }, "Sign in"));
  main.append(form);
}

async function refreshStatus() {
  const status = document.getElementById("status");
  try {
    const s = await api("/api/status");
    status.className = s.store_writable ? "status" : "status bad";
    status.textContent = `${s.user} · ${s.queued_jobs} queued · ${s.active_jobs} running · ${s.stored_runs} runs` +
      (s.store_writable ? "" : ` · store NOT WRITABLE: ${s.store_problem}`);
  } catch (e) {
    status.textContent = e.status === 401 ? "" : `server: ${e.message}`;
  }
}

let statusDue = null;
function connectLive() {
  if (live) return;
  live = new EventSource("/api/events");
  live.onmessage = (m) => {
    let e;
    try { e = JSON.parse(m.data); } catch (err) { return console.warn(err); }
    if ((e.state || e.result) && !statusDue) statusDue = setTimeout(() => { statusDue = null; refreshStatus(); }, 1000);
    onEvent(e);
  };
  live.addEventListener("missed", () => route());
  live.onerror = () => { /* EventSource reconnects by itself, resuming from its last id */ };
}

// --- queue ------------------------------------------------------------------------------------
const started = new Map();  // job id -> [first wall time seen, blocks then]: for the ETA

function progressCell(job) {
  const p = job.progress;
  if (!p) return el("td", { class: "text muted" }, stateName(job.state) === "queued" ? "waiting" : "");
  const wanted = p.blocks_wanted || 0, done = p.blocks_measured || 0;
  const fraction = p.phase === "discharging" && wanted ? done / wanted
    : p.phase_time_limit_s ? Math.min(p.phase_time_s / p.phase_time_limit_s, 1) : 0;
  const now = Date.now() / 1000;
  if (!started.has(job.job_id) || p.phase !== "discharging") started.set(job.job_id, [now, done]);
  const [t0, d0] = started.get(job.job_id);
  const eta = done > d0 && wanted > done ? (now - t0) / (done - d0) * (wanted - done) : null;
  const bar = el("span", { class: "bar", title: `${Math.round(fraction * 100)} %` }, el("span"));
  bar.firstChild.style.width = `${Math.round(fraction * 100)}%`;
  const text = p.phase === "discharging"
    ? ` t = ${fixed(p.phase_time_s, 2)} s · ${done}/${wanted} blocks${eta ? ` · ETA ${Math.ceil(eta)} s` : ""}`
    : ` settling ${fixed(p.phase_time_s, 3)} s`;
  return el("td", { class: "text progress" }, bar, text);
}

function jobRow(job) {
  const p = job.parameters || {};
  const q = job.progress && job.progress.current_rate_beads_per_s;
  const state = stateName(job.state);
  return el("tr", { "data-job": job.job_id },
    el("td", {}, el("a", { href: `/jobs/${job.job_id}` }, job.job_id)),
    el("td", { class: "text" }, job.owner),
    el("td", { class: "text label", title: job.label || "" }, job.label),
    el("td", { class: `text state-${state}` }, state),
    el("td", {}, fmt(p.hopper_angle_deg)), el("td", {}, fmt(p.orifice_radius_cm)),
    el("td", {}, fmt(p.gap_over_d)), el("td", {}, fmt(p.plate_friction)), el("td", {}, p.bead_count),
    progressCell(job),
    el("td", {}, q ? fmt(q, 4) : job.run_id ? el("a", { href: `/runs/${job.run_id}` }, `run ${job.run_id}`) : ""),
    el("td", { class: "text muted" }, job.message));
}

async function showQueue() {
  main.append(el("h1", {}, "Queue"));
  const body = await api("/api/jobs?limit=200");
  const jobs = new Map(body.jobs.map((j) => [j.job_id, j]));
  const tbody = el("tbody");
  const head = el("tr", {}, ["job", "owner", "label", "state", "β (deg)", "R (cm)", "ε (d)", "μ_w", "beads", "progress", "Q (beads/s)", "message"]
    .map((h, i) => el("th", { class: [1, 2, 3, 9, 11].includes(i) ? "text" : "" }, h)));
  const render = () => {
    const rows = [];
    const bySweep = new Map();
    for (const j of jobs.values()) {
      if (!j.sweep_id) { rows.push(jobRow(j)); continue; }
      if (!bySweep.has(j.sweep_id)) bySweep.set(j.sweep_id, []);
      bySweep.get(j.sweep_id).push(j);
    }
    for (const [id, members] of bySweep) {
      const counts = Object.entries(body.sweeps[id] || {}).map(([s, n]) => `${n} ${s}`).join(", ");
      rows.push(el("tr", { class: "sweep" }, el("td", { colspan: 12 }, `sweep ${id}: ${counts}`)));
      rows.push(...members.map(jobRow));
    }
    tbody.replaceChildren(...rows);
  };
  render();
  main.append(body.jobs.length ? el("div", { class: "scroll" }, el("table", { id: "queue" }, el("thead", {}, head), tbody))
    : el("p", { class: "muted" }, "No jobs yet. Submit one with `siloflow submit`."));
  onEvent = (e) => {
    const id = String(e.job_id);
    if (e.state) {
      const old = jobs.get(id);
      jobs.set(id, { ...(old || {}), ...e.state, parameters: old ? old.parameters : e.state.spec, progress: old ? old.progress : null });
      if (!old) return reloadSoon();  // a new job: reload for its parameters and sweep counts
      if (!["leased", "running"].includes(stateName(e.state.state))) jobs.get(id).progress = null;
    } else if (e.progress && jobs.has(id)) {
      jobs.get(id).progress = e.progress;
    } else if (e.result && jobs.has(id)) {
      jobs.get(id).run_id = e.result.summary.run_id;
      refreshStatus();
    } else {
      return;
    }
    render();
  };
}

// --- a job ------------------------------------------------------------------------------------
async function showJob(id) {
  const body = await api(`/api/jobs/${id}`);
  const job = body.job;
  if (job.run_id) return showRun(job.run_id, job);
  const p = job.parameters;
  const info = el("dl", {});
  const facts = () => {
    info.replaceChildren(
      el("dt", {}, "state"), el("dd", { class: `state-${stateName(job.state)}` }, stateName(job.state)),
      el("dt", {}, "owner"), el("dd", {}, job.owner),
      el("dt", {}, "label"), el("dd", { id: "job-label" }, job.label || "—"),
      el("dt", {}, "β, R, ε, μ_w"), el("dd", {}, `${fmt(p.hopper_angle_deg)}°, ${fmt(p.orifice_radius_cm)} cm, ${fmt(p.gap_over_d)} d, ${fmt(p.plate_friction)}`),
      el("dt", {}, "beads, W"), el("dd", {}, `${p.bead_count}, ${fmt(p.width_cm)} cm`),
      el("dt", {}, "message"), el("dd", {}, job.message || "—"));
  };
  facts();
  const progress = el("p", { class: "muted", id: "progress" });
  const blocks = (body.live && body.live.blocks) || [];
  const showProgress = (pr) => {
    if (!pr) return;
    progress.textContent = pr.phase === "discharging"
      ? `discharging: t = ${fixed(pr.phase_time_s, 3)} s of ${fixed(pr.phase_time_limit_s, 1)} s, ${pr.blocks_measured}/${pr.blocks_wanted} blocks, Q now ${fmt(pr.current_rate_beads_per_s, 4)} beads/s, ${pr.beads_above_exit} beads above the exit`
      : `settling: t = ${fixed(pr.phase_time_s, 3)} s (at most ${fixed(pr.phase_time_limit_s, 2)} s)`;
  };
  showProgress(body.live && body.live.progress);
  main.append(el("h1", {}, `Job ${id}`), el("div", { class: "card" }, info, progress));
  const card = el("div", { class: "card" }, el("h2", {}, "Flow rate per block, Q_i (beads/s)"));
  main.append(card);
  const c = chart(card, {
    type: "bar",
    data: { labels: blocks.map((b) => b.index), datasets: [{ label: "Q_i", data: blocks.map((b) => b.rate_beads_per_s), backgroundColor: COLORS[0] }] },
    options: { animation: false, maintainAspectRatio: false, scales: { x: { title: { display: true, text: "block" } }, y: { title: { display: true, text: "beads/s" } } } },
  });
  c.canvas.id = "blocks-chart";
  onEvent = (e) => {
    if (String(e.job_id) !== String(id)) return;
    if (e.block) {
      c.data.labels.push(e.block.index);
      c.data.datasets[0].data.push(e.block.rate_beads_per_s);
      c.update();
    } else if (e.progress) {
      showProgress(e.progress);
    } else if (e.state) {
      Object.assign(job, e.state);
      facts();
    } else if (e.result) {
      route();
    }
  };
}

// --- a run ------------------------------------------------------------------------------------
function profileChart(parent, title, yTitle, bins, ys, fitLabel, fit) {
  const data = bins.map((x, k) => ({ x, y: ys[k] })).filter((d) => d.y !== null && !Number.isNaN(d.y));
  const sets = [points("measured", data, 0)];
  if (fit) sets.push(curve(fitLabel, sample(-1, 1, fit), 1));
  const card = el("div", { class: "card" }, el("h2", {}, title));
  parent.append(card);
  chart(card, scatterConfig("x / R", yTitle, sets));
}

async function showRun(id, job) {
  const run = await api(`/api/runs/${id}`);
  const s = run.summary, r = run.report, f = r.fit || {}, fl = r.fluctuations || {};
  main.append(el("h1", {}, `Run ${id}`, job ? el("span", { class: "muted" }, ` (job ${job.job_id})`) : null));
  const downloads = el("p", {}, "Download: ",
    ...["runs", "blocks", "profiles", "crossings"].flatMap((w) => [el("a", { href: `/api/runs/${id}/${w}.csv` }, `${w}.csv`), " "]),
    el("a", { href: `/api/runs/${id}/profiles.json` }, "profiles.json"), " ",
    el("a", { href: `/api/runs/${id}` }, "whole run (JSON)"));
  const facts = el("dl", {},
    el("dt", {}, "ended"), el("dd", {}, s.state),
    el("dt", {}, "owner, created"), el("dd", {}, `${s.owner}, ${s.created_at}`),
    ...(job && job.label ? [el("dt", {}, "label"), el("dd", { id: "job-label" }, job.label)] : []),
    el("dt", {}, "β, R, ε, μ_w"), el("dd", {}, `${fmt(s.hopper_angle_deg)}°, ${fmt(s.orifice_radius_cm)} cm, ${fmt(s.gap_over_d)} d, ${fmt(s.plate_friction)}`),
    el("dt", {}, "W, d, beads, seed"), el("dd", {}, `${fmt(s.width_cm)} cm, ${fmt(s.diameter_cm)} cm, ${s.bead_count}, ${s.seed}`),
    el("dt", {}, "Q (beads/s)"), el("dd", { id: "run-q" }, s.flow_rate_mean_beads_per_s === null ? "—" :
      `${fmt(s.flow_rate_mean_beads_per_s, 5)} ± ${fmt(s.flow_rate_sem_beads_per_s, 2)} (σ ${fmt(s.flow_rate_std_beads_per_s, 3)}, ${s.blocks_measured} blocks)`),
    el("dt", {}, "steady flow"), el("dd", { id: "run-steady" }, s.flow_rate_drift == null ? "—" :
      `${s.steady_flow ? "yes" : "NO"}: the 2nd half of the blocks ${s.flow_rate_drift >= 0 ? "+" : ""}${fixed(100 * s.flow_rate_drift, 1)} ± ${fixed(100 * s.flow_rate_drift_error, 1)} % on the 1st`),
    el("dt", {}, "v_c (cm/s), a"), el("dd", {}, `${withError(f.v_c_cm_s)}, ${withError(f.a)}`),
    el("dt", {}, "φ_c, b"), el("dd", {}, `${withError(f.phi_c)}, ${withError(f.b)}`),
    el("dt", {}, "J_c = φ_c v_c (cm/s)"), el("dd", {}, withError(f.j_c_cm_s)),
    el("dt", {}, "δv_x, δv_z (cm/s)"), el("dd", {}, fl.error ? fl.error :
      `σ ${fmt(fl.std_dvx_cm_s)}, ${fmt(fl.std_dvz_cm_s)}; r = ${fmt(fl.correlation, 2)}; Shapiro–Wilk p = ${fmt(fl.shapiro_wilk_dvx && fl.shapiro_wilk_dvx.p, 2)}, ${fmt(fl.shapiro_wilk_dvz && fl.shapiro_wilk_dvz.p, 2)} (n = ${fl.samples})`),
    el("dt", {}, "engine, wall time"), el("dd", {}, `${r.engine_version}, ${fixed(r.wall_time_s, 1)} s for ${r.steps} steps`));
  main.append(el("div", { class: "card" }, facts, downloads, (f.errors || []).length ? el("p", { class: "muted" }, "fits: " + f.errors.join("; ")) : null));
  const grid = el("div", { class: "cards" });
  main.append(grid);
  const blocks = (r.flow_rate && r.flow_rate.blocks) || [];
  const mean = s.flow_rate_mean_beads_per_s, sd = s.flow_rate_std_beads_per_s;
  const bcard = el("div", { class: "card" }, el("h2", {}, "Flow rate per block, Q_i"));
  grid.append(bcard);
  const last = Math.max(blocks.length - 1, 1);
  const band = (v, label, i) => curve(label, [{ x: 0, y: v }, { x: last, y: v }], i);
  const sets = [points("Q_i", blocks.map((b) => ({ x: b.index, y: b.rate_beads_per_s })), 0)];
  if (mean !== null) sets.push(band(mean, "mean", 1), band(mean + sd, "mean ± σ", 2), band(mean - sd, "", 2));
  chart(bcard, scatterConfig("block", "beads/s", sets));
  const pr = r.profiles || {};
  const x = pr.x_over_r || [];
  const a = f.a && f.a.value, b = f.b && f.b.value, vc = f.v_c_cm_s && f.v_c_cm_s.value, phic = f.phi_c && f.phi_c.value;
  profileChart(grid, "Solid fraction φ(x/R)", "φ", x, pr.phi || [], "φ_c (1 − (x/R)²)^b",
    phic && b !== undefined ? (u) => phic * Math.pow(1 - u * u, b) : null);
  profileChart(grid, "Downward velocity −v_z(x/R)", "−v_z (cm/s)", x, (pr.vz_cm_s || []).map((v, k) => (pr.counts[k] > 0 ? -v : null)),
    "v_c (1 − (x/R)²)^a", vc && a !== undefined ? (u) => vc * Math.pow(1 - u * u, a) : null);
  profileChart(grid, "Horizontal velocity v_x(x/R)", "v_x (cm/s)", x, (pr.vx_cm_s || []).map((v, k) => (pr.counts[k] > 0 ? v : null)), "", null);
  if ((fl.x_over_r || []).length) {
    profileChart(grid, "Velocity fluctuations σ(δv_z) across the orifice", "σ(δv_z) (cm/s)", fl.x_over_r, fl.std_dvz_cm_s_by_x, "", null);
  }
}

// --- runs ---------------------------------------------------------------------------------------
const FILTERS = [["beta", "β (deg)", "0..30"], ["radius", "R", "1cm..2cm"], ["gap", "ε", "1.05d..1.2d"],
  ["wall_friction", "μ_w", "0..0.4"], ["state", "ended", "measured"], ["owner", "owner", ""]];
const COLUMNS = [["run_id", "run"], ["owner", "owner"], ["state", "ended"], ["hopper_angle_deg", "β (deg)"],
  ["orifice_radius_cm", "R (cm)"], ["gap_over_d", "ε (d)"], ["plate_friction", "μ_w"], ["bead_count", "beads"],
  ["flow_rate_mean_beads_per_s", "Q (beads/s)"], ["flow_rate_sem_beads_per_s", "s.e.m."], ["v_c_cm_s", "v_c (cm/s)"],
  ["phi_c", "φ_c"], ["created_at", "created"]];

function filterForm(params, onSubmit) {
  const inputs = FILTERS.map(([key, label, hint]) =>
    el("label", {}, label, el("input", { name: key, value: params.get(key) || "", placeholder: hint })));
  return el("form", { class: "filters", onsubmit: (ev) => {
    ev.preventDefault();
    const next = new URLSearchParams();
    for (const i of ev.target.querySelectorAll("input")) if (i.value.trim()) next.set(i.name, i.value.trim());
    onSubmit(next);
  } }, ...inputs, el("button", { type: "submit" }, "Filter"));
}

function go(path, params) {
  const q = params.toString();
  history.pushState({}, "", q ? `${path}?${q}` : path);
  route();
}

async function showRuns() {
  const params = new URLSearchParams(location.search);
  main.append(el("h1", {}, "Stored runs"), filterForm(params, (next) => go("/runs", next)));
  const sort = params.get("sort") || "run_id", order = params.get("order") || "asc";
  const offset = Number(params.get("offset") || 0), limit = 50;
  const query = new URLSearchParams(params);
  query.set("limit", limit);
  const body = await api(`/api/runs?${query}`);
  const head = el("tr", {}, COLUMNS.map(([key, label]) => el("th", { class: `sortable${["owner", "state", "created_at"].includes(key) ? " text" : ""}`, "data-sort": key, onclick: () => {
    const next = new URLSearchParams(params);
    next.set("sort", key);
    next.set("order", sort === key && order === "asc" ? "desc" : "asc");
    next.delete("offset");
    go("/runs", next);
  } }, label + (sort === key ? (order === "asc" ? " ▲" : " ▼") : ""))));
  const rows = body.runs.map((r) => el("tr", {}, COLUMNS.map(([key]) => {
    const v = r[key];
    if (key === "run_id") return el("td", {}, el("a", { href: `/runs/${v}` }, v));
    if (typeof v === "string") return el("td", { class: "text" }, v);
    return el("td", {}, typeof v === "number" && !Number.isInteger(v) ? fmt(v, 4) : v);
  })));
  const page = (delta) => { const next = new URLSearchParams(params); next.set("offset", Math.max(0, offset + delta)); go("/runs", next); };
  main.append(el("p", { class: "muted", id: "runs-count" }, `${body.total} runs match`),
    el("div", { class: "scroll" }, el("table", { id: "runs" }, el("thead", {}, head), el("tbody", {}, rows))),
    el("div", { class: "pager" },
      el("button", { class: "plain", disabled: offset === 0 ? "" : null, onclick: () => page(-limit) }, "← previous"),
      `${body.total ? offset + 1 : 0}–${offset + body.runs.length} of ${body.total}`,
      el("button", { class: "plain", disabled: offset + limit >= body.total ? "" : null, onclick: () => page(limit) }, "next →"),
      el("a", { href: `/figures?${new URLSearchParams([...params].filter(([k]) => FILTERS.some(([f]) => f === k)))}` }, "figures of these runs")));
}

// --- sweep figures -------------------------------------------------------------------------------
const groupLabel = (g) => `β = ${fmt(g.hopper_angle_deg)}°, ε = ${fmt(g.gap_over_d)} d, μ_w = ${fmt(g.plate_friction)}`;

async function showFigures() {
  const params = new URLSearchParams(location.search);
  main.append(el("h1", {}, "Sweep figures"), filterForm(params, (next) => go("/figures", next)));
  const [fit, runs] = await Promise.all([api(`/api/fit?${params}`), api(`/api/runs?${params}&limit=1000`)]);
  const grid = el("div", { class: "cards" });
  main.append(el("p", { class: "muted" }, `${runs.total} runs, ${fit.groups.length} groups of equal β, ε, μ_w`), grid);
  const card = (title) => { const c = el("div", { class: "card" }, el("h2", {}, title)); grid.append(c); return c; };
  const qr = [], vc = [], phi = [], jc = [];
  fit.groups.forEach((g, i) => {
    const rows = runs.runs.filter((r) => g.run_ids.includes(r.run_id));
    qr.push(points(groupLabel(g), rows.filter((r) => r.flow_rate_mean_beads_per_s !== null).map((r) => ({ x: r.orifice_radius_cm, y: r.flow_rate_mean_beads_per_s })), i));
    const law = g.runs.filter((r) => r.predicted_beads_per_s !== undefined && r.predicted_beads_per_s !== null)
      .map((r) => ({ x: r.orifice_radius_cm, y: r.predicted_beads_per_s }));
    if (law.length) qr.push(curve(`Eq. 6, r = ${fmt(g.pearson_r, 4)}`, law, i));
    vc.push(points(groupLabel(g), rows.filter((r) => r.v_c_cm_s !== null).map((r) => ({ x: r.orifice_radius_cm, y: r.v_c_cm_s })), i));
    phi.push(points(groupLabel(g), rows.filter((r) => r.phi_c !== null).map((r) => ({ x: r.orifice_radius_cm, y: r.phi_c })), i));
    jc.push(points(groupLabel(g), rows.filter((r) => r.j_c_cm_s !== null).map((r) => ({ x: r.orifice_radius_cm, y: r.j_c_cm_s })), i));
    const rs = rows.map((r) => r.orifice_radius_cm);
    const lo = Math.min(...rs, 0.1), hi = Math.max(...rs, 0.2);
    if (g.gamma && g.gamma.value) vc.push(curve(`√(2γgR), γ = ${withError(g.gamma)}`, sample(lo, hi, (R) => Math.sqrt(2 * g.gamma.value * G_CM_S2 * R)), i));
    if (g.phi_inf && g.phi_inf.value) phi.push(curve(`φ_∞ (1 − α₁e^{−R/α₂}), φ_∞ = ${withError(g.phi_inf)}`,
      sample(lo, hi, (R) => g.phi_inf.value * (1 - g.alpha1.value * Math.exp(-R / g.alpha2_cm.value))), i));
  });
  chart(card("Flow rate Q(R), with the law (Eq. 6)"), scatterConfig("orifice radius R (cm)", "Q (beads/s)", qr));
  chart(card("Velocity at the centre v_c(R)"), scatterConfig("R (cm)", "v_c (cm/s)", vc));
  chart(card("Solid fraction at the centre φ_c(R)"), scatterConfig("R (cm)", "φ_c", phi));
  chart(card("Flux at the centre J_c(R) = φ_c v_c"), scatterConfig("R (cm)", "J_c (cm/s)", jc));
  const byGap = new Map();
  for (const r of runs.runs) {
    if (r.flow_rate_mean_beads_per_s === null) continue;
    const k = fmt(r.gap_over_d);
    if (!byGap.has(k)) byGap.set(k, []);
    byGap.get(k).push({ x: r.plate_friction, y: r.flow_rate_mean_beads_per_s });
  }
  chart(card("Flow rate against bead–plate friction, per ε"), scatterConfig("μ_w", "Q (beads/s)",
    [...byGap].map(([gap, data], i) => points(`ε = ${gap} d`, data.sort((p, q) => p.x - q.x), i))));
  for (const g of fit.groups) for (const e of g.errors || []) main.append(el("p", { class: "muted" }, `${groupLabel(g)}: ${e}`));
}

// --- routing ------------------------------------------------------------------------------------
async function route() {
  clearView();
  const path = location.pathname;
  for (const a of document.querySelectorAll("nav a")) {
    a.classList.toggle("here", a.getAttribute("href") === (path.startsWith("/jobs") ? "/" : "/" + path.split("/")[1]));
  }
  try {
    const session = await api("/api/session");
    if (!session.user) return showLogin();
    await refreshStatus();
    let m;
    if (path === "/") await showQueue();
    else if ((m = path.match(/^\/jobs\/(\d+)$/))) await showJob(m[1]);
    else if ((m = path.match(/^\/runs\/(\d+)$/))) await showRun(m[1]);
    else if (path === "/runs") await showRuns();
    else if (path === "/figures") await showFigures();
    else main.append(el("p", { class: "error" }, `no page ${path}`));
    connectLive();
  } catch (e) {
    showError(e);
  }
}

document.addEventListener("click", (ev) => {
  const a = ev.target.closest("a");
  if (!a || a.origin !== location.origin || a.pathname.startsWith("/api/") || ev.ctrlKey || ev.metaKey) return;
  ev.preventDefault();
  history.pushState({}, "", a.pathname + a.search);
  route();
});
window.addEventListener("popstate", route);
route();
