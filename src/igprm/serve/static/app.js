// igprm operator page: plain JavaScript, no build step, no external resources.
// Coordinates sent to the API are pixels (x, y) of the map image (x along columns,
// y along rows, row 0 at the top), snapped to cell centres.
"use strict";

const PATH_COLOR = "#1f5fff";
const ZONE_COLOR = "#e07b00";  // the reading's speed zones, dashed
const START_COLOR = "#1fa83a";
const GOAL_COLOR = "#e0201b";
const EDGE_COLOR = "rgba(90, 90, 90, 0.22)";
const NODE_COLOR = "rgba(70, 70, 70, 0.55)";
const FREE_GREY = 254;                      // the map PNG's free cells (maps.py)
const MAX_VIEW = { width: 900, height: 640 }; // largest drawn map, CSS pixels
// Region colours (fill drawn translucent), one per region in file order.
const REGION_COLORS = ["#d9480f", "#2b8a3e", "#5f3dc4", "#c2255c", "#1864ab", "#e67700", "#0b7285", "#862e9c",
  "#5c940d", "#a61e4d"];

const $ = (id) => document.getElementById(id);

const state = {
  maps: [], models: [], map: null, mapImage: null, mapPixels: null,
  start: null, goal: null, response: null, request: null, costImages: {}, drawings: new Map(), mapToken: 0,
  regionSets: [], regions: null, labelBoxes: [],
};

// Exposed for people debugging the page and for the end-to-end test.
window.igprm = {
  state, pathColor: PATH_COLOR, lastResult: null, lastError: null,
  toCanvas: (x, y, canvas) => toCanvas(canvas || $("map-canvas"), x, y),
  toClient: (x, y) => {
    const c = $("map-canvas"), r = c.getBoundingClientRect();
    return { x: r.left + x * r.width / state.map.width, y: r.top + y * r.height / state.map.height };
  },
};

function setState(name) {
  document.body.dataset.state = name;
  $("map-canvas").dataset.state = name;
}

function status(text, kind) {
  const el = $("status");
  el.textContent = text || "";
  el.className = "status" + (kind ? " " + kind : "");
}

async function api(path, options) {
  const res = await fetch(path, options);
  let body = null;
  try { body = await res.json(); } catch (e) { body = { error: "bad_response", detail: res.statusText }; }
  if (!res.ok) {
    const err = new Error(body.detail || body.error || res.statusText);
    err.status = res.status;
    err.body = body;
    throw err;
  }
  return body;
}

// Roadmap drawings by id (an answer names its roadmap's drawing; the same id is the same
// drawing, so each is fetched once), the most recent DRAWINGS_KEPT of them.
const DRAWINGS_KEPT = 32;

async function loadDrawing(ref) {
  if (!state.drawings.has(ref.id)) {
    state.drawings.set(ref.id, await api(ref.url));
    while (state.drawings.size > DRAWINGS_KEPT) state.drawings.delete(state.drawings.keys().next().value);
  }
  return state.drawings.get(ref.id);
}

function loadImage(url) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error("cannot load image " + url));
    img.src = url;
  });
}

function el(tag, attrs, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") node.className = v;
    else if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
    else node.setAttribute(k, v);
  }
  for (const c of children) node.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return node;
}

const fmt = (v, d = 2) => (v === null || v === undefined || Number.isNaN(v) ? "–" : Number(v).toFixed(d));

// ------------------------------------------------------------------ maps
async function loadMaps(selectId) {
  const data = await api("/api/maps");
  state.maps = data.maps;
  const select = $("map-select");
  select.innerHTML = "";
  const groups = { synthetic: "Synthetic scenes", bundled: "Bundled buildings", upload: "Uploaded" };
  for (const [source, label] of Object.entries(groups)) {
    const items = state.maps.filter((m) => m.source === source);
    if (!items.length) continue;
    const group = el("optgroup", { label });
    for (const m of items) group.append(el("option", { value: m.id }, `${m.name} (${m.width}×${m.height}, ${m.resolution} m/px)`));
    select.append(group);
  }
  select.value = selectId || state.maps[0].id;
  await selectMap(select.value);
}

async function selectMap(id) {
  const map = state.maps.find((m) => m.id === id);
  if (!map) return;
  const token = ++state.mapToken;
  setState("loading");
  const image = await loadImage(map.image);
  if (token !== state.mapToken) return; // another map was chosen meanwhile
  const off = document.createElement("canvas");
  off.width = map.width; off.height = map.height;
  const octx = off.getContext("2d");
  octx.drawImage(image, 0, 0);
  state.map = map;
  state.mapImage = image;
  state.mapPixels = octx.getImageData(0, 0, map.width, map.height).data;
  state.start = state.goal = null;
  state.response = null;
  window.igprm.lastResult = null;
  if (state.models.some((m) => m.name === map.model)) {
    $("model-select").value = map.model;
    renderExamples();
  }
  sizeCanvas($("map-canvas"), MAX_VIEW.width, MAX_VIEW.height);
  clearResults();
  updatePoints();
  await loadRegions(map.id);
  if (token !== state.mapToken) return;
  redraw();
  setState("ready");
}

// ------------------------------------------------------------------ named places
async function loadRegions(mapId, selectId) {
  let sets = [];
  try {
    sets = (await api(`/api/maps/${encodeURIComponent(mapId)}/regions`)).region_sets;
  } catch (err) {
    status(`cannot load the map's regions: ${err.message}`, "error");
  }
  state.regionSets = sets;
  const select = $("regions-select");
  select.innerHTML = "";
  select.append(el("option", { value: "" }, "none"));
  for (const s of sets) {
    const label = s.source === "bundled" ? `bundled: ${s.name}` : `uploaded: ${s.name}`;
    select.append(el("option", { value: s.id }, `${label} (${s.names.length})`));
  }
  const pick = selectId || (sets.length ? sets[0].id : "");
  select.value = pick;
  selectRegions(pick);
}

function selectRegions(id) {
  state.regions = state.regionSets.find((s) => s.id === id) || null;
  renderPlaces();
  redraw();
}

function regionColor(i) { return REGION_COLORS[i % REGION_COLORS.length]; }

function renderPlaces() {
  const box = $("regions-list");
  box.innerHTML = "";
  if (!state.regions) {
    box.append(el("div", { class: "muted" }, state.regionSets.length ? "no regions chosen" : "this map has no regions: upload a file"));
    return;
  }
  state.regions.regions.forEach((r, i) => {
    const sw = el("i", {});
    sw.style.background = regionColor(i);
    const title = r.aliases.length ? `also: ${r.aliases.join(", ")}` : r.name;
    const chip = el("button", { type: "button", class: "place", title, "data-place": r.name,
      onclick: () => insertPlace(r.name) }, sw, r.name);
    chip.append(el("small", {}, `${fmt(r.area_m2, 0)} m²`));
    box.append(chip);
  });
  box.append(el("a", { class: "geojson", href: `/api/regions/${encodeURIComponent(state.regions.id)}/regions.geojson`,
    download: "" }, "regions (GeoJSON)"));
}

function insertPlace(name) {
  const box = $("instruction");
  const start = box.selectionStart ?? box.value.length, end = box.selectionEnd ?? box.value.length;
  const before = box.value.slice(0, start), after = box.value.slice(end);
  const pad = before && !/\s$/.test(before) ? " " : "";
  const tail = after && !/^[\s,.;]/.test(after) ? " " : "";
  box.value = before + pad + name + tail + after;
  const at = (before + pad + name).length;
  box.focus();
  box.setSelectionRange(at, at);
  status(`inserted “${name}”`, "ok");
}

async function uploadRegions(ev) {
  ev.preventDefault();
  const files = $("regions-files").files;
  if (!state.map) return;
  if (!files.length) { status("choose a regions file to upload", "error"); return; }
  const form = new FormData();
  for (const f of files) form.append("file", f);
  status("uploading regions…");
  try {
    const found = await api(`/api/maps/${encodeURIComponent(state.map.id)}/regions`, { method: "POST", body: form });
    await loadRegions(state.map.id, found.id);
    status(`regions ${found.name}: ${found.names.join(", ")}`, "ok");
  } catch (err) {
    status(`regions refused: ${err.message}`, "error");
  }
}

// Adds a region's polygons (parts: [[ring of [x, y] px, ...], ...]) to the current path,
// scaled by (sx, sy) onto the canvas.
function traceParts(ctx, parts, sx, sy) {
  for (const rings of parts) {
    for (const ring of rings) {
      ctx.moveTo(ring[0][0] * sx, ring[0][1] * sy);
      for (const [x, y] of ring.slice(1)) ctx.lineTo(x * sx, y * sy);
      ctx.closePath();
    }
  }
}

function drawRegions(canvas, ctx, sx, sy, withLabels) {
  if (!state.regions || !$("show-regions").checked) return;
  const boxes = [];
  const font = Math.max(11, Math.min(15, Math.round(canvas.width / 70)));
  ctx.save();
  state.regions.regions.forEach((r, i) => {
    const color = regionColor(i);
    ctx.beginPath();
    traceParts(ctx, r.parts, sx, sy);
    ctx.globalAlpha = 0.2;
    ctx.fillStyle = color;
    ctx.fill("evenodd");
    ctx.globalAlpha = 0.9;
    ctx.strokeStyle = color;
    ctx.lineWidth = 1.5;
    ctx.stroke();
    if (!withLabels) return;
    ctx.globalAlpha = 1;
    ctx.font = `600 ${font}px system-ui, sans-serif`;
    const w = ctx.measureText(r.name).width + 8, h = font + 6;
    const x = r.label[0] * sx - w / 2, y = r.label[1] * sy - h / 2;
    ctx.fillStyle = "rgba(255, 255, 255, 0.85)";
    ctx.fillRect(x, y, w, h);
    ctx.strokeRect(x, y, w, h);
    ctx.fillStyle = color;
    ctx.textBaseline = "middle";
    ctx.fillText(r.name, x + 4, y + h / 2);
    boxes.push({ name: r.name, x, y, w, h });
  });
  ctx.restore();
  if (withLabels) state.labelBoxes = boxes;
}

function placeAt(canvas, ev) {
  const rect = canvas.getBoundingClientRect();
  const cx = (ev.clientX - rect.left) * canvas.width / rect.width, cy = (ev.clientY - rect.top) * canvas.height / rect.height;
  const hit = state.labelBoxes.find((b) => cx >= b.x && cx <= b.x + b.w && cy >= b.y && cy <= b.y + b.h);
  return hit ? hit.name : null;
}

function isFree(x, y) {
  const m = state.map;
  const c = Math.floor(x), r = Math.floor(y);
  if (c < 0 || r < 0 || c >= m.width || r >= m.height) return false;
  return state.mapPixels[4 * (r * m.width + c)] === FREE_GREY;
}

async function uploadMap(ev) {
  ev.preventDefault();
  const image = $("upload-image").files[0];
  if (!image) { status("choose an image file to upload", "error"); return; }
  const form = new FormData();
  form.append("image", image);
  const yaml = $("upload-yaml").files[0];
  if (yaml) form.append("yaml", yaml);
  const res = $("upload-resolution").value.trim();
  if (res) form.append("resolution", res);
  status("uploading…");
  try {
    const entry = await api("/api/maps", { method: "POST", body: form });
    await loadMaps(entry.id);
    status(`uploaded ${entry.name}: ${entry.width}×${entry.height} px`, "ok");
  } catch (err) {
    status(`upload refused: ${err.message}`, "error");
  }
}

// ------------------------------------------------------------------ models and examples
async function loadModels() {
  const data = await api("/api/models");
  state.models = data.models;
  const select = $("model-select");
  select.innerHTML = "";
  for (const m of state.models) select.append(el("option", { value: m.name }, m.name));
  if (data.default) select.value = data.default;
  renderExamples();
}

function renderExamples() {
  const box = $("examples");
  box.innerHTML = "";
  const model = state.models.find((m) => m.name === $("model-select").value);
  if (!model) return;
  for (const [intent, texts] of Object.entries(model.examples)) {
    box.append(el("div", { class: "intent" }, intent.replace(/_/g, " ")));
    for (const t of texts) box.append(el("button", { type: "button", class: "chip", onclick: () => useExample(t) }, t));
  }
}

function useExample(text) {
  const box = $("instruction");
  if ($("compare-mode").checked && box.value.trim()) box.value = box.value.replace(/\s*$/, "") + "\n" + text;
  else box.value = text;
}

function instructions() {
  const text = $("instruction").value;
  if (!$("compare-mode").checked) return [text];
  return text.split("\n").map((s) => s.trim()).filter((s) => s.length);
}

// ------------------------------------------------------------------ canvas
function sizeCanvas(canvas, maxW, maxH) {
  const m = state.map;
  const scale = Math.min(maxW / m.width, maxH / m.height);
  canvas.width = Math.max(1, Math.round(m.width * scale));
  canvas.height = Math.max(1, Math.round(m.height * scale));
}

function toCanvas(canvas, x, y) {
  return { x: x * canvas.width / state.map.width, y: y * canvas.height / state.map.height };
}

// The reading's zones: each zone's place outlined dashed, with its speed limit.
function drawZones(ctx, result, sx, sy) {
  const zones = ((result.reading || {}).zones || []).filter((z) => z.place);
  if (!zones.length || !state.regions) return;
  ctx.save();
  ctx.strokeStyle = ZONE_COLOR;
  ctx.fillStyle = ZONE_COLOR;
  ctx.lineWidth = 2.5;
  ctx.setLineDash([6, 4]);
  ctx.font = "600 12px system-ui, sans-serif";
  for (const z of zones) {
    const region = state.regions.regions.find((r) => r.name === z.place);
    if (!region) continue;
    ctx.beginPath();
    traceParts(ctx, region.parts, sx, sy);
    ctx.stroke();
    const speed = z.speed != null ? z.speed : (z.pace === "careful" ? 50 : null);
    if (speed != null) ctx.fillText(`${speed} %`, region.label[0] * sx + 4, region.label[1] * sy + 18);
  }
  ctx.restore();
}

function drawScene(canvas, result) {
  const ctx = canvas.getContext("2d");
  const m = state.map;
  const sx = canvas.width / m.width, sy = canvas.height / m.height;
  ctx.imageSmoothingEnabled = false;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.drawImage(state.mapImage, 0, 0, canvas.width, canvas.height);
  const main = canvas === $("map-canvas");
  if (main) state.labelBoxes = [];
  if (result) {
    const cost = state.costImages[result.id];
    if (cost && $("show-cost").checked) ctx.drawImage(cost, 0, 0, canvas.width, canvas.height);
    const drawing = state.drawings.get(result.roadmap.id);
    if (drawing && $("show-roadmap").checked) {
      ctx.strokeStyle = EDGE_COLOR;
      ctx.lineWidth = 1;
      ctx.beginPath();
      for (const [x1, y1, x2, y2] of drawing.segments) {
        ctx.moveTo(x1 * sx, y1 * sy);
        ctx.lineTo(x2 * sx, y2 * sy);
      }
      ctx.stroke();
      ctx.fillStyle = NODE_COLOR;
      for (const [x, y] of drawing.nodes) ctx.fillRect(x * sx - 1, y * sy - 1, 2, 2);
    }
  }
  drawRegions(canvas, ctx, sx, sy, main);
  if (result) drawZones(ctx, result, sx, sy);
  if (result) {
    const path = result.path.pixels;
    if (path.length > 1 && $("show-path").checked) {
      ctx.strokeStyle = PATH_COLOR;
      ctx.lineWidth = Math.max(3, Math.min(canvas.width, canvas.height) / 160);
      ctx.lineJoin = ctx.lineCap = "round";
      ctx.beginPath();
      ctx.moveTo(path[0][0] * sx, path[0][1] * sy);
      for (const [x, y] of path.slice(1)) ctx.lineTo(x * sx, y * sy);
      ctx.stroke();
    }
  }
  const r = Math.max(4, Math.min(canvas.width, canvas.height) / 90);
  for (const [p, color] of [[state.start, START_COLOR], [state.goal, GOAL_COLOR]]) {
    if (!p) continue;
    ctx.fillStyle = color;
    ctx.strokeStyle = "#fff";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.arc(p[0] * sx, p[1] * sy, r, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
  }
}

function redraw() {
  if (!state.map) return;
  const single = state.response && state.response.results.length === 1 ? state.response.results[0] : null;
  drawScene($("map-canvas"), single);
  if (state.response && state.response.results.length > 1) {
    document.querySelectorAll("#compare-results canvas").forEach((c, i) => drawScene(c, state.response.results[i]));
  }
}

function onCanvasClick(ev) {
  if (!state.map) return;
  const canvas = $("map-canvas"), rect = canvas.getBoundingClientRect();
  const place = $("show-regions").checked ? placeAt(canvas, ev) : null;
  if (place) { insertPlace(place); return; }
  const x = (ev.clientX - rect.left) * state.map.width / rect.width;
  const y = (ev.clientY - rect.top) * state.map.height / rect.height;
  const cell = [Math.floor(x) + 0.5, Math.floor(y) + 0.5];
  if (!isFree(cell[0], cell[1])) {
    status(`(${fmt(cell[0], 1)}, ${fmt(cell[1], 1)}) is an obstacle or unknown cell: click free space`, "error");
    return;
  }
  if (!state.start || state.goal) {
    state.start = cell;
    state.goal = null;
    state.response = null;
    clearResults();
  } else {
    state.goal = cell;
  }
  status("");
  updatePoints();
  redraw();
}

function updatePoints() {
  const p = (q) => (q ? `(${fmt(q[0], 1)}, ${fmt(q[1], 1)})` : "–");
  $("points").textContent = `start ${p(state.start)}, goal ${p(state.goal)} px`;
}

// ------------------------------------------------------------------ planning
async function plan(force) {
  if (!state.start || !state.goal) { status("click the map to set a start and a goal first", "error"); return; }
  const texts = instructions();
  if ($("compare-mode").checked && texts.length < 2) {
    status("compare mode: write two or more instructions, one per line", "error");
    return;
  }
  const nodes = $("nodes").value.trim();
  const body = {
    map: state.map.id, start: state.start, goal: state.goal, coordinates: "pixels",
    model: $("model-select").value, seed: Number($("seed").value || 0), force: Boolean(force),
    nodes: nodes ? Number(nodes) : null,
  };
  if (state.regions) body.regions = state.regions.id;
  if (texts.length === 1 && !$("compare-mode").checked) body.instruction = texts[0];
  else body.instructions = texts;
  state.request = body;
  $("refusal").hidden = true;
  $("plan-btn").disabled = true;
  setState("planning");
  status("planning…");
  const t0 = performance.now();
  try {
    const data = await api("/api/plan", {
      method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body),
    });
    await Promise.all(data.results.map(async (r) => {
      if (r.cost_map.url && !state.costImages[r.id]) state.costImages[r.id] = await loadImage(r.cost_map.url);
    }).concat(data.results.map((r) => loadDrawing(r.roadmap))));
    state.response = data;
    window.igprm.lastResult = data;
    window.igprm.lastError = null;
    renderResults(data);
    redraw();
    const found = data.results.filter((r) => r.success).length;
    status(`${found} of ${data.results.length} path(s) found in ${fmt(performance.now() - t0, 0)} ms`, found ? "ok" : "error");
    setState("planned");
  } catch (err) {
    window.igprm.lastError = err.body || { error: "network", detail: err.message };
    showNotPlanned(err.body ? err.body.detail : err.message);
    if (err.body && err.body.error === "instruction_refused") showRefusal(err.body);
    status(`${err.status || ""} ${err.message}`.trim(), "error");
    setState(err.body && err.body.error === "instruction_refused" ? "refused" : "error");
  } finally {
    $("plan-btn").disabled = false;
  }
}

// A refused or failed plan: the previous sentence's reading, result and path must not stay on the page.
function showNotPlanned(detail) {
  clearResults();
  $("understood").replaceChildren(el("h3", {}, "Understood as"),
    el("div", { class: "muted", id: "not-planned" }, `Not planned: ${detail || "the request failed"}`));
  state.response = null;
  redraw();
}

function showRefusal(body) {
  $("refusal-message").textContent = body.detail;
  $("refusal-clauses").textContent = (body.clauses || []).map((c) => `“${c}”`).join(", ") || "–";
  $("refusal").hidden = false;
}

// ------------------------------------------------------------------ results
function clearResults() {
  $("understood").replaceChildren(el("h3", {}, "Understood as"), el("div", { class: "muted" }, "Plan to see how the instruction was read."));
  $("metrics").replaceChildren(el("h3", {}, "Result"), el("div", { class: "muted" }, "No plan yet."));
  $("downloads").replaceChildren(el("h3", {}, "Downloads"), el("div", { class: "muted" }, "Path (nav_msgs YAML/JSON) and Nav2 mask after a plan."));
  $("compare-results").replaceChildren();
  $("compare-results").hidden = true;
  $("single-results").hidden = false;
}

function relevanceNode(rel) {
  if (!rel) return el("div", { class: "muted" }, "relevance check not available");
  const box = el("div", {}, el("span", { class: `badge ${rel.verdict}` }, rel.verdict),
    ` score ${fmt(rel.score)} (threshold ${fmt(rel.threshold)})`);
  if (rel.message) box.append(el("div", { class: "muted" }, rel.message));
  return box;
}

// The structured reading, field by field: value (or "not said"), confidence, the words that decided it.
function readingNode(reading) {
  const dl = el("dl", { class: "kv reading" });
  if (!reading) return dl;
  const conf = reading.confidence || {}, ev = reading.evidence || {};
  for (const field of ["passage", "pace", "robot"]) {
    const v = reading[field];
    const words = (ev[field] || []).length ? ` — “${ev[field].join("”, “")}”` : "";
    dl.append(el("dt", {}, field), el("dd", { class: v ? "" : "muted" },
      v ? `${v} (${fmt(conf[field] ?? 1)})${words}` : "not said"));
  }
  for (const field of ["avoid", "via"]) {
    const xs = reading[field] || [];
    dl.append(el("dt", {}, field), el("dd", { class: xs.length ? "" : "muted" }, xs.length ? xs.join(", ") : "none"));
  }
  if (reading.clearance_m != null) dl.append(el("dt", {}, "clearance"), el("dd", {}, `${reading.clearance_m} m from obstacles`));
  const margins = Object.entries(reading.margins || {});
  if (margins.length) dl.append(el("dt", {}, "margins"), el("dd", {}, margins.map(([p, m]) => `${m} m from ${p}`).join(", ")));
  if ((reading.zones || []).length) dl.append(el("dt", {}, "zones"), el("dd", {}, reading.zones.map((z) =>
    `${z.place || "whole route"}: ${z.speed != null ? `${z.speed} % speed` : ""}${z.speed != null && z.pace ? ", " : ""}${z.pace || ""}`).join("; ")));
  if ((reading.ambiguous || []).length) dl.append(el("dt", {}, "ambiguous"), el("dd", {}, reading.ambiguous.join(", ")));
  if ((reading.unknown_places || []).length) dl.append(el("dt", {}, "unknown places"), el("dd", {}, reading.unknown_places.join(", ")));
  if ((reading.not_understood || []).length) dl.append(el("dt", {}, "not understood"), el("dd", {}, `“${reading.not_understood.join("”, “")}”`));
  return dl;
}

function understoodNode(interp, rel) {
  const box = el("div", {});
  if (!interp) { box.append(el("div", { class: "muted" }, "no interpretation")); return box; }
  box.append(readingNode(interp.reading));
  if (!interp.probabilities) return box;  // the building model reads fields only
  box.append(el("div", {}, "intent ", el("b", {}, interp.intent.replace(/_/g, " "))));
  const probs = Object.entries(interp.probabilities).sort((a, b) => b[1] - a[1]);
  for (const [name, p] of probs) {
    const fill = el("div", { class: "fill" });
    fill.style.width = `${Math.round(100 * p)}%`;
    box.append(el("div", { class: "bar" + (name === interp.intent ? " top" : "") },
      el("span", { class: "name" }, name.replace(/_/g, " ")), el("span", { class: "track" }, fill),
      el("span", { class: "val" }, fmt(p))));
  }
  if (interp.nearest) box.append(el("div", { class: "quote" }, `nearest training sentence: “${interp.nearest}” (${interp.nearest_intent.replace(/_/g, " ")}, similarity ${fmt(interp.similarity)})`));
  box.append(relevanceNode(rel || interp.relevance));
  return box;
}

function metricsNode(r) {
  const m = r.metrics, t = r.timings;
  const dl = el("dl", { class: "kv" });
  const rows = [
    ["path", r.success ? "found" : "none"], ["message", r.message],
    ["length", m.length_m === null ? "–" : `${fmt(m.length_m)} m (${fmt(m.length_px, 1)} px)`],
    ["cost", fmt(m.cost, 3)], ["roadmap", `${m.nodes} nodes, ${m.edges} edges${r.roadmap.thinned ? " (drawn: subset)" : ""}`],
    ["roadmap cache", r.cached ? "hit" : "built now"],
    ["predict", `${fmt(t.predict_ms, 1)} ms`], ["build", `${fmt(t.build_ms, 1)} ms`], ["query", `${fmt(t.query_ms, 1)} ms`],
  ];
  const p = r.places;
  if (p) {
    const list = (xs) => (xs && xs.length ? xs.join(", ") : "–");
    if (p.avoid && p.avoid.length) rows.push(["kept out of", `${list(p.avoided)}${p.mode ? ` (${p.mode})` : ""}`]);
    if (p.via && p.via.length) rows.push(["went through", list(p.visited)]);
  }
  for (const c of r.constraints || []) {
    const said = c.kind === "zone" ? `${c.place || "whole route"}: ${c.speed != null ? `${c.speed} % speed` : c.pace}`
      : `${c.kind} ${c.asked_m} m${c.place ? ` from ${c.place}` : ""}`;
    const kept = c.kind === "clearance" ? ` (kept ${c.kept_m ?? "–"} m, ${c.how})`
      : c.kind === "margin" ? ` (closest ${c.closest_m ?? "–"} m)` : "";
    rows.push([c.kind, `${said}${kept}: ${c.honoured ? "honoured" : "not honoured"}`]);
  }
  if (r.notes && r.notes.length) rows.push(["notes", r.notes.join(" ")]);
  for (const [k, v] of rows) dl.append(el("dt", {}, k), el("dd", {}, v));
  return dl;
}

function downloadsNode(r) {
  const d = r.downloads, box = el("div", { class: "links" });
  const items = [["path_yaml", "path (nav_msgs YAML)"], ["path_json", "path (nav_msgs JSON)"],
    ["nav2_mask_zip", "Nav2 cost mask (YAML + PGM, zip)"], ["speed_mask_zip", "Nav2 speed mask (YAML + PGM, zip)"],
    ["cost_png", "cost map overlay (PNG)"]];
  for (const [key, label] of items) {
    if (d[key]) box.append(el("a", { href: d[key], download: "" }, label));
  }
  if (!box.childNodes.length) box.append(el("div", { class: "muted" }, "nothing to download"));
  return box;
}

function renderResults(data) {
  if (data.results.length === 1) {
    const r = data.results[0];
    $("single-results").hidden = false;
    $("compare-results").hidden = true;
    $("understood").replaceChildren(el("h3", {}, "Understood as"), understoodNode(r.interpretation, r.relevance));
    $("metrics").replaceChildren(el("h3", {}, "Result"), metricsNode(r));
    $("downloads").replaceChildren(el("h3", {}, "Downloads"), downloadsNode(r));
    return;
  }
  $("single-results").hidden = true;
  const grid = $("compare-results");
  grid.hidden = false;
  grid.replaceChildren();
  for (const r of data.results) {
    const canvas = el("canvas", { "data-result": r.id });
    sizeCanvas(canvas, 420, 420);
    const panel = el("article", { class: "panel" }, canvas, el("div", { class: "caption" }, `“${r.instruction}”`),
      understoodNode(r.interpretation, r.relevance), metricsNode(r), downloadsNode(r));
    grid.append(panel);
  }
}

// ------------------------------------------------------------------ start-up
async function init() {
  $("map-canvas").addEventListener("click", onCanvasClick);
  $("map-select").addEventListener("change", (e) => selectMap(e.target.value).catch((err) => {
    status(`cannot load the map: ${err.message}`, "error");
    setState("error");
  }));
  $("model-select").addEventListener("change", renderExamples);
  $("upload-form").addEventListener("submit", uploadMap);
  $("plan-btn").addEventListener("click", () => plan(false));
  $("force-btn").addEventListener("click", () => plan(true));
  $("compare-mode").addEventListener("change", (e) => {
    $("instruction-label").textContent = e.target.checked ? "Instructions (one per line)" : "Instruction";
    $("instruction").rows = e.target.checked ? 5 : 3;
  });
  for (const id of ["show-cost", "show-roadmap", "show-path", "show-regions"]) $(id).addEventListener("change", redraw);
  $("regions-select").addEventListener("change", (e) => selectRegions(e.target.value));
  $("regions-upload").addEventListener("submit", uploadRegions);
  try {
    const health = await api("/api/health");
    $("server-info").textContent = `igprm ${health.version} · upload ≤ ${(health.limits.max_upload_bytes / 1048576).toFixed(0)} MiB · map ≤ ${health.limits.max_map_pixels.toLocaleString()} px · timeout ${health.limits.timeout_s} s`;
    await loadModels();
    await loadMaps();
  } catch (err) {
    status(`cannot reach the server: ${err.message}`, "error");
    setState("error");
  }
}

init();
