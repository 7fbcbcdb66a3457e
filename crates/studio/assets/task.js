// semskill studio: the task page. An initial and a goal arrangement (each object on a spot or on
// another object), chosen in the tables, from a scene of the folder, from the teach cell as it is
// now, or by dragging cubes in the view onto spots and onto each other; planned by the server
// against the learned library, then run in the simulated cell: every step shown green (its
// effects observed) or red (the first that were not), and the view left showing the cell as the
// run left it (the goal a click away). The program downloads as `semskill program` writes it.
"use strict";

// `after`: where the last run left the cell's objects (a replay frame: the simulator's end state);
// `showAfter`: the view shows it instead of the edited arrangement.
const task = { objects: [], spots: [], cell: null, arr: { init: {}, goal: {} }, editing: "goal", ran: null, made: null, dragged: null, over: null, busy: false, replaying: false, after: null, showAfter: false };
window.studioTask = task;
const taskView = new CellView(document.getElementById("task-view"));
taskView.showReach = false;
task.view = taskView;

// The view back on the edited arrangement: the radio of the one edited checked again.
function showEdited() {
  task.showAfter = false;
  document.getElementById(`edit-${task.editing}`).checked = true;
}

// The view on the cell as the last run left it (`frame`: a replay frame, the simulator's end
// state or else the run's last camera frame).
function showAfterRun(frame) {
  task.after = frame;
  const radio = document.getElementById("edit-after");
  radio.disabled = !frame;
  task.showAfter = !!frame;
  if (frame) radio.checked = true; else showEdited();
  drawTaskView();
}

function arrangementRows(which) {
  return task.objects.filter((o) => task.arr[which][o]).map((object) => ({ object, on: task.arr[which][object] }));
}

function setArrangement(which, placements) {
  task.arr[which] = {};
  for (const p of placements) task.arr[which][p.object] = p.on;
  syncTables();
}

function syncTables() {
  // An arrangement changed: the view shows it, not the last run's end.
  showEdited();
  for (const which of ["init", "goal"]) {
    for (const object of task.objects) {
      const select = document.getElementById(`${which}-${object}`);
      if (select) select.value = task.arr[which][object] || "";
    }
  }
  drawTaskView();
}

function editor(which) {
  const table = document.getElementById(`${which}-table`);
  table.replaceChildren(...task.objects.map((object) => {
    const options = ["", ...task.spots, ...task.objects.filter((o) => o !== object)];
    const select = element("select", { id: `${which}-${object}` }, options.map((o) => element("option", { value: o }, [o || "—"])));
    select.addEventListener("change", () => { task.arr[which][object] = select.value; showEdited(); drawTaskView(); });
    return element("tr", {}, [element("td", {}, [object]), element("td", {}, ["on"]), element("td", {}, [select])]);
  }));
}

const sizeOf = (id) => {
  const o = task.cell.objects.find((x) => x.id === id);
  const c = o && task.cell.classes[o.class];
  return c ? c.size_m : [0.05, 0.05, 0.05];
};

// Where each object of an arrangement stands: on its spot's centre, stacked by the sizes below.
function poses(arr) {
  const out = {};
  const place = (id, seen) => {
    if (out[id]) return out[id];
    const on = arr[id];
    if (!on || seen.has(on)) return null;
    seen.add(id);
    const size = sizeOf(id);
    const spot = task.cell.spots.find((s) => s.id === on);
    let base, q;
    if (spot) {
      base = [spot.pose.p[0], spot.pose.p[1], task.cell.table.surface_z_m];
      q = spot.pose.q;
    } else {
      const below = place(on, seen);
      if (!below) return null;
      base = [below.p[0], below.p[1], below.p[2] + below.size_m[2] / 2];
      q = below.q;
    }
    const o = task.cell.objects.find((x) => x.id === id);
    out[id] = { id, class: o ? o.class : "", p: [base[0], base[1], base[2] + size[2] / 2], q, size_m: size };
    return out[id];
  };
  for (const id of task.objects) place(id, new Set());
  return out;
}

function drawTaskView() {
  if (!task.cell) return;
  if (task.showAfter && task.after) {
    // Where the run left each object, not the goal it was after.
    showReplayFrame(taskView, task.cell, task.after);
    document.getElementById("task-editing").textContent = `after the run (t ${task.after.t.toFixed(1)} s): the cell as the run left it`;
    return;
  }
  const placed = poses(task.arr[task.editing]);
  taskView.cell = task.cell;
  taskView.state = { objects: Object.values(placed) };
  taskView.draw();
  const ctx = taskView.ctx;
  if (task.dragged && task.over) {
    const target = dropPoints().find((d) => d.id === task.over.id);
    if (target) {
      ctx.strokeStyle = "#d80"; ctx.lineWidth = 3;
      ctx.beginPath(); ctx.arc(target.screen[0], target.screen[1], 14, 0, 2 * Math.PI); ctx.stroke();
      ctx.lineWidth = 1;
    }
  }
  document.getElementById("task-editing").textContent = `${task.editing === "init" ? "initial" : "goal"} arrangement${task.dragged ? ` · dragging ${task.dragged}${task.over ? " onto " + task.over.id : ""}` : ""}`;
}

// The top of the tower standing on `id` (a spot or an object), following `on` upwards.
function topOf(arr, id) {
  let top = id;
  for (let guard = 0; guard < 64; guard++) {
    const next = task.objects.find((o) => arr[o] === top && o !== task.dragged);
    if (!next) return top;
    top = next;
  }
  return top;
}

// Is `id` the dragged object or carried by it (on it, directly or not)?
function carried(arr, id) {
  for (let at = id, guard = 0; at && guard < 64; at = arr[at], guard++) {
    if (at === task.dragged) return true;
  }
  return false;
}

// Screen points a cube may be dropped on: spot centres, object tops.
function dropPoints() {
  const arr = task.arr[task.editing];
  const placed = poses(arr);
  const points = task.cell.spots.map((s) => ({ id: s.id, screen: taskView.project([s.pose.p[0], s.pose.p[1], task.cell.table.surface_z_m]) }));
  for (const o of Object.values(placed)) {
    if (!carried(arr, o.id)) points.push({ id: o.id, screen: taskView.project([o.p[0], o.p[1], o.p[2] + o.size_m[2] / 2]) });
  }
  return points;
}

function nearest(points, at, radius) {
  let best = null, d = radius;
  for (const p of points) {
    const e = Math.hypot(p.screen[0] - at[0], p.screen[1] - at[1]);
    if (e < d) { d = e; best = p; }
  }
  return best;
}

// The screen point (canvas pixels) of an object's top or a spot's centre in the edited
// arrangement: what a person aims the mouse at (the browser test drags by it).
task.screenOf = (id) => {
  const p = dropPoints().find((d) => d.id === id) || (() => {
    const o = poses(task.arr[task.editing])[id];
    return o && { screen: taskView.project(o.p) };
  })();
  return p ? [p.screen[0], p.screen[1]] : null;
};

taskView.dragHandler = {
  down(at) {
    // The run's end is no arrangement to edit: a press there orbits.
    if (!task.cell || task.showAfter) return false;
    const placed = Object.values(poses(task.arr[task.editing]));
    const hit = nearest(placed.map((o) => ({ id: o.id, screen: taskView.project([o.p[0], o.p[1], o.p[2] + o.size_m[2] / 2]) })), at, 30);
    if (!hit) return false;
    task.dragged = hit.id;
    task.over = null;
    drawTaskView();
    return true;
  },
  move(at) {
    task.over = nearest(dropPoints(), at, 60);
    drawTaskView();
  },
  up(at) {
    const arr = task.arr[task.editing];
    const target = nearest(dropPoints(), at, 60);
    if (target) arr[task.dragged] = topOf(arr, target.id);
    task.dragged = null;
    task.over = null;
    syncTables();
  },
};

async function loadTask() {
  // The folder's scenes listed again at each visit: a download or an upload adds some.
  if (task.objects.length) { await loadScenes(); return; }
  const cell = (await getJson("/api/cell")).cell;
  task.cell = cell;
  task.objects = cell.objects.map((o) => o.id);
  task.spots = cell.spots.map((s) => s.id);
  editor("init");
  editor("goal");
  const initial = (await getJson("/api/task/initial")).placements;
  setArrangement("init", initial);
  setArrangement("goal", initial);
  await loadScenes();
}

async function loadScenes() {
  const files = (await getJson("/api/files")).files.filter((f) => f.path.endsWith(".jsonl"));
  for (const which of ["init", "goal"]) {
    const select = document.getElementById(`${which}-scene`);
    const chosen = select.value;
    select.replaceChildren(...files.map((f) => element("option", { value: f.path }, [f.path])));
    if (chosen) select.value = chosen;
  }
}

async function fromServer(which, url) {
  const reply = await getJson(url);
  showError(reply.error);
  if (reply.error) return;
  setArrangement(which, reply.placements);
  if (reply.unplaced && reply.unplaced.length) status(`${reply.scene}: not on a spot or a cube: ${reply.unplaced.join(", ")}`);
}

async function askTask(what) {
  const body = { init: arrangementRows("init"), goal: arrangementRows("goal") };
  task.busy = true;
  status({ run: "running the plan in the simulated cell…", plan: "planning…", program: "writing the task program…" }[what]);
  try {
    const response = await fetch(`/api/task/${what}`, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
    const reply = await response.json();
    showError(reply.error);
    status("");
    if (!reply.error) await showTask(reply, what);
    return reply;
  } finally {
    task.busy = false;
  }
}

// A run's camera frames played back in the view (10 per second of the run, at three times its
// pace).
function replay(frames) {
  task.replaying = true;
  return playReplay(taskView, task.cell, frames, (f) => {
    document.getElementById("task-editing").textContent = `the run, t ${f.t.toFixed(1)} s`;
  }).then(() => { task.replaying = false; });
}

// The run streamed as it happens: started on the server (POST /api/task/start, which plans
// first), its progress polled; each step turns green (or red) as its check completes, and the
// view plays the camera frames as they arrive (the server paces the run at three times the
// simulated clock, the pace frames are played at).
async function runLive() {
  const body = { init: arrangementRows("init"), goal: arrangementRows("goal") };
  task.busy = true;
  task.ran = null;
  showAfterRun(null);
  status("running the plan in the simulated cell…");
  try {
    const response = await fetch("/api/task/start", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
    const started = await response.json();
    showError(started.error);
    if (started.error || response.status !== 202) {
      status("");
      if (!started.error) await showTask(started, "run");
      return started;
    }
    const steps = document.getElementById("task-steps");
    steps.replaceChildren(...(started.steps || []).map((s) => element("li", { class: "planned" }, [s])));
    task.live = { id: started.id, checks: [] };
    const queue = [];
    let ended = false, lastFrame = null;
    task.replaying = true;
    const played = new Promise((resolve) => {
      const play = () => {
        const f = queue.shift();
        if (f) {
          lastFrame = f;
          showReplayFrame(taskView, task.cell, f);
          document.getElementById("task-editing").textContent = `the run, t ${f.t.toFixed(1)} s`;
        }
        if (ended && !queue.length) resolve(); else setTimeout(play, 33);
      };
      play();
    });
    let next = 0, last = null;
    for (;;) {
      const p = await getJson(`/api/task/progress?since=${next}`);
      if (p.id !== started.id) { last = { error: "another run was started" }; break; }
      queue.push(...p.frames);
      next = p.next;
      task.live.checks = p.checks;
      // Not run yet is "planned" while the run may still get there; once a step failed (or
      // the run ended) the steps after it never run: "not_run" at once, as after the run.
      const over = !p.running || p.checks.includes("failed");
      [...steps.children].forEach((li, i) => { li.className = p.checks[i] === "not_run" && !over ? "planned" : p.checks[i]; });
      if (!p.running) { last = p; break; }
      await new Promise((resolve) => setTimeout(resolve, 100));
    }
    ended = true;
    await played;
    task.replaying = false;
    // The end as streamed; the reply's own last frame (below) when there is one.
    showAfterRun(lastFrame);
    status("");
    showError(last.error);
    if (last.reply) await showTask(last.reply, "run", true);
    return last.reply || last;
  } finally {
    task.busy = false;
  }
}

async function showTask(reply, what, played) {
  if (what === "program") { task.made = reply; return; }
  if (reply.replay && !played) {
    document.getElementById("task-steps").replaceChildren(...(reply.steps || []).map((s) => element("li", { class: "planned" }, [s])));
    await replay(reply.replay);
  }
  // The cell as the run left it: the simulator's end state (the camera may have lost a cube
  // the run moved), else the run's last camera frame (the replay always ends with it).
  const end = reply.end || (reply.replay && reply.replay[reply.replay.length - 1]);
  if (end) showAfterRun(end);
  task.ran = reply;
  const steps = document.getElementById("task-steps");
  const checks = reply.checks || [];
  steps.replaceChildren(...(reply.steps || []).map((s, i) => element("li", { class: checks[i] || "planned" }, [s])));
  document.getElementById("task-problem").textContent = reply.problem || "";
  const why = document.getElementById("task-why");
  why.hidden = reply.status === "solved";
  why.textContent = reply.status === "solved" ? "" : `no plan: ${reply.need ? reply.need + "\n" : ""}${reply.explanation || ""}`;
  const outcome = document.getElementById("task-outcome");
  outcome.textContent = reply.reached === undefined ? "" : reply.reached ? "goal reached: every step's effects observed" : `stopped: ${reply.failure}`;
  document.getElementById("task-download").hidden = reply.status !== "solved";
}

for (const which of ["init", "goal"]) {
  document.getElementById(`${which}-initial`).addEventListener("click", () => fromServer(which, "/api/task/initial"));
  document.getElementById(`${which}-current`).addEventListener("click", () => fromServer(which, "/api/task/current"));
  document.getElementById(`${which}-from-scene`).addEventListener("click", () => fromServer(which, `/api/task/scene?path=${encodeURIComponent(document.getElementById(`${which}-scene`).value)}`));
}
for (const radio of document.querySelectorAll("input[name=task-edit]")) {
  radio.addEventListener("change", () => {
    if (radio.value === "after") task.showAfter = true;
    else { task.editing = radio.value; task.showAfter = false; }
    drawTaskView();
  });
}
document.getElementById("task-plan").addEventListener("click", () => askTask("plan"));
document.getElementById("task-run").addEventListener("click", () => runLive());
document.getElementById("task-download").addEventListener("click", async () => {
  const reply = await askTask("program");
  if (!reply || reply.error || !reply.program) return;
  const link = element("a", { href: URL.createObjectURL(new Blob([reply.program], { type: "text/plain" })), download: reply.program_file }, []);
  link.click();
  status(`wrote ${reply.files.join(", ")} in the workspace folder`);
});
if (location.hash === "#task") loadTask();
