// pomnet view, the page: a Foxglove WebSocket client (foxglove.websocket.v1)
// of the server that serves it. It subscribes, per room, to the occupancy
// grid (foxglove.Grid), the detections and tracks (foxglove.SceneUpdate), the
// cameras' states (json) and silhouettes (foxglove.RawImage), and to
// pomnet/status (json); decodes the protobuf messages with the small reader
// below (field numbers of the Foxglove schemas) and draws the floor plan from
// /rooms.json.
//
// Its state is window.pomnetView (tests read it), and the DOM lists the people
// shown: li.person[data-room][data-x][data-y][data-tag] per detection,
// li.track[data-id] per track, tr[data-camera][data-state] per camera.
"use strict";

const TRAIL_LENGTH = 50; // positions kept per track / tag (2 s at 25 sets/s)

const view = (window.pomnetView = {
  connected: false,
  serverName: "",
  channels: 0,
  subscribed: 0,
  messages: 0,
  rooms: {},
  nodes: {},
  errors: [],
});

// ---- protobuf wire format (proto3): fields by number --------------------
function pbFields(bytes) {
  const fields = new Map();
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let i = 0;
  const varint = () => {
    let v = 0, mul = 1, b;
    do {
      b = bytes[i++];
      v += (b & 0x7f) * mul;
      mul *= 128;
    } while (b & 0x80);
    return v;
  };
  while (i < bytes.length) {
    const key = varint();
    const no = Math.floor(key / 8), wt = key & 7;
    let val;
    if (wt === 0) val = varint();
    else if (wt === 1) { val = dv.getFloat64(i, true); i += 8; }
    else if (wt === 2) { const n = varint(); val = bytes.subarray(i, i + n); i += n; }
    else if (wt === 5) { val = dv.getUint32(i, true); i += 4; }
    else throw new Error("protobuf wire type " + wt);
    if (!fields.has(no)) fields.set(no, []);
    fields.get(no).push(val);
  }
  return fields;
}
const pbOne = (f, no, dflt) => (f.has(no) ? f.get(no)[0] : dflt);
const pbMsg = (f, no) => pbFields(pbOne(f, no, new Uint8Array(0)));
const pbStr = (f, no) => new TextDecoder().decode(pbOne(f, no, new Uint8Array(0)));
const pbAll = (f, no) => f.get(no) || [];

function vec(f) { return { x: pbOne(f, 1, 0), y: pbOne(f, 2, 0), z: pbOne(f, 3, 0) }; }
function timeNs(f) { return BigInt(pbOne(f, 1, 0)) * 1000000000n + BigInt(pbOne(f, 2, 0)); }

// foxglove.Grid: pose 3 (position 1), column_count 4, cell_size 5, row_stride 6, cell_stride 7, data 9
function decodeGrid(bytes) {
  const f = pbFields(bytes);
  const pos = vec(pbMsg(pbMsg(f, 3), 1));
  const cell = vec(pbMsg(f, 5));
  const cols = pbOne(f, 4, 0), rowStride = pbOne(f, 6, 0), cellStride = pbOne(f, 7, 4);
  const data = pbOne(f, 9, new Uint8Array(0));
  const rows = rowStride ? Math.floor(data.length / rowStride) : 0;
  const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
  const p = new Float32Array(cols * rows);
  let max = 0;
  for (let r = 0; r < rows; r++)
    for (let c = 0; c < cols; c++) {
      const v = dv.getFloat32(r * rowStride + c * cellStride, true);
      p[r * cols + c] = v;
      if (v > max) max = v;
    }
  return { x0: pos.x, y0: pos.y, cellX: cell.x, cellY: cell.y, cols, rows, p, max,
           timeNs: timeNs(pbMsg(f, 1)) };
}

// foxglove.SceneUpdate: entities 2: timestamp 1, id 3, metadata 6 (key 1, value 2), cylinders 10 (pose 1)
function decodeScene(bytes) {
  const f = pbFields(bytes);
  let t = null;
  const entities = pbAll(f, 2).map((b) => {
    const e = pbFields(b);
    const meta = {};
    for (const kv of pbAll(e, 6)) { const k = pbFields(kv); meta[pbStr(k, 1)] = pbStr(k, 2); }
    const cyl = pbAll(e, 10).map((c) => vec(pbMsg(pbMsg(pbFields(c), 1), 1)));
    t = timeNs(pbMsg(e, 1));
    return { id: pbStr(e, 3), meta, x: cyl.length ? cyl[0].x : NaN, y: cyl.length ? cyl[0].y : NaN };
  });
  return { entities, timeNs: t };
}

// foxglove.RawImage: timestamp 1, width 2, height 3, encoding 4, step 5, data 6
function decodeImage(bytes) {
  const f = pbFields(bytes);
  return { timeNs: timeNs(pbMsg(f, 1)), width: pbOne(f, 2, 0), height: pbOne(f, 3, 0), encoding: pbStr(f, 4),
           step: pbOne(f, 5, 0), data: pbOne(f, 6, new Uint8Array(0)) };
}

// ---- the rooms ------------------------------------------------------------
function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function setupRoom(r) {
  const node = document.getElementById("room-template").content.firstElementChild.cloneNode(true);
  node.id = "room-" + r.id;
  node.dataset.room = r.id;
  node.querySelector(".room-title").textContent = r.name ? `${r.id} — ${r.name}` : r.id;
  document.getElementById("rooms").appendChild(node);
  const state = {
    id: r.id, plan: r, section: node, grid: null, detections: [], detectionsTimeNs: null, tracks: [],
    tracksTimeNs: null, trails: {}, cameras: [], images: {}, sets: 0, dirty: true,
  };
  const sil = node.querySelector(".silhouettes");
  for (const c of r.cameras) {
    const fig = el("figure");
    const canvas = el("canvas", { "data-camera": c.id, width: c.view_width, height: c.view_height });
    fig.appendChild(canvas);
    fig.appendChild(el("figcaption", {}, c.id));
    sil.appendChild(fig);
  }
  view.rooms[r.id] = state;
}

function addTrail(room, key, x, y) {
  const t = room.trails[key] || (room.trails[key] = []);
  t.push([x, y]);
  if (t.length > TRAIL_LENGTH) t.shift();
}

function onDetections(room, scene) {
  room.detections = scene.entities.map((e) => ({
    x: e.x, y: e.y, tag: e.meta.tag || "", probability: Number(e.meta.probability || 0) }));
  room.detectionsTimeNs = scene.timeNs;
  room.sets++;
  for (const d of room.detections) if (d.tag) addTrail(room, "tag:" + d.tag, d.x, d.y);
  const ul = room.section.querySelector(".people");
  ul.replaceChildren(...room.detections.map((d) => el("li", {
    class: "person", "data-room": room.id, "data-x": d.x.toFixed(3), "data-y": d.y.toFixed(3), "data-tag": d.tag,
  }, `${d.tag ? "tag " + d.tag : "no tag"}  (${d.x.toFixed(2)}, ${d.y.toFixed(2)})  p=${d.probability.toFixed(2)}`)));
  room.dirty = true;
}

function onTracks(room, scene) {
  const seen = new Set();
  room.tracks = scene.entities.map((e) => ({
    id: e.meta.track, x: e.x, y: e.y, tag: e.meta.tag || "", person: e.meta.person || "", state: Number(e.meta.state) }));
  room.tracksTimeNs = scene.timeNs;
  for (const t of room.tracks) { addTrail(room, "track:" + t.id, t.x, t.y); seen.add("track:" + t.id); }
  for (const k of Object.keys(room.trails)) if (k.startsWith("track:") && !seen.has(k)) delete room.trails[k];
  const names = ["tentative", "confirmed", "lost"];
  const ul = room.section.querySelector(".tracks");
  ul.replaceChildren(...room.tracks.map((t) => el("li", {
    class: "track", "data-id": t.id, "data-x": t.x.toFixed(3), "data-y": t.y.toFixed(3), "data-tag": t.tag,
  }, `#${t.id} ${t.tag ? "tag " + t.tag : ""}${t.person ? " (" + t.person + ")" : ""}  (${t.x.toFixed(2)}, ${t.y.toFixed(2)}) ${names[t.state] || ""}`)));
  room.dirty = true;
}

function onCameras(room, msg) {
  room.cameras = msg.cameras;
  const tbody = room.section.querySelector(".cameras tbody");
  tbody.replaceChildren(...msg.cameras.map((c) => {
    const tr = el("tr", { "data-camera": c.id, "data-state": c.state });
    tr.appendChild(el("td", {}, c.id));
    tr.appendChild(el("td", { class: c.state === "ok" ? "ok" : "bad" }, c.state));
    tr.appendChild(el("td", {}, `${c.rate_hz.toFixed(0)} / ${c.fps_expected}`));
    tr.appendChild(el("td", {}, String(c.last_frame)));
    tr.appendChild(el("td", {}, c.age_s === null ? "never" : c.age_s.toFixed(1)));
    return tr;
  }));
}

function onImage(room, camera, img) {
  const canvas = room.section.querySelector(`canvas[data-camera="${CSS.escape(camera)}"]`);
  room.images[camera] = { width: img.width, height: img.height, timeNs: String(img.timeNs) };
  if (!canvas || img.encoding !== "mono8") return;
  if (canvas.width !== img.width) canvas.width = img.width;
  if (canvas.height !== img.height) canvas.height = img.height;
  const ctx = canvas.getContext("2d");
  const out = ctx.createImageData(img.width, img.height);
  for (let y = 0; y < img.height; y++)
    for (let x = 0; x < img.width; x++) {
      const v = img.data[y * img.step + x], o = (y * img.width + x) * 4;
      out.data[o] = v; out.data[o + 1] = v; out.data[o + 2] = v; out.data[o + 3] = 255;
    }
  ctx.putImageData(out, 0, 0);
}

function onStatus(msg) {
  view.nodes[msg.node] = Object.assign(msg, { receivedAt: Date.now() });
  renderNodes();
}

function renderNodes() {
  const tbody = document.querySelector("#nodes tbody");
  const rows = Object.values(view.nodes).sort((a, b) => a.node.localeCompare(b.node)).map((n) => {
    const drops = Object.entries(n.counters).filter(([k]) => k.includes("drop")).reduce((s, [, v]) => s + v, 0);
    const tr = el("tr", { "data-node": n.node, "data-state": n.state });
    const age = (Date.now() - n.receivedAt) / 1000;
    for (const v of [n.node, n.kind, n.room, n.state, n.rate_hz.toFixed(1), n.queue_depth, drops, age.toFixed(1),
                     n.errors.length ? n.errors[n.errors.length - 1] : ""])
      tr.appendChild(el("td", {}, String(v)));
    tr.children[3].className = n.state === "running" ? "ok" : "bad";
    return tr;
  });
  tbody.replaceChildren(...rows);
}

// ---- drawing ----------------------------------------------------------------
function draw(room) {
  const canvas = room.section.querySelector(".plan");
  const ctx = canvas.getContext("2d");
  const g = room.plan.grid;
  const margin = 30;
  // The grid and the cameras (often just outside it) fit the canvas.
  let x0 = g.origin_x, y0 = g.origin_y, x1 = g.origin_x + g.size_x, y1 = g.origin_y + g.size_y;
  for (const c of room.plan.cameras)
    if (c.x !== undefined) { x0 = Math.min(x0, c.x); y0 = Math.min(y0, c.y); x1 = Math.max(x1, c.x); y1 = Math.max(y1, c.y); }
  const scale = Math.min((canvas.width - 2 * margin) / (x1 - x0), (canvas.height - 2 * margin) / (y1 - y0));
  // room metres -> canvas pixels, y up
  const px = (x) => margin + (x - x0) * scale;
  const py = (y) => canvas.height - margin - (y - y0) * scale;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = "#1a1e24";
  ctx.fillRect(px(g.origin_x), py(g.origin_y + g.size_y), g.size_x * scale, g.size_y * scale);

  if (room.grid) {
    const m = room.grid;
    for (let r = 0; r < m.rows; r++)
      for (let c = 0; c < m.cols; c++) {
        const v = m.p[r * m.cols + c];
        if (v < 0.02) continue;
        ctx.fillStyle = `rgba(255, ${Math.round(200 * (1 - v))}, 40, ${Math.min(1, 0.15 + v)})`;
        const x = m.x0 + c * m.cellX, y = m.y0 + r * m.cellY;
        ctx.fillRect(px(x), py(y + m.cellY), m.cellX * scale + 0.5, m.cellY * scale + 0.5);
      }
  }
  ctx.strokeStyle = "#556070";
  ctx.lineWidth = 1;
  ctx.strokeRect(px(g.origin_x), py(g.origin_y + g.size_y), g.size_x * scale, g.size_y * scale);
  for (const reg of room.plan.regions) {
    ctx.beginPath();
    for (let i = 0; i + 1 < reg.polygon.length; i += 2) ctx.lineTo(px(reg.polygon[i]), py(reg.polygon[i + 1]));
    ctx.closePath();
    ctx.fillStyle = reg.kind === "NOT_WALKABLE" ? "rgba(120,120,120,0.45)" : "rgba(90,90,160,0.25)";
    ctx.fill();
  }
  ctx.font = "12px sans-serif";
  for (const c of room.plan.cameras) {
    if (c.x === undefined) continue;
    const state = room.cameras.find((s) => s.id === c.id);
    ctx.fillStyle = state && state.state === "ok" ? "#6fdc8c" : "#ff6b6b";
    const a = Math.atan2(c.dir_y, c.dir_x);
    ctx.save();
    ctx.translate(px(c.x), py(c.y));
    ctx.rotate(-a);
    ctx.beginPath();
    ctx.moveTo(10, 0); ctx.lineTo(-6, -7); ctx.lineTo(-6, 7); ctx.closePath();
    ctx.fill();
    ctx.restore();
    ctx.fillText(c.id, px(c.x) + 8, py(c.y) - 8);
  }
  // trails
  for (const [key, pts] of Object.entries(room.trails)) {
    if (pts.length < 2) continue;
    ctx.strokeStyle = key.startsWith("track:") ? "rgba(77,141,255,0.7)" : "rgba(62,207,90,0.6)";
    ctx.lineWidth = 2;
    ctx.beginPath();
    pts.forEach(([x, y], i) => (i ? ctx.lineTo(px(x), py(y)) : ctx.moveTo(px(x), py(y))));
    ctx.stroke();
  }
  const radius = 0.25 * scale;
  for (const t of room.tracks) {
    ctx.strokeStyle = t.state === 1 ? "#4d8dff" : t.state === 2 ? "#a05050" : "#808890";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.arc(px(t.x), py(t.y), radius + 4, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.fillStyle = "#9cc0ff";
    ctx.fillText(`#${t.id}${t.tag ? " " + t.tag : ""}`, px(t.x) + radius + 6, py(t.y) + radius + 10);
  }
  for (const d of room.detections) {
    ctx.fillStyle = d.tag ? "rgba(62,207,90,0.85)" : "rgba(240,160,40,0.85)";
    ctx.beginPath();
    ctx.arc(px(d.x), py(d.y), radius, 0, 2 * Math.PI);
    ctx.fill();
    ctx.fillStyle = "#ffffff";
    ctx.fillText(d.tag ? d.tag : "p=" + d.probability.toFixed(2), px(d.x) + radius + 4, py(d.y) - radius);
  }
  const info = room.section.querySelector(".set-info");
  info.textContent = room.detectionsTimeNs === null ? "no frame set yet"
    : `set ${new Date(Number(room.detectionsTimeNs / 1000000n)).toISOString()} · ${room.detections.length} people · ${room.sets} sets shown`;
}

function frame() {
  for (const room of Object.values(view.rooms)) if (room.dirty) { room.dirty = false; draw(room); }
  requestAnimationFrame(frame);
}

// ---- the connection -----------------------------------------------------
const subscriptions = new Map(); // subscription id -> handler(payload bytes)
let nextSubscription = 1;

function handlersFor(channels, ws) {
  const byTopic = new Map(channels.map((c) => [c.topic, c]));
  const subs = [];
  const want = (topic, handler) => {
    const c = byTopic.get(topic);
    if (!c) return;
    const id = nextSubscription++;
    subscriptions.set(id, handler);
    subs.push({ id, channelId: c.id });
  };
  for (const room of Object.values(view.rooms)) {
    const ch = room.plan.channels;
    want(ch.grid, (b) => { room.grid = decodeGrid(b); room.dirty = true; });
    want(ch.detections, (b) => onDetections(room, decodeScene(b)));
    want(ch.tracks, (b) => onTracks(room, decodeScene(b)));
    want(ch.cameras, (b) => onCameras(room, JSON.parse(new TextDecoder().decode(b))));
    for (const [camera, topic] of Object.entries(ch.images)) want(topic, (b) => onImage(room, camera, decodeImage(b)));
  }
  want("pomnet/status", (b) => onStatus(JSON.parse(new TextDecoder().decode(b))));
  view.subscribed = subs.length;
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
}

function connect() {
  const ws = new WebSocket(`ws://${location.host}/`, "foxglove.websocket.v1");
  ws.binaryType = "arraybuffer";
  const conn = document.getElementById("connection");
  ws.onopen = () => {
    view.connected = true;
    conn.textContent = "connected";
    conn.className = "state ok";
  };
  ws.onclose = () => {
    view.connected = false;
    conn.textContent = "disconnected, retrying…";
    conn.className = "state bad";
    subscriptions.clear();
    setTimeout(connect, 2000);
  };
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") {
      const msg = JSON.parse(ev.data);
      if (msg.op === "serverInfo") view.serverName = msg.name;
      else if (msg.op === "advertise") { view.channels += msg.channels.length; handlersFor(msg.channels, ws); }
      else if (msg.op === "status") view.errors.push(msg.message);
      return;
    }
    const bytes = new Uint8Array(ev.data);
    if (bytes[0] !== 1 || bytes.length < 13) return;
    const dv = new DataView(ev.data);
    const handler = subscriptions.get(dv.getUint32(1, true));
    view.messages++;
    if (!handler) return;
    try {
      handler(bytes.subarray(13));
    } catch (e) {
      view.errors.push(String(e));
    }
  };
}

async function main() {
  const rooms = await (await fetch("rooms.json")).json();
  for (const r of rooms) setupRoom(r);
  document.getElementById("summary").textContent = `${rooms.length} room(s)`;
  connect();
  setInterval(renderNodes, 1000);
  requestAnimationFrame(frame);
}

main().catch((e) => { view.errors.push(String(e)); });
