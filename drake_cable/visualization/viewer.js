// drake-cable scene viewer: draws the JSON document of drake_cable/visualization/html.py on a
// 2-D canvas (perspective projection, painter's order), with a legend, a time slider and
// playback. No network, no libraries, no WebGL.
// URL fragment options (e.g. file:///.../animation.html#t=2.5&play=0):
//   t=SECONDS  start time     play=0|1   autoplay (runs; default 1)     ui=0   hide the panels
//   view=iso|front|side|top   color=tension|cable   hide=ID,ID  hide layers (see the legend)
//   az=DEG el=DEG zoom=FACTOR
// After every draw the hidden <pre id="probe"> holds a JSON summary of what was drawn (tests).
"use strict";
(function () {
  const doc = JSON.parse(document.getElementById("scene-data").textContent);
  const params = new URLSearchParams(location.hash.replace(/^#/, ""));
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const probe = document.getElementById("probe");
  const F = doc.frames;

  function f32(text) {
    const bin = atob(text);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }
  for (const layer of doc.layers) {
    for (const key of ["xyz", "value", "centre", "u", "w", "wrap", "flags"]) {
      if (typeof layer[key] === "string") layer[key] = f32(layer[key]);
    }
  }
  for (const layer of doc.layers) {  // arcs sharing another layer's wheels (centre, u, w, radius)
    const wheels = layer.wheel_of && doc.layers.find((l) => l.id === layer.wheel_of);
    if (wheels) for (const key of ["centre", "u", "w", "radius"]) layer[key] = wheels[key];
  }
  const times = f32(doc.times);
  const readouts = doc.readouts.map((r) => Object.assign({}, r, { values: f32(r.values) }));
  const hidden = new Set((params.get("hide") || "").split(",").filter(Boolean));
  if (params.get("ui") === "0") document.body.classList.add("ui-off");

  // ------------------------------------------------------------------ colours
  function hexRgb(h) {
    return [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
  }
  function rgbHex(c) {
    return "#" + c.map((v) => Math.round(v).toString(16).padStart(2, "0")).join("");
  }
  const stops = doc.tension ? doc.tension.stops.map(([s, c]) => [s, hexRgb(c)]) : null;
  function tensionColor(s) {
    if (!isFinite(s)) s = 0;
    s = Math.min(1, Math.max(0, s));
    for (let i = 1; i < stops.length; i++) {
      if (s <= stops[i][0] || i === stops.length - 1) {
        const [s0, c0] = stops[i - 1];
        const [s1, c1] = stops[i];
        const a = s1 > s0 ? (s - s0) / (s1 - s0) : 0;
        return rgbHex(c0.map((v, k) => v + a * (c1[k] - v)));
      }
    }
    return rgbHex(stops[0][1]);
  }

  // ------------------------------------------------------------------ camera
  const lo = doc.bounds[0];
  const hi = doc.bounds[1];
  const centre = [0, 1, 2].map((k) => 0.5 * (lo[k] + hi[k]));
  const radius = Math.max(0.05, 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
  const FOV = (30 * Math.PI) / 180;
  const VIEWS = { iso: [-60, 22], front: [-90, 0], side: [0, 0], top: [-90, 89.5] };
  const cam = { az: 0, el: 0, zoom: 1 };
  function setView(name) {
    const [az, el] = VIEWS[name] || VIEWS.iso;
    cam.az = (az * Math.PI) / 180;
    cam.el = (el * Math.PI) / 180;
    cam.zoom = 1;
  }
  setView(params.get("view") || "iso");
  if (params.has("az")) cam.az = (parseFloat(params.get("az")) * Math.PI) / 180;
  if (params.has("el")) cam.el = (parseFloat(params.get("el")) * Math.PI) / 180;
  if (params.has("zoom")) cam.zoom = parseFloat(params.get("zoom")) || 1;

  let W = 0, H = 0, focal = 1, eye, right, up, fwd;
  function setupCamera() {
    const ce = Math.cos(cam.el), se = Math.sin(cam.el);
    const d = [ce * Math.cos(cam.az), ce * Math.sin(cam.az), se];
    const dist = (1.0 * radius) / Math.sin(FOV / 2) / cam.zoom;
    eye = centre.map((c, k) => c + dist * d[k]);
    fwd = d.map((v) => -v);
    // right = fwd x z, up = right x fwd (z up on screen)
    right = [fwd[1], -fwd[0], 0];
    const rn = Math.hypot(right[0], right[1]) || 1;
    right = right.map((v) => v / rn);
    up = [
      right[1] * fwd[2] - right[2] * fwd[1],
      right[2] * fwd[0] - right[0] * fwd[2],
      right[0] * fwd[1] - right[1] * fwd[0],
    ];
    focal = (0.5 * Math.min(W, H)) / Math.tan(FOV / 2);
  }
  // world point -> [screen x, screen y, depth] (depth <= 0: behind the camera)
  function project(x, y, z) {
    const px = x - eye[0], py = y - eye[1], pz = z - eye[2];
    const depth = px * fwd[0] + py * fwd[1] + pz * fwd[2];
    const cx = px * right[0] + py * right[1] + pz * right[2];
    const cy = px * up[0] + py * up[1] + pz * up[2];
    const s = focal / Math.max(depth, 1e-6);
    return [W / 2 + s * cx, H / 2 - s * cy, depth];
  }

  // ------------------------------------------------------------------ state
  const state = { frame: 0, playing: false, speed: 1, simTime: 0, last: null };
  state.colorBy = params.get("color") || (doc.tension ? "tension" : "cable");
  function frameAt(t) {
    let k = 0;
    while (k + 1 < F && times[k + 1] <= t + 1e-9) k++;
    return k;
  }
  if (params.has("t")) state.frame = frameAt(parseFloat(params.get("t")) || 0);
  state.simTime = times[state.frame];

  // ------------------------------------------------------------------ drawing
  function backdrop() {
    const g = ctx.createLinearGradient(0, 0, 0, H);
    g.addColorStop(0, "#f7f9fb");
    g.addColorStop(1, "#c9d4db");
    ctx.fillStyle = g;
    ctx.fillRect(0, 0, W, H);
    // floor grid at the lowest point of the scene
    const span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 0.1);
    const step = Math.pow(10, Math.floor(Math.log10(span / 2)));
    const pad = step;
    const x0 = Math.floor((lo[0] - pad) / step) * step, x1 = Math.ceil((hi[0] + pad) / step) * step;
    const y0 = Math.floor((lo[1] - pad) / step) * step, y1 = Math.ceil((hi[1] + pad) / step) * step;
    ctx.strokeStyle = "rgba(96, 125, 139, 0.28)";
    ctx.lineWidth = 1;
    ctx.setLineDash([]);
    ctx.beginPath();
    for (let x = x0; x <= x1 + 1e-9; x += step) segment(x, y0, lo[2], x, y1, lo[2]);
    for (let y = y0; y <= y1 + 1e-9; y += step) segment(x0, y, lo[2], x1, y, lo[2]);
    ctx.stroke();
  }
  function segment(ax, ay, az, bx, by, bz) {
    const a = project(ax, ay, az), b = project(bx, by, bz);
    if (a[2] <= 0 || b[2] <= 0) return;
    ctx.moveTo(a[0], a[1]);
    ctx.lineTo(b[0], b[1]);
  }
  function itemColor(layer, i, f) {
    if (layer.value && state.colorBy === "tension" && stops) return tensionColor(layer.value[f * layer.n + i]);
    if (layer.colors) return layer.colors[i % layer.colors.length];
    return layer.color;
  }
  // Collect the primitives of one frame as [depth, kind, ...] and draw them far to near.
  function collect(f, counts) {
    const items = [];
    for (const layer of doc.layers) {
      counts[layer.id] = 0;
      if (hidden.has(layer.id) || !layer.n) continue;
      const lf = layer.frames === 1 ? 0 : f;
      if (layer.kind === "lines") {
        const base = lf * layer.n * 6, p = layer.xyz;
        for (let i = 0; i < layer.n; i++) {
          const o = base + 6 * i;
          if (!(isFinite(p[o]) && isFinite(p[o + 3]))) continue;
          const a = project(p[o], p[o + 1], p[o + 2]), b = project(p[o + 3], p[o + 4], p[o + 5]);
          if (a[2] <= 0 || b[2] <= 0) continue;
          items.push([0.5 * (a[2] + b[2]), "line", a, b, itemColor(layer, i, f), layer.width, layer.dash]);
          counts[layer.id]++;
        }
      } else if (layer.kind === "points") {
        const base = lf * layer.n * 3, p = layer.xyz;
        for (let i = 0; i < layer.n; i++) {
          const o = base + 3 * i;
          if (!isFinite(p[o])) continue;
          const a = project(p[o], p[o + 1], p[o + 2]);
          if (a[2] <= 0) continue;
          items.push([a[2] - 1e-4, "point", a, itemColor(layer, i, f), layer.size, layer.shape, layer.outline]);
          counts[layer.id]++;
        }
      } else if (layer.kind === "arcs") {
        for (let i = 0; i < layer.n; i++) {
          const o = 3 * (lf * layer.n + i), ow = 3 * i;  // w (the swivel axis) is fixed
          const c = layer.centre, u = layer.u, w = layer.w, R = layer.radius[i];
          const end = layer.wrap ? layer.wrap[lf * layer.n + i] : 2 * Math.PI;
          if (!isFinite(c[o]) || !isFinite(end)) continue;
          const pts = [];
          const steps = Math.max(4, Math.ceil((end / (2 * Math.PI)) * 32));
          for (let s = 0; s <= steps; s++) {
            const phi = (end * s) / steps, cs = R * Math.cos(phi), sn = R * Math.sin(phi);
            pts.push(project(c[o] + cs * u[o] + sn * w[ow], c[o + 1] + cs * u[o + 1] + sn * w[ow + 1], c[o + 2] + cs * u[o + 2] + sn * w[ow + 2]));
          }
          const mid = project(c[o], c[o + 1], c[o + 2]);
          if (mid[2] <= 0) continue;
          items.push([mid[2], "poly", pts, itemColor(layer, i, f), layer.width, null]);
          counts[layer.id]++;
        }
      } else if (layer.kind === "path") {
        const last = layer.progressive ? f : layer.n - 1, p = layer.xyz;
        for (let i = 0; i < last; i++) {
          const o = 3 * i;
          if (!(isFinite(p[o]) && isFinite(p[o + 3]))) continue;
          const a = project(p[o], p[o + 1], p[o + 2]), b = project(p[o + 3], p[o + 4], p[o + 5]);
          if (a[2] <= 0 || b[2] <= 0) continue;
          const color = layer.flags && layer.flags[i + 1] > 0.5 ? layer.flag_color : layer.color;
          items.push([0.5 * (a[2] + b[2]), "line", a, b, color, layer.width, layer.dash]);
          counts[layer.id]++;
        }
      }
    }
    items.sort((x, y) => y[0] - x[0]);
    return items;
  }
  function drawItem(it) {
    ctx.lineCap = "round";
    ctx.lineJoin = "round";
    if (it[1] === "line") {
      ctx.strokeStyle = it[4];
      ctx.lineWidth = it[5];
      ctx.setLineDash(it[6] || []);
      ctx.beginPath();
      ctx.moveTo(it[2][0], it[2][1]);
      ctx.lineTo(it[3][0], it[3][1]);
      ctx.stroke();
    } else if (it[1] === "poly") {
      ctx.strokeStyle = it[3];
      ctx.lineWidth = it[4];
      ctx.setLineDash([]);
      ctx.beginPath();
      it[2].forEach((p, k) => (k ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])));
      ctx.stroke();
    } else {
      const [, , a, color, size, shape, outline] = it;
      ctx.setLineDash([]);
      ctx.fillStyle = color;
      ctx.beginPath();
      if (shape === "square") ctx.rect(a[0] - size, a[1] - size, 2 * size, 2 * size);
      else ctx.arc(a[0], a[1], size, 0, 2 * Math.PI);
      ctx.fill();
      if (outline) {
        ctx.strokeStyle = outline;
        ctx.lineWidth = 1.2;
        ctx.stroke();
      }
    }
  }
  function opPixel(f) {
    const layer = doc.layers.find((l) => l.id === "op_point");
    if (!layer) return null;
    const o = 3 * (layer.frames === 1 ? 0 : f);
    const a = project(layer.xyz[o], layer.xyz[o + 1], layer.xyz[o + 2]);
    return [Math.round(a[0] * 10) / 10, Math.round(a[1] * 10) / 10];
  }
  function failed(f) {
    const fail = doc.timeline && doc.timeline.failure;
    return fail && f === F - 1;
  }
  function draw() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    W = canvas.clientWidth;
    H = canvas.clientHeight;
    setupCamera();
    backdrop();
    const f = state.frame;
    const counts = {};
    const items = collect(f, counts);
    for (const it of items) drawItem(it);
    const op = opPixel(f);
    if (failed(f) && op && !hidden.has("op_point")) {
      ctx.setLineDash([]);
      ctx.strokeStyle = doc.timeline.failure_color;
      ctx.lineWidth = 3;
      ctx.beginPath();
      ctx.arc(op[0], op[1], 14, 0, 2 * Math.PI);
      ctx.stroke();
    }
    updateHud(f);
    probe.textContent = JSON.stringify({
      frame: f, frames: F, t: times[f], playing: state.playing, colorBy: state.colorBy,
      drawn: counts, items: items.length, op_px: op, size: [W, H],
    });
  }

  // ------------------------------------------------------------------ panels
  function el(tag, cls, text) {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function symbol(entry) {
    const c = document.createElement("canvas");
    c.className = "sym";
    c.width = 44;
    c.height = 20;
    const g = c.getContext("2d");
    g.scale(2, 2);
    g.strokeStyle = g.fillStyle = entry.color;
    g.lineWidth = 2.5;
    g.lineCap = "round";
    if (entry.symbol === "dot") { g.beginPath(); g.arc(11, 5, 4, 0, 7); g.fill(); }
    else if (entry.symbol === "square") g.fillRect(7, 1, 8, 8);
    else if (entry.symbol === "ring") { g.lineWidth = 1.5; g.beginPath(); g.arc(11, 5, 4, 0, 7); g.stroke(); }
    else if (entry.symbol === "triad") {
      ["#ff0000", "#00c000", "#0000ff"].forEach((col, k) => {
        g.strokeStyle = col; g.beginPath(); g.moveTo(5, 9); g.lineTo(5 + [12, 7, 0][k], 9 - [0, 5, 8][k]); g.stroke();
      });
    } else {
      if (entry.symbol === "dash") g.setLineDash([4, 3]);
      g.beginPath(); g.moveTo(2, 5); g.lineTo(20, 5); g.stroke();
    }
    return c;
  }
  const legend = document.getElementById("legend");
  function buildLegend() {
    legend.textContent = "";
    legend.appendChild(el("h1", "", doc.title));
    if (doc.subtitle) legend.appendChild(el("div", "sub", doc.subtitle));
    const cables = el("div", "cables");
    doc.cables.forEach((c) => {
      const row = el("div", "row");
      row.appendChild(symbol({ color: c.color, symbol: "line" }));
      row.appendChild(el("span", "", c.name));
      cables.appendChild(row);
    });
    legend.appendChild(el("div", "", state.colorBy === "tension" ? "cables (colour: tension)" : "cables (colour: cable)"));
    if (state.colorBy === "tension" && stops) {
      const bar = el("div", "bar");
      bar.style.background = "linear-gradient(to right, " + stops.map(([s, c]) => rgbHex(c) + " " + 100 * s + "%").join(", ") + ")";
      legend.appendChild(bar);
      const ends = el("div", "ends");
      const fmt = (v) => (v === null ? "max seen" : v.toFixed(0) + " N");
      const same = (a) => a.every((v) => v === a[0]);
      ends.appendChild(el("span", "", "f_min" + (same(doc.tension.min) ? " " + fmt(doc.tension.min[0]) : "")));
      ends.appendChild(el("span", "", "f_max" + (same(doc.tension.max) ? " " + fmt(doc.tension.max[0]) : "")));
      legend.appendChild(ends);
      legend.appendChild(el("div", "sub", doc.cables.length + " cables; the colour button shows which is which"));
    } else legend.appendChild(cables);
    for (const entry of doc.legend) {
      const row = el("div", "row" + (hidden.has(entry.id) ? " off" : ""));
      row.title = "click to show or hide";
      row.appendChild(symbol(entry));
      row.appendChild(el("span", "", entry.label));
      row.onclick = () => {
        if (hidden.has(entry.id)) hidden.delete(entry.id);
        else hidden.add(entry.id);
        buildLegend();
        draw();
      };
      legend.appendChild(row);
    }
  }
  const hud = document.getElementById("hud");
  function updateHud(f) {
    hud.textContent = "";
    if (F > 1 || doc.timeline) hud.appendChild(el("div", "t", "t = " + times[f].toFixed(2) + " s"));
    for (const r of readouts) {
      const v = r.values[f];
      if (!isFinite(v)) continue;
      const text = Math.abs(v) >= 100 || v === Math.round(v) ? v.toFixed(0) : v.toPrecision(3);
      hud.appendChild(el("div", "val", r.label + " = " + text + (r.unit ? " " + r.unit : "")));
    }
    const tl = doc.timeline;
    if (tl) {
      const t = times[f];
      const active = tl.avoidance.some(([a, b]) => t >= a - 1e-9 && t < b - 1e-9);
      if (active) {
        const b = el("div", "badge", "avoidance active");
        b.style.background = tl.avoidance_color;
        hud.appendChild(b);
      }
      if (failed(f)) {
        const b = el("div", "badge", "FAILED at t = " + tl.failure.t.toFixed(2) + " s");
        b.style.background = tl.failure_color;
        b.title = tl.failure.reason;
        hud.appendChild(b);
        hud.appendChild(el("div", "val", tl.failure.reason.slice(0, 80)));
      }
    }
    hud.hidden = !hud.childNodes.length;
  }
  const views = document.getElementById("views");
  for (const name of Object.keys(VIEWS)) {
    const b = el("button", "", name);
    b.onclick = () => { setView(name); draw(); };
    views.appendChild(b);
  }

  const controls = document.getElementById("controls");
  const PLAY = "\u25b6", PAUSE = "\u275a\u275a";  // this file stays ASCII: any page charset works
  let slider = null, playButton = null;
  function buildControls() {
    if (F < 2) return;
    controls.hidden = false;
    playButton = el("button", "", PLAY);
    playButton.title = "play / pause (space)";
    playButton.onclick = () => setPlaying(!state.playing);
    controls.appendChild(playButton);
    const track = el("div", "track");
    const tl = doc.timeline;
    const T = (tl && tl.duration) || times[F - 1] || 1;
    const reach = tl && tl.traced < T ? tl.traced / T : 1;  // a failed run stops before T
    if (reach < 1) {
      const rest = el("div", "band");
      rest.style.left = 100 * reach + "%";
      rest.style.width = 100 * (1 - reach) + "%";
      rest.style.top = "10px";
      rest.style.background = "#cfd8dc";
      rest.title = "not run: the run failed at " + tl.failure.t.toFixed(2) + " s of " + T + " s";
      track.appendChild(rest);
    }
    if (tl) {
      for (const [a, b] of tl.avoidance) {
        const band = el("div", "band");
        band.style.left = (100 * a) / T + "%";
        band.style.width = Math.max(0.3, (100 * (b - a)) / T) + "%";
        band.style.background = tl.avoidance_color;
        band.title = "avoidance active " + a.toFixed(2) + "\u2013" + b.toFixed(2) + " s";
        track.appendChild(band);
      }
      if (tl.failure) {
        const mark = el("div", "fail");
        mark.style.left = "calc(" + (100 * tl.failure.t) / T + "% - 1px)";
        mark.style.background = tl.failure_color;
        mark.title = "failure at " + tl.failure.t.toFixed(2) + " s: " + tl.failure.reason;
        track.appendChild(mark);
      }
    }
    slider = document.createElement("input");
    slider.type = "range";
    slider.min = 0;
    slider.max = F - 1;
    slider.step = 1;
    slider.value = state.frame;
    slider.setAttribute("aria-label", "time");
    slider.style.width = 100 * reach + "%";
    slider.oninput = () => { setPlaying(false); setFrame(parseInt(slider.value, 10)); };
    track.appendChild(slider);
    controls.appendChild(track);
    const speed = document.createElement("select");
    for (const s of [0.25, 0.5, 1, 2, 4]) {
      const o = el("option", "", s + "\u00d7");
      o.value = s;
      if (s === 1) o.selected = true;
      speed.appendChild(o);
    }
    speed.onchange = () => { state.speed = parseFloat(speed.value); };
    controls.appendChild(speed);
    if (doc.tension) {
      const color = el("button", "", "colour");
      color.title = "cables coloured by tension or by cable";
      color.onclick = () => { state.colorBy = state.colorBy === "tension" ? "cable" : "tension"; buildLegend(); draw(); };
      controls.appendChild(color);
    }
  }
  function setFrame(f) {
    state.frame = Math.max(0, Math.min(F - 1, f));
    state.simTime = times[state.frame];
    if (slider) slider.value = state.frame;
    draw();
  }
  // Playback runs on timers, not requestAnimationFrame: timers also advance under headless
  // Chromium's virtual time (the browser tests), rAF does not.
  const TICK_MS = 1000 / 60;
  function setPlaying(on) {
    if (on && state.frame >= F - 1) setFrame(0);
    state.playing = on && F > 1;
    state.last = null;
    if (playButton) playButton.textContent = state.playing ? PAUSE : PLAY;
    if (state.playing) setTimeout(tick, 0);
    else draw();
  }
  function tick() {
    if (!state.playing) return;
    const now = performance.now();
    if (state.last !== null) state.simTime += (state.speed * (now - state.last)) / 1000;
    state.last = now;
    const f = frameAt(state.simTime);
    if (f !== state.frame) {
      state.frame = f;
      if (slider) slider.value = f;
      draw();
    }
    if (f >= F - 1) setPlaying(false);
    else setTimeout(tick, TICK_MS);
  }

  // ------------------------------------------------------------------ interaction
  let drag = null;
  canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    cam.az -= 0.008 * (e.clientX - drag[0]);
    cam.el = Math.max(-1.55, Math.min(1.55, cam.el + 0.008 * (e.clientY - drag[1])));
    drag = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    cam.zoom = Math.max(0.2, Math.min(20, cam.zoom * Math.exp(-0.0015 * e.deltaY)));
    draw();
  }, { passive: false });
  canvas.addEventListener("dblclick", () => { setView("iso"); draw(); });
  window.addEventListener("keydown", (e) => {
    if (e.key === " ") { e.preventDefault(); setPlaying(!state.playing); }
    else if (e.key === "ArrowRight") { setPlaying(false); setFrame(state.frame + 1); }
    else if (e.key === "ArrowLeft") { setPlaying(false); setFrame(state.frame - 1); }
  });
  window.addEventListener("resize", draw);

  buildLegend();
  buildControls();
  draw();
  if (F > 1 && params.get("play") !== "0") setPlaying(true);
})();
