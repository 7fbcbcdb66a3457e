// semskill studio: the network page. For any recording of the workspace folder a timeline
// (every triplet as bars over time, the button events as lines); scrubbing moves the cell view
// and the network drawing to that frame. "live" shows the teach session's network now, and follows it.
"use strict";

const net = { timeline: null, index: 0, shown: -1, live: false, liveFor: -1, asked: 0 };
window.studioNetwork = net;
const netView = new CellView(document.getElementById("net-view"));
net.view = netView;

function page(name) {
  for (const p of ["teach", "network", "task", "study"]) {
    document.getElementById(p).hidden = p !== name;
    document.getElementById(`nav-${p}`).classList.toggle("current", p === name);
  }
  if (name === "network") loadRecordings();
  if (name === "task" && typeof loadTask === "function") loadTask();
  if (name === "study" && typeof loadStudy === "function") loadStudy();
}
const pageOf = () => ({ "#network": "network", "#task": "task", "#study": "study" })[location.hash] || "teach";
window.addEventListener("hashchange", () => page(pageOf()));

async function loadRecordings() {
  const files = (await getJson("/api/files")).files.filter((f) => f.path.endsWith(".jsonl"));
  const select = document.getElementById("net-recording");
  const chosen = select.value;
  select.replaceChildren(...files.map((f) => element("option", {}, [f.path])));
  if (chosen) select.value = chosen;
  if (!net.timeline && files.length) await loadTimeline(select.value);
}

async function loadTimeline(name) {
  const reply = await getJson(`/api/timeline?recording=${encodeURIComponent(name)}`);
  if (reply.error) { showError(reply.error); return; }
  showError("");
  net.timeline = reply;
  const scrub = document.getElementById("scrub");
  scrub.max = String(Math.max(0, reply.times.length - 1));
  scrub.value = "0";
  await scrubTo(0);
}

function drawTimeline() {
  const canvas = document.getElementById("timeline"), ctx = canvas.getContext("2d");
  const t = net.timeline;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!t || !t.times.length) return;
  const t0 = t.times[0], t1 = t.times[t.times.length - 1] || t0 + 1;
  const left = 260, width = canvas.width - left - 10;
  const x = (s) => left + ((s - t0) / Math.max(t1 - t0, 1e-9)) * width;
  // One row per triplet that held or stood in the hysteresis band (a candidate that never
  // became true has a band and no bar).
  const bandOf = new Map((t.bands || []).map((b) => [b.triplet, b]));
  const spansOf = new Map(t.bars.map((b) => [b.triplet, b.spans]));
  const rows = [...new Set([...spansOf.keys(), ...bandOf.keys()])].filter((k) => !k.startsWith("(is_a")).sort();
  const row = Math.max(6, Math.min(16, (canvas.height - 20) / Math.max(rows.length, 1)));
  ctx.font = `${Math.min(11, row - 1)}px monospace`;
  const hatch = (colour) => {
    const tile = document.createElement("canvas");
    tile.width = tile.height = 6;
    const c = tile.getContext("2d");
    c.strokeStyle = colour; c.lineWidth = 1.5;
    c.beginPath(); c.moveTo(0, 6); c.lineTo(6, 0); c.stroke();
    return ctx.createPattern(tile, "repeat");
  };
  const betweenFill = hatch("#7fa6d0"), dwellingFill = hatch("#d08a2a");
  rows.forEach((triplet, i) => {
    const y = 10 + i * row;
    ctx.fillStyle = "#333";
    ctx.fillText(triplet, 4, y + row - 3);
    ctx.fillStyle = "#4a7ab0";
    for (const [a, e] of spansOf.get(triplet) || []) ctx.fillRect(x(a), y + 1, Math.max(1, x(e) - x(a)), row - 2);
    const band = bandOf.get(triplet);
    if (!band) return;
    // The band over the bar: lighter hatching where the measures were between the thresholds,
    // orange hatching while a switch dwelt.
    for (const [spans, fill] of [[band.between, betweenFill], [band.dwelling, dwellingFill]]) {
      for (const [a, e] of spans) {
        ctx.fillStyle = "rgba(255,255,255,0.55)";
        ctx.fillRect(x(a), y + 1, Math.max(1, x(e) - x(a)), row - 2);
        ctx.fillStyle = fill;
        ctx.fillRect(x(a), y + 1, Math.max(1, x(e) - x(a)), row - 2);
      }
    }
  });
  const colours = { start: "#2a2", stop: "#c22", waypoint: "#888", gripper: "#d80" };
  for (const e of t.events) {
    ctx.strokeStyle = colours[e.event] || "#000";
    ctx.beginPath(); ctx.moveTo(x(e.t), 0); ctx.lineTo(x(e.t), canvas.height); ctx.stroke();
  }
  const now = t.times[net.index];
  ctx.strokeStyle = "#000"; ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(x(now), 0); ctx.lineTo(x(now), canvas.height); ctx.stroke();
  ctx.lineWidth = 1;
}

async function scrubTo(index) {
  net.live = false;
  // Replies may come back out of order while scrubbing: only the last asked is drawn.
  const asked = ++net.asked;
  const name = document.getElementById("net-recording").value;
  const reply = await getJson(`/api/frame?recording=${encodeURIComponent(name)}&index=${index}`);
  if (asked !== net.asked) return;
  if (reply.error) { showError(reply.error); return; }
  net.index = index;
  net.shown = index;
  netView.cell = studio.cell;
  netView.state = reply.teach;
  netView.draw();
  document.getElementById("net-graph").innerHTML = reply.svg;
  document.getElementById("net-readout").textContent = `frame ${index} · t ${reply.t.toFixed(2)} s${reply.event ? " · " + reply.event : ""}`;
  drawTimeline();
}

document.getElementById("net-recording").addEventListener("change", (e) => loadTimeline(e.target.value));
document.getElementById("scrub").addEventListener("input", (e) => scrubTo(Number(e.target.value)));
document.getElementById("timeline").addEventListener("click", (e) => {
  const t = net.timeline;
  if (!t || !t.times.length) return;
  const canvas = e.target, rect = canvas.getBoundingClientRect();
  const left = 260, width = canvas.width - left - 10;
  const s = t.times[0] + (((e.clientX - rect.left) * canvas.width) / rect.width - left) / width * (t.times[t.times.length - 1] - t.times[0]);
  let index = t.times.findIndex((v) => v >= s);
  if (index < 0) index = t.times.length - 1;
  document.getElementById("scrub").value = String(index);
  scrubTo(index);
});
// *live*: the teach session's network now, followed as it changes (teaching in another tab,
// or by a script): the teach page's state, and a drawing of the live network of this page's
// own (its ids apart from the teach page's), fetched again whenever the teach page's was.
const netLive = liveDrawing("net-live-", (svg) => {
  if (net.live) document.getElementById("net-graph").innerHTML = svg;
});
function showLive() {
  if (!net.live) return;
  if (net.liveFor !== studio.liveGraph.fetched) {
    net.liveFor = studio.liveGraph.fetched;
    netLive.refresh();
  }
  netView.cell = studio.cell;
  netView.state = studio.state && studio.state.teach;
  netView.requestDraw();
}
studio.afterRender = showLive;
document.getElementById("net-live").addEventListener("click", () => {
  // A scrub's reply still on its way is dropped when it comes (scrubTo draws only the last
  // asked): it would draw its frame over the live view.
  net.asked += 1;
  net.live = true;
  net.liveFor = -1;
  // The triplets the page has not seen change since the last fetch: fetched again.
  refreshLiveGraph();
  showLive();
  document.getElementById("net-readout").textContent = "live";
});
if (pageOf() !== "teach") page(pageOf());
