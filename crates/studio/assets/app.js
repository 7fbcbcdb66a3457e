// semskill studio: the teach page. Every control sends one action to the server, in order (a
// queue: key repeats never overlap); the page polls /api/state for what it shows.
"use strict";

const studio = {
  cell: null,
  state: null,
  queue: Promise.resolve(),
  pending: 0,
  busy() { return this.pending > 0; },
};
window.studio = studio;

const $ = (id) => document.getElementById(id);
const view = new CellView($("view"));
studio.view = view;

// A drawing of the live network (nodes and labelled edges, drawn by the server as `semskill graph
// --svg` draws it), fetched again on refresh(): one fetch at a time, and one more when asked
// during it. Each drawing inlined in the page asks for ids of its own (`id_prefix`): url(#…)
// finds the first element of an id in the page, so a shared marker id would point one
// drawing's arrowheads at the other's (hidden) marker.
function liveDrawing(idPrefix, show) {
  const drawing = { busy: false, stale: false, svg: "", fetched: 0 };
  drawing.refresh = async () => {
    drawing.stale = true;
    if (drawing.busy) return;
    drawing.busy = true;
    try {
      while (drawing.stale) {
        drawing.stale = false;
        const response = await fetch(`/api/graph.svg?id_prefix=${idPrefix}`, { cache: "no-store" });
        if (!response.ok) break;
        drawing.svg = await response.text();
        drawing.fetched += 1;
        show(drawing.svg);
      }
    } catch (e) {
      showError(`the studio server does not answer (${e})`);
    } finally {
      drawing.busy = false;
    }
  };
  return drawing;
}

// The teach page's live graph, fetched again whenever the live triplets change. The network
// page's *live* view follows it with a drawing of its own (studio.afterRender).
const liveGraph = liveDrawing("live-", (svg) => {
  $("live-graph").innerHTML = svg;
  if (studio.afterRender) studio.afterRender();
});
studio.liveGraph = liveGraph;
const refreshLiveGraph = () => liveGraph.refresh();

function showError(message) {
  const box = $("error");
  box.textContent = message || "";
  box.hidden = !message;
}

function status(message) { $("status").textContent = message || ""; }

async function getJson(url) {
  const response = await fetch(url, { cache: "no-store" });
  return response.json();
}

function send(action, body) {
  studio.pending += 1;
  studio.queue = studio.queue.then(async () => {
    try {
      const response = await fetch(`/api/teach/${action}`, {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify(body || {}),
      });
      const reply = await response.json();
      if (reply.teach !== undefined) render(reply);
      showError(reply.error);
      if (reply.message) status(reply.message);
    } catch (e) {
      showError(`the studio server does not answer (${e})`);
    } finally {
      studio.pending -= 1;
    }
  });
  return studio.queue;
}

function jog(axis) {
  const mm = Number($("step-mm").value) / 1000, rad = (Number($("step-deg").value) * Math.PI) / 180;
  const d = { "x+": { dx: mm }, "x-": { dx: -mm }, "y+": { dy: mm }, "y-": { dy: -mm }, "z+": { dz: mm }, "z-": { dz: -mm }, "yaw+": { dyaw: rad }, "yaw-": { dyaw: -rad } }[axis];
  return send("jog", d);
}

function startStop() { return send(studio.state && studio.state.teach && studio.state.teach.in_skill ? "stop" : "start"); }

const KEYS = {
  ArrowUp: () => jog("x+"), ArrowDown: () => jog("x-"), ArrowLeft: () => jog("y+"), ArrowRight: () => jog("y-"),
  PageUp: () => jog("z+"), PageDown: () => jog("z-"), q: () => jog("yaw+"), e: () => jog("yaw-"),
  s: startStop, g: () => send("gripper"), w: () => send("waypoint"), p: () => send("park"), h: () => send("home"), u: () => send("undo"),
};

document.addEventListener("keydown", (event) => {
  if (event.target instanceof HTMLSelectElement || event.target instanceof HTMLInputElement) return;
  const act = KEYS[event.key];
  if (act) { event.preventDefault(); act(); }
});

for (const button of document.querySelectorAll("[data-jog]")) {
  button.addEventListener("click", () => jog(button.dataset.jog));
}
$("park").addEventListener("click", () => send("park"));
$("home").addEventListener("click", () => send("home"));
$("startstop").addEventListener("click", startStop);
$("gripper").addEventListener("click", () => send("gripper"));
$("waypoint").addEventListener("click", () => send("waypoint"));
$("undo").addEventListener("click", () => send("undo"));
$("reset").addEventListener("click", () => send("reset", { object: $("reset-object").value }));
$("show-frames").addEventListener("change", (e) => { view.showFrames = e.target.checked; view.requestDraw(); });
$("show-reach").addEventListener("change", (e) => { view.showReach = e.target.checked; view.requestDraw(); });

function element(tag, attrs, children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) node.setAttribute(k, v);
  for (const c of children || []) node.append(c);
  return node;
}

function list(title, items, cls) {
  return [element("dt", {}, [title]), element("dd", { class: cls }, [items.length ? items.join(" ") : "—"])];
}

function renderSkills(learned) {
  const box = $("skills");
  box.replaceChildren();
  if (!learned) return;
  for (const s of learned.skills) {
    const del = element("button", { class: "delete", "data-skill": s.name }, ["delete"]);
    del.addEventListener("click", () => send("delete", { name: s.name }));
    const frame = s.frame_parameter ? `?${s.frame_parameter} at ${s.frame_at}` : "world";
    box.append(element("div", { class: "skill", id: `skill-${s.name}`, "data-kind": s.kind }, [
      element("h3", {}, [`${s.name} `, element("small", {}, [`(${s.kind}, lines ${s.first_line}-${s.last_line})`]), " ", del]),
      element("dl", {}, [
        ...list("add", s.add, "add"),
        ...list("delete", s.delete, "del"),
        ...list("Π⁺ added", s.added, "pi-plus"),
        ...list("Π⁻ deleted", s.deleted, "pi-minus"),
        ...list("Π⁼ invariant", s.invariant, "pi-eq"),
        ...list("nodes of interest", s.nodes_of_interest, "noi"),
        element("dt", {}, ["frame"]), element("dd", { class: "frame" }, [`${frame} (decision-tree branch: ${s.branch})`]),
      ]),
      element("pre", { class: "pddl" }, [s.action]),
      element("pre", { class: "code", "data-target": learned.target }, [s.code]),
    ]));
  }
  for (const p of learned.pruned) box.append(element("p", { class: "pruned" }, [`pruned: ${p}`]));
  for (const w of learned.warnings) box.append(element("p", { class: "warning" }, [w]));
}

// The DOM is touched only where the text changed (a poll that changes nothing costs no layout).
function setText(node, text) { if (node.textContent !== text) node.textContent = text; }

let lastSkills = "", lastTriplets = "";
function render(reply) {
  studio.state = reply;
  const t = reply.teach;
  if (t) {
    view.state = t;
    const yaw = (t.gripper_yaw_rad * 180) / Math.PI;
    setText($("readout"), `gripper ${t.gripper_p.map((v) => (v * 1000).toFixed(1)).join(", ")} mm, yaw ${yaw.toFixed(1)}°, ${t.gripper_closed ? "closed" : "open"}${t.held ? " on " + t.held : ""} · t ${t.time_s.toFixed(2)} s · ${reply.recording} line ${t.lines}`);
    const button = $("startstop");
    setText(button, t.in_skill ? "stop" : "start");
    button.classList.toggle("recording", t.in_skill);
    const triplets = t.triplets.join("\n");
    if (triplets !== lastTriplets) {
      lastTriplets = triplets;
      $("triplets").replaceChildren(...t.triplets.map((x) => element("li", {}, [x])));
      refreshLiveGraph();
    }
    const select = $("reset-object");
    if (select.options.length !== t.objects.length) {
      select.replaceChildren(...t.objects.map((o) => element("option", {}, [o.id])));
    }
  }
  const skills = JSON.stringify(reply.learned);
  if (skills !== lastSkills) { lastSkills = skills; renderSkills(reply.learned); }
  view.requestDraw();
  if (studio.afterRender) studio.afterRender();
}

async function poll() {
  try {
    if (!studio.busy()) {
      const reply = await getJson("/api/state");
      render(reply);
      if (reply.error) showError(reply.error);
    }
  } catch (e) {
    showError(`the studio server does not answer (${e})`);
  }
  setTimeout(poll, 250);
}

(async () => {
  const cell = await getJson("/api/cell");
  studio.cell = cell.cell;
  view.cell = cell.cell;
  await poll();
  $("view").focus();
  benchRender();
})();

// `?bench=render&seconds=S` (semskill bench studio), while the page polls as usual: first the
// browser's own ceiling (animation frames a second with nothing drawn), then S seconds in which
// every animation frame moves the gripper (a state change, as teaching makes) and completes a
// redraw of the cell view, counted; then draw() timed alone, with and without the cached
// layers. The figures are posted to the server (which accepts them only when the bench
// started it).
function benchRender() {
  const params = new URLSearchParams(location.search);
  if (params.get("bench") !== "render") return;
  const seconds = Number(params.get("seconds")) || 5;
  const rate = (ms, onFrame) => new Promise((resolve) => {
    let frames = 0, first = null;
    const tick = (now) => {
      if (first === null) first = now;
      else { onFrame(now); frames += 1; }
      if (now - first < ms) { requestAnimationFrame(tick); return; }
      resolve({ frames, seconds: (now - first) / 1000 });
    };
    requestAnimationFrame(tick);
  });
  const moved = (now) => {
    const st = view.state;
    if (!st || !st.gripper_p) return;
    const p = st.gripper_p.slice();
    p[2] = 0.3 + 0.05 * Math.sin(now / 300);
    view.state = { ...st, gripper_p: p };
  };
  const timeDraws = (n) => {
    const t0 = performance.now();
    for (let i = 0; i < n; i++) view.draw();
    return (performance.now() - t0) / n;
  };
  (async () => {
    const ceiling = await rate(1000, () => {});
    let drawMs = 0;
    const redraws = await rate(seconds * 1000, (now) => {
      moved(now);
      const t0 = performance.now();
      view.draw();
      drawMs += performance.now() - t0;
    });
    view.cacheLayers = false;
    const uncached = timeDraws(50);
    view.cacheLayers = true;
    const cached = timeDraws(50);
    fetch("/api/bench/render", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify({
        frames: redraws.frames, seconds: redraws.seconds, fps: redraws.frames / redraws.seconds,
        ceiling_fps: ceiling.frames / ceiling.seconds,
        draw_ms: drawMs / Math.max(1, redraws.frames), draw_cached_ms: cached, draw_uncached_ms: uncached,
        width: view.canvas.width, height: view.canvas.height,
      }),
    });
  })();
}
