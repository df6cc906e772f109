// The racket explorer page of `impact explore` (impact/views/explore.py writes it with its data).
// Plain JavaScript over plotly.js; every number comes from the page's JSON (SI units, float32).
"use strict";
(function () {
  const timing = { start_ms: performance.now() };
  const D = JSON.parse(document.getElementById("explore-data").textContent);
  const Q = {};
  D.quantities.forEach(q => { Q[q.key] = q; });

  function f32(s) {
    const bin = atob(s), bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }
  // decode every array once
  D.rackets.forEach(r => {
    r.cl_dx_cm = f32(r.centreline_dx_cm);
    r.speeds.forEach(s => {
      ["values", "lo", "hi", "centreline"].forEach(w => {
        for (const k in s[w]) s[w][k] = f32(s[w][k]);
      });
    });
  });

  timing.decoded_ms = performance.now();
  const state = { q: D.quantities[0].key, s: 0, T: NaN, rule: "", pins: [] };

  // ------------------------------------------------------------------ numbers (as impact.maps)
  function onFace(r, dx_m, y_m) {
    const u = dx_m / r.a_m, v = y_m / r.b_m;
    return u * u + v * v <= 1 + 1e-9;
  }
  function bilinear(r, vals, x_m, y_m) {      // impact.maps.bilinear
    const h = r.step_m;
    const fi = Math.min(Math.max((x_m - r.x0_m) / h, 0), r.nx - 1 - 1e-12);
    const fj = Math.min(Math.max((y_m - r.y0_m) / h, 0), r.ny - 1 - 1e-12);
    const i = Math.floor(fi), j = Math.floor(fj), s = fi - i, t = fj - j;
    const at = (jj, ii) => vals[jj * r.nx + ii];
    return (1 - s) * (1 - t) * at(j, i) + s * (1 - t) * at(j, i + 1) + (1 - s) * t * at(j + 1, i) + s * t * at(j + 1, i + 1);
  }
  function quadrant(u, v) {                   // impact.maps._quadrant_area
    const su = Math.sign(u), sv = Math.sign(v);
    u = Math.min(Math.abs(u), 1); v = Math.min(Math.abs(v), 1);
    const us = Math.sqrt(Math.max(1 - v * v, 0));
    const F = t => 0.5 * (t * Math.sqrt(Math.max(1 - t * t, 0)) + Math.asin(t));
    const g = u <= us ? u * v : v * us + F(u) - F(Math.min(us, u));
    return su * sv * g;
  }
  function subcells(r) {                      // sub-cell centres and their areas inside the ellipse
    if (r.sub) return r.sub;
    const R = D.refine, h = r.step_m / R, nx = (r.nx - 1) * R, ny = (r.ny - 1) * R;
    const G = (i, j) => quadrant((r.x0_m + i * h - r.xc_m) / r.a_m, (r.y0_m + j * h) / r.b_m);
    const xs = [], ys = [], ws = [];
    for (let j = 0; j < ny; j++) for (let i = 0; i < nx; i++) {
      const w = (G(i + 1, j + 1) - G(i, j + 1) - G(i + 1, j) + G(i, j)) * r.a_m * r.b_m;
      if (w > 0) { xs.push(r.x0_m + (i + 0.5) * h); ys.push(r.y0_m + (j + 0.5) * h); ws.push(w); }
    }
    r.sub = { x: xs, y: ys, w: ws };
    return r.sub;
  }
  function reaches(q, T, sense) {             // impact.maps.reaches
    const tol = 1e-12 * Math.abs(T);
    return sense === "above" ? q >= T - tol : Math.abs(q) <= T + tol;
  }
  function sweetArea(r, key, T) {             // impact.maps.sweet_area_m2 [m^2]
    const sub = subcells(r), vals = r.speeds[state.s].values[key], sense = Q[key].sense;
    let a = 0;
    for (let k = 0; k < sub.w.length; k++) {
      if (reaches(bilinear(r, vals, sub.x[k], sub.y[k]), T, sense)) a += sub.w[k];
    }
    return a;
  }
  function atPoint(r, dx_cm, y_cm) {          // every quantity (and interval) at an offset from the head centre
    const dx = dx_cm / 100, y = y_cm / 100, s = r.speeds[state.s];
    if (!onFace(r, dx, y)) return null;
    const x = r.xc_m + dx, out = {};
    D.quantities.forEach(q => {
      const lo = s.lo[q.key], hi = s.hi[q.key];
      out[q.key] = { v: bilinear(r, s.values[q.key], x, y),
                     lo: lo ? bilinear(r, lo, x, y) : null, hi: hi ? bilinear(r, hi, x, y) : null };
    });
    return { x_m: x, y_m: y, q: out };
  }
  function fmt(v, digits) {
    if (v === null || v === undefined || !isFinite(v)) return "\u2013";
    return Number(v).toPrecision(digits || 4);
  }
  function shown(key, v) { return fmt(v * Q[key].scale); }
  function unit(key) { return Q[key].unit ? " " + Q[key].unit : ""; }
  function bracketed(key) { return Q[key].unit ? ` [${Q[key].unit}]` : ""; }
  function relation(key) { return Q[key].sense === "above" ? `${key} \u2265` : `|${key}| \u2264`; }
  function esc(t) { return String(t).replace(/[&<>"]/g, c => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c])); }

  // ------------------------------------------------------------------ thresholds
  const ref = D.rackets.find(r => r.reference);
  function bestOf(r, key) {
    const vals = r.speeds[state.s].values[key], sense = Q[key].sense;
    let best = -Infinity;
    for (const v of vals) if (isFinite(v)) best = Math.max(best, sense === "above" ? v : Math.abs(v));
    return best;
  }
  function defaultThreshold() {              // impact.maps.DEFAULT_FRACTION of the reference's best
    const f = Q[state.q].sense === "above" ? 0.9 : 0.5;
    state.T = f * bestOf(ref, state.q);
    state.rule = `${f} of the reference ${ref.name}'s ${Q[state.q].sense === "above" ? "maximum" : "largest magnitude"} on its face`;
  }
  function fig11Threshold() {                // Kawazoe Fig. 11: the reference's V_B at its head centre
    state.q = "V_B";
    state.T = ref.speeds[state.s].locations.centre.V_B;
    state.rule = `V_B of the reference ${ref.name} at its head centre (Kawazoe, Fig. 11)`;
  }

  // ------------------------------------------------------------------ the maps
  const n = D.rackets.length, gap = 0.04 / n;
  function axisName(k, w) { return w + (k === 0 ? "" : String(k + 1)); }
  function nodes(r) {
    const xs = [], ys = [];
    for (let j = 0; j < r.ny; j++) ys.push(100 * (r.y0_m + j * r.step_m));
    for (let i = 0; i < r.nx; i++) xs.push(100 * (r.x0_m + i * r.step_m - r.xc_m));
    return { across: ys, along: xs };
  }
  function zOf(r, key, abs) {                 // rows = along (x), columns = across (y): the racket upright
    const vals = r.speeds[state.s].values[key], z = [];
    for (let i = 0; i < r.nx; i++) {
      const row = [];
      for (let j = 0; j < r.ny; j++) {
        const v = vals[j * r.nx + i];
        row.push(isFinite(v) ? (abs ? Math.abs(v) : v) * Q[key].scale : null);
      }
      z.push(row);
    }
    return z;
  }
  const SPOT_SYMBOL = { mode1_node: "square-open", centre_of_percussion: "circle-open", max_cor: "triangle-up",
    max_rebound_power: "triangle-down", max_ball_exit_speed: "star", dead_spot_tip: "x", dead_spot_throat: "x" };
  const SPOT_COLOR = { mode1_node: "white", centre_of_percussion: "magenta", max_cor: "cyan", max_rebound_power: "yellow",
    max_ball_exit_speed: "red", dead_spot_tip: "black", dead_spot_throat: "black" };
  function mapTraces() {
    const traces = [], key = state.q, q = Q[key];
    D.rackets.forEach((r, k) => {
      const xa = axisName(k, "x"), ya = axisName(k, "y"), nd = nodes(r);
      traces.push({ type: "heatmap", x: nd.across, y: nd.along, z: zOf(r, key, false), coloraxis: "coloraxis",
        xaxis: xa, yaxis: ya, name: r.name, zsmooth: "fast", meta: { racket: k, role: "map" },
        hovertemplate: `${esc(r.name)}<br>y %{x:.1f} cm, %{y:+.1f} cm from the centre<br>${esc(key)} %{z:.4g}${esc(unit(key))}<extra></extra>` });
      traces.push({ type: "contour", x: nd.across, y: nd.along, z: zOf(r, key, q.sense === "below"), xaxis: xa, yaxis: ya,
        autocontour: false, contours: { start: state.T * q.scale, end: state.T * q.scale, size: 1, coloring: "none" },
        line: { color: "white", width: 2.5 }, showscale: false, hoverinfo: "skip", name: "sweet area", showlegend: false,
        meta: { racket: k, role: "sweet" } });
      const sp = r.speeds[state.s].spots.filter(s => s.found && onFace(r, s.dx_cm / 100, s.y_cm / 100));
      traces.push({ type: "scatter", mode: "markers", x: sp.map(s => s.y_cm), y: sp.map(s => s.dx_cm), xaxis: xa, yaxis: ya,
        marker: { symbol: sp.map(s => SPOT_SYMBOL[s.key] || "circle"), size: 12, color: sp.map(s => SPOT_COLOR[s.key] || "white"),
                  line: { color: "black", width: 1 } },
        text: sp.map(s => esc(s.text)), hovertemplate: "%{text}<extra></extra>", showlegend: false,
        meta: { racket: k, role: "spots" } });
      traces.push({ type: "scatter", mode: "markers", x: [], y: [], xaxis: xa, yaxis: ya, hoverinfo: "skip",
        marker: { symbol: "cross-thin-open", size: 16, line: { color: "red", width: 2 } }, showlegend: false,
        meta: { racket: k, role: "cursor" } });
    });
    return traces;
  }
  function mapLayout() {
    const key = state.q, q = Q[key], layout = {
      margin: { l: 50, r: 20, t: 60, b: 50 }, showlegend: false, hovermode: "closest", plot_bgcolor: "white",
      coloraxis: { colorscale: "Viridis", colorbar: { title: { text: q.label + bracketed(key), side: "right" } } },
      annotations: [], shapes: [] };
    let lo = Infinity, hi = -Infinity, amax = 0, bmax = 0;
    D.rackets.forEach(r => {
      for (const v of r.speeds[state.s].values[key]) if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      amax = Math.max(amax, r.a_m); bmax = Math.max(bmax, r.b_m);
    });
    if (isFinite(lo) && hi > lo) { layout.coloraxis.cmin = lo * q.scale; layout.coloraxis.cmax = hi * q.scale; }
    D.rackets.forEach((r, k) => {
      const xa = axisName(k, "xaxis"), ya = axisName(k, "yaxis");
      layout[xa] = { domain: [k / n + gap, (k + 1) / n - gap], range: [-100 * bmax - 1, 100 * bmax + 1],
        title: { text: "across [cm]" }, zeroline: false, anchor: axisName(k, "y") };
      layout[ya] = { range: [-100 * amax - 1, 100 * amax + 1], scaleanchor: axisName(k, "x"), zeroline: false,
        showticklabels: k === 0,
        anchor: axisName(k, "x"), title: { text: k === 0 ? "along, from the head centre [cm]" : "" } };
      // white outside the head ellipse (the grid's outer nodes are evaluated on its rim), the rim drawn
      const big = 100, ell = [];
      for (let d = 0; d <= 360; d += 4) {
        const t = d * Math.PI / 180;
        ell.push(`${d ? "L" : "M"}${(100 * r.b_m * Math.sin(t)).toFixed(3)},${(100 * r.a_m * Math.cos(t)).toFixed(3)}`);
      }
      layout.shapes.push({ type: "path", xref: axisName(k, "x"), yref: axisName(k, "y"), layer: "above",
        path: `M${-big},${-big}L${big},${-big}L${big},${big}L${-big},${big}Z${ell.join("")}Z`, fillrule: "evenodd",
        fillcolor: "white", line: { color: "#333", width: 2 } });
      const area = sweetArea(r, key, state.T);
      layout.annotations.push({ text: `<b>${esc(r.name)}</b>${r.reference ? " (reference)" : ""}<br>sweet area ${(area * 1e4).toFixed(1)} cm\u00b2`,
        xref: "paper", yref: "paper", x: (k + 0.5) / n, y: 1.0, yanchor: "bottom", showarrow: false });
    });
    return layout;
  }

  // ------------------------------------------------------------------ centreline and sweet areas (Figs. 9-11)
  function centrelineTraces() {
    const key = state.q;
    return D.rackets.map(r => ({
      type: "scatter", mode: "lines", name: r.name + (r.reference ? " (reference)" : ""), x: Array.from(r.cl_dx_cm),
      y: Array.from(r.speeds[state.s].centreline[key]).map(v => isFinite(v) ? v * Q[key].scale : null),
      line: { width: r.reference ? 3 : 2, dash: r.reference ? "dash" : "solid" },
      hovertemplate: `${esc(r.name)}: %{y:.4g}${esc(unit(key))} at %{x:+.1f} cm<extra></extra>`,
    }));
  }
  function centrelineLayout(cursor) {
    const key = state.q;
    const shapes = cursor === undefined ? [] : [{ type: "line", xref: "x", yref: "paper", x0: cursor, x1: cursor, y0: 0, y1: 1,
      line: { color: "red", width: 1.5, dash: "dot" } }];
    return { margin: { l: 60, r: 20, t: 30, b: 50 }, hovermode: "x unified", shapes: shapes,
      xaxis: { title: { text: "along the long axis from the head centre [cm] (+ toward the tip)" } },
      yaxis: { title: { text: Q[key].label + bracketed(key) } }, legend: { orientation: "h", y: 1.12 } };
  }
  function areaRows() {
    const key = state.q, aref = sweetArea(ref, key, state.T);
    return D.rackets.map(r => {
      const a = sweetArea(r, key, state.T), face = Math.PI * r.a_m * r.b_m;
      return { name: r.name, reference: r.reference, area: a, share: a / face, ratio: aref > 0 ? a / aref : NaN };
    });
  }
  function drawAreas() {
    const rows = areaRows(), key = state.q;
    Plotly.react("areas", [{ type: "bar", x: rows.map(r => r.name), y: rows.map(r => r.area * 1e4),
      marker: { color: rows.map(r => r.reference ? "#888" : "#3a7") },
      text: rows.map(r => `${(r.area * 1e4).toFixed(1)} cm\u00b2, ${fmt(r.ratio, 3)} \u00d7 reference`), textposition: "auto",
      hovertemplate: "%{x}: %{text}<extra></extra>" }],
      { margin: { l: 60, r: 20, t: 30, b: 50 }, yaxis: { title: { text: "sweet area [cm\u00b2]" } },
        title: { text: `where ${relation(key)} ${shown(key, state.T)}${unit(key)}`, font: { size: 13 } } },
      { displaylogo: false, responsive: true });
    document.getElementById("areas-table").innerHTML = "<table><tr><th class=text>racket</th><th>sweet area</th><th>share of the face</th>" +
      "<th>ratio to the reference</th></tr>" + rows.map(r => `<tr class="${r.reference ? "ref" : ""}" data-racket="${esc(r.name)}" data-area-m2="${r.area}">` +
      `<td class=text>${esc(r.name)}${r.reference ? " (reference)" : ""}</td><td>${(r.area * 1e4).toFixed(1)} cm\u00b2</td>` +
      `<td>${(100 * r.share).toFixed(1)} %</td><td>${fmt(r.ratio, 4)}</td></tr>`).join("") + "</table>";
  }

  // ------------------------------------------------------------------ the table at a point
  function pointTable(dx_cm, y_cm, id) {
    let h = `<table id="${id}-table" data-dx-cm="${dx_cm}" data-y-cm="${y_cm}"><tr><th class=text>quantity</th>`;
    const at = D.rackets.map(r => atPoint(r, dx_cm, y_cm));
    D.rackets.forEach((r, k) => {
      const p = at[k];
      h += `<th>${esc(r.name)}${p ? `<br><span class=small>x ${(100 * p.x_m).toFixed(1)} cm from the butt</span>` : ""}</th>`;
    });
    h += "</tr>";
    D.quantities.forEach(q => {
      h += `<tr><td class=text>${esc(q.label)}${esc(bracketed(q.key))}</td>`;
      D.rackets.forEach((r, k) => {
        const p = at[k];
        if (!p) { h += `<td class=missing data-racket="${esc(r.name)}" data-quantity="${esc(q.key)}">off the face</td>`; return; }
        const c = p.q[q.key];
        const iv = c.lo !== null && isFinite(c.lo) ? ` <span class=small>(${shown(q.key, c.lo)} to ${shown(q.key, c.hi)})</span>` : "";
        h += `<td data-racket="${esc(r.name)}" data-quantity="${esc(q.key)}" data-value="${c.v}" data-x-m="${p.x_m}" data-y-m="${p.y_m}"` +
             `${c.lo !== null ? ` data-lo="${c.lo}" data-hi="${c.hi}"` : ""}>${shown(q.key, c.v)}${iv}</td>`;
      });
      h += "</tr>";
    });
    return h + "</table>";
  }
  function showPoint(dx_cm, y_cm) {
    const ivs = D.rackets.filter(r => r.confidence).map(r => `${esc(r.name)}: ${100 * r.confidence} % intervals from ${r.n_replicas} bootstrap replicas`);
    document.getElementById("hover").innerHTML = `<p>at ${dx_cm >= 0 ? "+" : ""}${dx_cm.toFixed(2)} cm along, ${y_cm.toFixed(2)} cm across ` +
      `from each racket's head centre, ball ${D.speeds[state.s]} m/s</p>` + pointTable(dx_cm, y_cm, "hover") +
      (ivs.length ? `<p class=small>${ivs.join("; ")}</p>` : "");
    const upd = { x: [], y: [] }, idx = [];
    document.getElementById("maps").data.forEach((t, i) => { if (t.meta && t.meta.role === "cursor") { idx.push(i); upd.x.push([y_cm]); upd.y.push([dx_cm]); } });
    Plotly.restyle("maps", upd, idx);
    Plotly.relayout("centreline", { shapes: centrelineLayout(dx_cm).shapes });
  }
  function drawPins() {
    const el = document.getElementById("pinned");
    if (!state.pins.length) { el.innerHTML = '<p class="small">click a map to pin a point</p>'; return; }
    el.innerHTML = state.pins.map((p, k) => `<h3>point ${k + 1}: ${p.dx_cm >= 0 ? "+" : ""}${p.dx_cm.toFixed(2)} cm along, ` +
      `${p.y_cm.toFixed(2)} cm across (ball ${D.speeds[state.s]} m/s)</h3>` + pointTable(p.dx_cm, p.y_cm, "pin-" + (k + 1))).join("");
  }
  function drawSpots() {                     // one row per spot, one column per racket
    const keys = [];
    D.rackets.forEach(r => r.speeds[state.s].spots.forEach(s => { if (!keys.some(k => k.key === s.key)) keys.push(s); }));
    let h = "<table><tr><th class=text>sweet spot</th>" + D.rackets.map(r => `<th>${esc(r.name)}</th>`).join("") + "</tr>";
    keys.forEach(k => {
      h += `<tr><td class=text>${esc(k.name)}</td>`;
      D.rackets.forEach(r => {
        const s = r.speeds[state.s].spots.filter(t => t.key === k.key);
        h += "<td>" + (s.length ? s.map(t => t.found ? `<span title="${esc(t.text)}">${(100 * t.x_m).toFixed(1)} cm` +
          `${Math.abs(t.y_cm) > 0.05 ? `, y ${t.y_cm.toFixed(1)}` : ""}</span>` : `<span class=small title="${esc(t.note)}">none</span>`).join("<br>") : "\u2013") + "</td>";
      });
      h += "</tr>";
    });
    document.getElementById("spots").innerHTML = h + "</table><p class=small>x from the butt; hover a cell for how the " +
      "spot was found.</p>";
  }
  function drawNotes() {
    const notes = ["The same point on different rackets is the same offset from each racket's own head centre; " +
      "values between the grid nodes are bilinear interpolations of the nodes' predictions.",
      "Sweet area: the share of the head ellipse where the quantity reaches the threshold (impact map's rule, " +
      "4 \u00d7 4 sub-cells per grid cell, exact cell areas), on this page's " +
      `${(1000 * D.rackets[0].step_m).toFixed(1)} mm grid (impact explore --grid-step-m); impact map and compare ` +
      `use ${(1000 * D.map_step_m).toFixed(1)} mm by default, and a small area differs between the two grids by ` +
      "about a grid cell's worth."];
    D.rackets.forEach(r => {
      const f = r.speeds[state.s].flags;
      for (const w in f) if (f[w]) notes.push(`${r.name}: ${w} at ${f[w]} grid node(s)`);
      r.notes.forEach(t => notes.push(`${r.name}: ${t}`));
    });
    document.getElementById("notes").innerHTML = notes.map(t => `<li>${esc(t)}</li>`).join("");
  }

  // ------------------------------------------------------------------ wiring
  function controls() {
    const q = Q[state.q];
    document.getElementById("quantity").value = state.q;
    document.getElementById("speed").value = String(state.s);
    document.getElementById("sense").textContent = relation(q.key);
    document.getElementById("unit").textContent = q.unit;
    document.getElementById("threshold").value = fmt(state.T * q.scale, 5);
    document.getElementById("rule").textContent = state.rule;
  }
  function draw() {
    controls();
    const t = performance.now();
    Plotly.react("maps", mapTraces(), mapLayout(), { displaylogo: false, responsive: true });
    timing.maps_ms = performance.now() - t;
    Plotly.react("centreline", centrelineTraces(), centrelineLayout(), { displaylogo: false, responsive: true });
    drawAreas(); drawSpots(); drawPins(); drawNotes();
    document.body.dataset.quantity = state.q;
    document.body.dataset.speed = String(state.s);
  }
  const qs = document.getElementById("quantity");
  D.quantities.forEach(q => { const o = document.createElement("option"); o.value = q.key; o.textContent = `${q.key}: ${q.label}`; qs.appendChild(o); });
  const ss = document.getElementById("speed");
  D.speeds.forEach((v, k) => { const o = document.createElement("option"); o.value = String(k); o.textContent = `${v} m/s (${(3.6 * v).toFixed(0)} km/h)`; ss.appendChild(o); });
  qs.addEventListener("change", () => { state.q = qs.value; defaultThreshold(); draw(); });
  ss.addEventListener("change", () => { state.s = Number(ss.value); if (state.rule.includes("Fig. 11")) fig11Threshold(); else defaultThreshold(); draw(); });
  document.getElementById("threshold").addEventListener("change", e => {
    const v = Number(e.target.value);
    if (isFinite(v)) { state.T = v / Q[state.q].scale; state.rule = "set by hand"; draw(); }
  });
  document.getElementById("default-threshold").addEventListener("click", () => { defaultThreshold(); draw(); });
  document.getElementById("fig11-threshold").addEventListener("click", () => { fig11Threshold(); draw(); });
  document.getElementById("clear-pins").addEventListener("click", () => { state.pins = []; drawPins(); });

  fig11Threshold();
  draw();
  timing.drawn_ms = performance.now();
  const maps = document.getElementById("maps");
  function mapPoint(ev) {
    const p = ev.points && ev.points.find(pt => pt.data.meta && pt.data.meta.role === "map");
    return p ? { dx_cm: p.y, y_cm: p.x } : null;
  }
  maps.on("plotly_hover", ev => { const p = mapPoint(ev); if (p) showPoint(p.dx_cm, p.y_cm); });
  maps.on("plotly_click", ev => { const p = mapPoint(ev); if (p) { state.pins.push(p); drawPins(); } });
  document.getElementById("centreline").on("plotly_hover", ev => {
    if (ev.points && ev.points.length) showPoint(ev.points[0].x, 0);
  });
  showPoint(0, 0);                 // the head centres, until the pointer moves
  window.EXPLORER = { timing: timing, data: D, state: state, atPoint: atPoint, sweetArea: sweetArea, draw: draw, showPoint: showPoint };
  document.body.dataset.ready = "yes";
})();
