// semskill studio: the cell view, drawn on a 2D canvas (no WebGL needed): table, spots, objects
// coloured by name or class (boxes, cylinders, trays as open boxes with their parts inside), the
// gripper open or closed, the robot's reach, node frames on demand; drag to orbit, wheel to
// zoom. Faces are sorted back to front (painter's algorithm); a tray and its contents sort as one
// group drawn floor, far walls, contents, near walls.
"use strict";

function quatRotate(q, v) {
  // q = [x, y, z, w]; v' = q v q*.
  const [x, y, z, w] = q;
  const tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
  return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz), v[2] + w * tz + (x * ty - y * tx)];
}

const NAMED_COLOURS = { red: [221, 51, 51], green: [51, 170, 51], yellow: [230, 198, 25], blue: [51, 102, 204], orange: [232, 136, 51], white: [238, 238, 238], black: [51, 51, 51] };
const PALETTE = [[200, 90, 160], [90, 160, 200], [160, 120, 60], [110, 110, 220], [60, 170, 140]];
const GREYS = { table: [200, 184, 154], spot: [136, 153, 170], open: [153, 153, 153], closed: [85, 85, 85], housing: [119, 119, 119] };

// An object's colour: a colour word in its name, else one of the palette by class.
function colourOf(id, cls) {
  for (const [name, colour] of Object.entries(NAMED_COLOURS)) {
    if (id.includes(name)) return colour;
  }
  let h = 0;
  for (const c of cls) h = (h * 31 + c.charCodeAt(0)) % PALETTE.length;
  return PALETTE[h];
}

function shade(rgb, k) {
  return `rgb(${rgb.map((v) => Math.round(v * k)).join(",")})`;
}

class CellView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.azimuth = -2.4; this.elevation = 0.6; this.distance = 1.5;
    this.target = [0.45, 0, 0.05];
    this.cell = null; this.state = null;
    this.showFrames = false; this.showReach = true;
    this.frames = 0;
    // The table, the spots (under everything) and the reach (over it) change only with the
    // camera or the cell: drawn once into offscreen layers, copied at each redraw.
    this.layers = null; this.layersKey = ""; this.cacheLayers = true;
    this.pendingFrame = 0;
    // A page may pick objects with the mouse (dragHandler: down → true when it took the
    // press); any other press orbits.
    this.dragHandler = null; this.dragging = false;
    let drag = null;
    canvas.addEventListener("mousedown", (e) => {
      if (this.dragHandler && this.dragHandler.down(this.canvasPoint(e))) { this.dragging = true; e.preventDefault(); return; }
      drag = [e.clientX, e.clientY];
    });
    window.addEventListener("mouseup", (e) => {
      drag = null;
      if (this.dragging) { this.dragging = false; this.dragHandler.up(this.canvasPoint(e)); }
    });
    window.addEventListener("mousemove", (e) => {
      if (this.dragging) { this.dragHandler.move(this.canvasPoint(e)); return; }
      if (!drag) return;
      this.azimuth -= (e.clientX - drag[0]) * 0.01;
      this.elevation = Math.max(0.05, Math.min(1.5, this.elevation + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY];
      this.requestDraw();
    });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      this.distance = Math.max(0.4, Math.min(6, this.distance * (e.deltaY > 0 ? 1.1 : 0.9)));
      this.requestDraw();
    }, { passive: false });
  }

  // A mouse event's position in canvas pixels.
  canvasPoint(e) {
    const r = this.canvas.getBoundingClientRect();
    return [((e.clientX - r.left) * this.canvas.width) / r.width, ((e.clientY - r.top) * this.canvas.height) / r.height];
  }

  // World point → [screen x, screen y, depth].
  project(p) {
    const ca = Math.cos(this.azimuth), sa = Math.sin(this.azimuth);
    const ce = Math.cos(this.elevation), se = Math.sin(this.elevation);
    const d = [p[0] - this.target[0], p[1] - this.target[1], p[2] - this.target[2]];
    const x = ca * d[0] + sa * d[1];
    const y0 = -sa * d[0] + ca * d[1];
    const up = ce * d[2] - se * y0;
    const depth = this.distance - (se * d[2] + ce * y0);
    const f = (this.canvas.height * 1.2) / Math.max(depth, 0.05);
    return [this.canvas.width / 2 + x * f, this.canvas.height / 2 - up * f, depth];
  }

  boxFaces(centre, q, half, colour, out) {
    const corner = (sx, sy, sz) => {
      const r = quatRotate(q, [sx * half[0], sy * half[1], sz * half[2]]);
      return [centre[0] + r[0], centre[1] + r[1], centre[2] + r[2]];
    };
    const faces = [
      [[1, -1, -1], [1, 1, -1], [1, 1, 1], [1, -1, 1], [1, 0, 0]],
      [[-1, -1, -1], [-1, -1, 1], [-1, 1, 1], [-1, 1, -1], [-1, 0, 0]],
      [[-1, 1, -1], [-1, 1, 1], [1, 1, 1], [1, 1, -1], [0, 1, 0]],
      [[-1, -1, -1], [1, -1, -1], [1, -1, 1], [-1, -1, 1], [0, -1, 0]],
      [[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1], [0, 0, 1]],
      [[-1, -1, -1], [-1, 1, -1], [1, 1, -1], [1, -1, -1], [0, 0, -1]],
    ];
    for (const f of faces) {
      const pts = f.slice(0, 4).map((c) => corner(c[0], c[1], c[2]));
      const n = quatRotate(q, f[4]);
      const light = 0.55 + 0.45 * Math.max(0, 0.3 * n[0] - 0.4 * n[1] + 0.85 * n[2]);
      out.push({ pts, colour: shade(colour, light) });
    }
  }

  // The eye's world position (the inverse of project's view).
  eye() {
    const ca = Math.cos(this.azimuth), sa = Math.sin(this.azimuth);
    const ce = Math.cos(this.elevation), se = Math.sin(this.elevation), d = this.distance;
    return [this.target[0] - sa * ce * d, this.target[1] + ca * ce * d, this.target[2] + se * d];
  }

  // A face in world coordinates, lit by its normal, or null when it faces away from the eye.
  litFace(pts, n, colour) {
    const e = this.eye(), c = pts[0];
    if (n[0] * (e[0] - c[0]) + n[1] * (e[1] - c[1]) + n[2] * (e[2] - c[2]) <= 0) return null;
    const light = 0.55 + 0.45 * Math.max(0, 0.3 * n[0] - 0.4 * n[1] + 0.85 * n[2]);
    return { pts, colour: shade(colour, light) };
  }

  // An upright cylinder (size [diameter, diameter, height]): its side in facets, its top and
  // bottom discs; faces turned away are dropped (a convex solid needs no sorting then).
  cylinderFaces(centre, q, size, colour, out) {
    const n = 24, r = size[0] / 2, hz = size[2] / 2;
    const at = (v) => { const w = quatRotate(q, v); return [centre[0] + w[0], centre[1] + w[1], centre[2] + w[2]]; };
    const rim = [];
    for (let i = 0; i < n; i++) { const a = (i / n) * 2 * Math.PI; rim.push([Math.cos(a) * r, Math.sin(a) * r]); }
    for (let i = 0; i < n; i++) {
      const [a, b] = [rim[i], rim[(i + 1) % n]];
      const pts = [at([a[0], a[1], -hz]), at([b[0], b[1], -hz]), at([b[0], b[1], hz]), at([a[0], a[1], hz])];
      const f = this.litFace(pts, quatRotate(q, [a[0] + b[0], a[1] + b[1], 0].map((v) => v / (2 * r))), colour);
      if (f) out.push(f);
    }
    for (const z of [hz, -hz]) {
      const f = this.litFace(rim.map(([x, y]) => at([x, y, z])), quatRotate(q, [0, 0, Math.sign(z)]), colour);
      if (f) out.push(f);
    }
  }

  // A tray (an open box: outer size, cavity inner_m × depth_m) and the objects inside its
  // walls, as one group in drawing order: floor, far inner walls and rim, contents, near outer
  // walls and rim.
  trayGroup(o, container, colour, contents) {
    const [hx, hy, hz] = o.size_m.map((v) => v / 2), [ix, iy] = container.inner_m.map((v) => v / 2);
    const floor = hz - container.depth_m, q = o.q, c = o.p;
    const at = (x, y, z) => { const w = quatRotate(q, [x, y, z]); return [c[0] + w[0], c[1] + w[1], c[2] + w[2]]; };
    const nearer = (pts) => {
      const m = pts.reduce((a, p) => [a[0] + p[0] / pts.length, a[1] + p[1] / pts.length, a[2] + p[2] / pts.length], [0, 0, 0]);
      return this.project(m)[2] < this.project(c)[2];
    };
    const back = [], front = [];
    const add = (pts, n) => { const f = this.litFace(pts, quatRotate(q, n), colour); if (f) (nearer(pts) ? front : back).push(f); };
    add([at(-ix, -iy, floor), at(ix, -iy, floor), at(ix, iy, floor), at(-ix, iy, floor)], [0, 0, 1]);
    // Inner walls face the cavity's centre; outer walls face out; the rim faces up.
    for (const [x0, y0, x1, y1, n] of [[ix, -iy, ix, iy, [-1, 0, 0]], [-ix, iy, -ix, -iy, [1, 0, 0]], [ix, iy, -ix, iy, [0, -1, 0]], [-ix, -iy, ix, -iy, [0, 1, 0]]]) {
      add([at(x0, y0, floor), at(x1, y1, floor), at(x1, y1, hz), at(x0, y0, hz)], n);
    }
    for (const [x0, y0, x1, y1, n] of [[hx, -hy, hx, hy, [1, 0, 0]], [-hx, hy, -hx, -hy, [-1, 0, 0]], [hx, hy, -hx, hy, [0, 1, 0]], [-hx, -hy, hx, -hy, [0, -1, 0]]]) {
      add([at(x0, y0, -hz), at(x1, y1, -hz), at(x1, y1, hz), at(x0, y0, hz)], n);
    }
    add([at(-hx, -hy, -hz), at(-hx, hy, -hz), at(hx, hy, -hz), at(hx, -hy, -hz)], [0, 0, -1]);
    for (const strip of [[[ix, -hy], [hx, -hy], [hx, hy], [ix, hy]], [[-hx, -hy], [-ix, -hy], [-ix, hy], [-hx, hy]], [[-ix, iy], [ix, iy], [ix, hy], [-ix, hy]], [[-ix, -hy], [ix, -hy], [ix, -iy], [-ix, -iy]]]) {
      add(strip.map(([x, y]) => at(x, y, hz)), [0, 0, 1]);
    }
    // Floor first, then the rest of the back: the floor lies under everything inside.
    return { centre: c, layers: [back, contents, front] };
  }

  // The faces of one object by its class's shape: "box" (the default) or "cylinder".
  solidFaces(o, decl, out) {
    const shape = o.shape || decl.shape || "box", colour = colourOf(o.id, o.class);
    if (shape === "cylinder") this.cylinderFaces(o.p, o.q, o.size_m, colour, out);
    else this.boxFaces(o.p, o.q, o.size_m.map((v) => v / 2), colour, out);
  }

  // One redraw at the next animation frame, however many changes come before it.
  requestDraw() {
    if (this.pendingFrame) return;
    this.pendingFrame = requestAnimationFrame(() => { this.pendingFrame = 0; this.draw(); });
  }

  // Faces projected and sorted back to front.
  projectFaces(list) {
    const out = list.map((f) => {
      if (f.layers) {
        // A tray group: sorted as one by its centre, its layers in order, each sorted.
        return { layers: f.layers.map((l) => this.projectFaces(l)), depth: this.project(f.centre)[2] };
      }
      const pts = f.pts.map((p) => this.project(p));
      return { pts, colour: f.colour, depth: pts.reduce((a, p) => a + p[2], 0) / pts.length };
    });
    out.sort((a, b) => b.depth - a.depth);
    return out;
  }

  // Projected faces filled in order; a tray group's layers flattened in their order.
  fillFaces(ctx, faces) {
    const flat = (list) => list.flatMap((f) => (f.layers ? f.layers.flatMap(flat) : [f]));
    ctx.strokeStyle = "rgba(0,0,0,0.25)";
    for (const f of flat(faces)) {
      ctx.beginPath();
      ctx.moveTo(f.pts[0][0], f.pts[0][1]);
      for (let i = 1; i < f.pts.length; i++) ctx.lineTo(f.pts[i][0], f.pts[i][1]);
      ctx.closePath();
      ctx.fillStyle = f.colour;
      ctx.fill();
      ctx.stroke();
    }
  }

  // The table and the spots lie under everything: drawn first, apart from the sorted rest
  // (a face as large as the table would sort wrongly against a cube by its centre).
  drawGround(ctx) {
    const cell = this.cell, t = cell.table, table = [], spots = [];
    this.boxFaces([t.center_m[0], t.center_m[1], t.surface_z_m - 0.01], [0, 0, 0, 1], [t.size_m[0] / 2, t.size_m[1] / 2, 0.01], GREYS.table, table);
    for (const s of cell.spots) {
      this.boxFaces([s.pose.p[0], s.pose.p[1], t.surface_z_m + 0.0005], s.pose.q, [s.size_m[0] / 2, s.size_m[1] / 2, 0.0005], GREYS.spot, spots);
    }
    this.fillFaces(ctx, this.projectFaces(table));
    this.fillFaces(ctx, this.projectFaces(spots));
  }

  // The offscreen layers for the current camera and cell, redrawn only when those changed.
  staticLayers() {
    const w = this.canvas.width, h = this.canvas.height;
    const key = [this.azimuth, this.elevation, this.distance, ...this.target, w, h, this.showReach].join(",");
    if (this.layers && this.layersKey === key && this.layers.cell === this.cell) return this.layers;
    const make = () => { const c = document.createElement("canvas"); c.width = w; c.height = h; return c; };
    const under = make(), over = make();
    this.drawGround(under.getContext("2d"));
    if (this.showReach) this.drawReach(over.getContext("2d"));
    this.layers = { under, over, cell: this.cell };
    this.layersKey = key;
    return this.layers;
  }

  draw() {
    const ctx = this.ctx, cell = this.cell;
    this.frames += 1;
    if (this.pendingFrame) { cancelAnimationFrame(this.pendingFrame); this.pendingFrame = 0; }
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    if (!cell) return;
    const layers = this.cacheLayers ? this.staticLayers() : null;
    if (layers) ctx.drawImage(layers.under, 0, 0); else this.drawGround(ctx);
    const faces = [];
    const st = this.state;
    if (st) {
      const classes = cell.classes || {};
      const declOf = (o) => classes[o.class] || {};
      const containerOf = (o) => (o.container !== undefined ? o.container : declOf(o).container) || null;
      // What lies within a tray's walls: its centre over the cavity, below the rim plus a part.
      const inside = (o, tray, container) => {
        const c = tray.q, inv = [-c[0], -c[1], -c[2], c[3]];
        const l = quatRotate(inv, [o.p[0] - tray.p[0], o.p[1] - tray.p[1], o.p[2] - tray.p[2]]);
        return Math.abs(l[0]) < container.inner_m[0] / 2 && Math.abs(l[1]) < container.inner_m[1] / 2 && l[2] > -tray.size_m[2] / 2 && l[2] < tray.size_m[2] / 2 + 0.08;
      };
      const trays = st.objects.filter((o) => containerOf(o));
      const within = new Map();
      for (const o of st.objects) {
        if (containerOf(o) || o.id === st.held) continue;
        const tray = trays.find((t) => inside(o, t, containerOf(t)));
        if (tray) within.set(o.id, tray.id);
      }
      for (const o of st.objects) {
        const container = containerOf(o);
        if (container) {
          const contents = [];
          for (const p of st.objects.filter((p) => within.get(p.id) === o.id)) this.solidFaces(p, declOf(p), contents);
          faces.push(this.trayGroup(o, container, colourOf(o.id, o.class), contents));
        } else if (!within.has(o.id)) {
          this.solidFaces(o, declOf(o), faces);
        }
      }
    }
    if (st && st.gripper_p) {
      const g = cell.gripper, p = st.gripper_p, q = st.gripper_q;
      const at = (v) => { const r = quatRotate(q, v); return [p[0] + r[0], p[1] + r[1], p[2] + r[2]]; };
      const held = st.objects.find((o) => o.id === st.held);
      const gap = st.gripper_closed ? (held ? held.size_m[1] : 0) : g.opening_m;
      const y = gap / 2 + g.finger_thickness_m / 2;
      for (const sign of [1, -1]) {
        this.boxFaces(at([0, sign * y, -g.finger_length_m / 2]), q, [g.finger_depth_m / 2, g.finger_thickness_m / 2, g.finger_length_m / 2], st.gripper_closed ? GREYS.closed : GREYS.open, faces);
      }
      this.boxFaces(at([0, 0, -(g.finger_length_m + g.housing_m[2] / 2)]), q, g.housing_m.map((v) => v / 2), GREYS.housing, faces);
    }
    this.fillFaces(ctx, this.projectFaces(faces));
    if (layers) { if (this.showReach) ctx.drawImage(layers.over, 0, 0); } else if (this.showReach) this.drawReach(ctx);
    if (this.showFrames && st) this.drawFrames(st.nodes);
  }

  drawReach(ctx) {
    const r = this.cell.robot, b = r.base.p;
    ctx.strokeStyle = "rgba(40,90,200,0.35)";
    for (const plane of [0, 1, 2]) {
      ctx.beginPath();
      for (let i = 0; i <= 64; i++) {
        const a = (i / 64) * 2 * Math.PI, c = Math.cos(a) * r.reach_m, s = Math.sin(a) * r.reach_m;
        const p = plane === 0 ? [b[0] + c, b[1] + s, b[2]] : plane === 1 ? [b[0] + c, b[1], b[2] + s] : [b[0], b[1] + c, b[2] + s];
        const q = this.project(p);
        if (i === 0) ctx.moveTo(q[0], q[1]); else ctx.lineTo(q[0], q[1]);
      }
      ctx.stroke();
    }
  }

  drawFrames(nodes) {
    const ctx = this.ctx;
    for (const [id, p, q] of nodes) {
      const o = this.project(p);
      [["#d00", [1, 0, 0]], ["#0a0", [0, 1, 0]], ["#00d", [0, 0, 1]]].forEach(([colour, axis]) => {
        const r = quatRotate(q, axis.map((v) => v * 0.04));
        const e = this.project([p[0] + r[0], p[1] + r[1], p[2] + r[2]]);
        ctx.strokeStyle = colour; ctx.beginPath(); ctx.moveTo(o[0], o[1]); ctx.lineTo(e[0], e[1]); ctx.stroke();
      });
      ctx.fillStyle = "#222"; ctx.font = "10px sans-serif"; ctx.fillText(id, o[0] + 4, o[1] - 4);
    }
  }
}
window.CellView = CellView;

// One frame of a run's replay drawn in `view` (shared by the replay and the task page's live run).
function showReplayFrame(view, cell, f) {
  const classOf = (id) => (cell.objects.find((o) => o.id === id) || {}).class || "";
  const sizeOf = (id) => {
    const c = cell.classes[classOf(id)];
    return c ? c.size_m : [0.05, 0.05, 0.05];
  };
  view.cell = cell;
  const objects = f.objects.map((o) => ({ ...o, class: classOf(o.id), size_m: sizeOf(o.id) }));
  // Closed on a cube: the fingers drawn at its width (the cube nearest the TCP).
  const held = f.gripper_closed ? objects.find((o) => Math.hypot(o.p[0] - f.gripper_p[0], o.p[1] - f.gripper_p[1], o.p[2] - f.gripper_p[2]) < 0.04) : null;
  view.state = { ...f, held: held ? held.id : null, objects };
  view.draw();
}
window.showReplayFrame = showReplayFrame;

// A run's replay (every third camera frame: t, gripper_p, gripper_q, gripper_closed, objects
// with id, p, q) played in `view` at 30 frames a second (three times the run's pace); `onFrame`
// hears each frame drawn. Shared by the task and the study pages. Resolves when it has ended.
function playReplay(view, cell, frames, onFrame) {
  return new Promise((resolve) => {
    if (!frames || !frames.length) { resolve(); return; }
    let i = 0;
    const step = () => {
      const f = frames[i];
      showReplayFrame(view, cell, f);
      if (onFrame) onFrame(f, i);
      i += 1;
      if (i < frames.length) setTimeout(step, 33); else resolve();
    };
    step();
  });
}
window.playReplay = playReplay;
