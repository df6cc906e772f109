"""The page of ``impact explore``: one self-contained HTML file, plotly.js inlined, offline.

The numbers of :func:`impact.analysis.explore_data.explore_data` are written
into the page as float32 arrays (base64, one grid per racket shared by every
quantity and ball speed) beside the page's own script (``explore.js`` next to
this module), which draws with plotly.js: the face maps of the quantity chosen
from the menu with one colour scale, the sweet area's contour at the threshold
the user sets and its area (computed in the page as :func:`impact.analysis.maps.sweet_area_m2`
does: bilinear values at the centres of 4 x 4 sub-cells per grid cell, each
weighted by the exact area of its intersection with the head ellipse), the
sweet spots, the centreline curves (Kawazoe, Figs. 9-10) and the sweet areas
against the reference (Fig. 11).

Plotly, not Bokeh: the plotly Python package ships the whole plotly.js bundle
(``plotly.offline.get_plotlyjs()``), so the page needs no network and no other
file; its heatmap, contour and scatter traces, hover and click events and
scripted hovers (``Plotly.Fx.hover``, which the browser tests drive) cover the
page with a few hundred lines of plain JavaScript, where a standalone Bokeh page
links its plots through CustomJS callbacks written as strings inside Python.
"""
from __future__ import annotations

import base64
import datetime
import json
from pathlib import Path

import numpy as np
from impact.defaults import DEFAULT_MAP_STEP_M
from impact.analysis.explore_data import QUANTITIES
from impact.views import html
from modalid import __version__
from modalid.errors import InputError

EXTRA = "explore"
REFINE = 4          # sub-cells per grid step of the page's sweet area (impact.analysis.maps.DEFAULT_REFINE)


def require_plotly():
    """The plotly package, or a one-line refusal naming the extra that brings it."""
    try:
        import plotly.offline
    except ImportError:
        raise InputError(f"needs the plotly package: pip install 'modalid-impact[{EXTRA}]'",
                         place="impact explore") from None
    return plotly.offline


def f32(values) -> str:
    """Base64 of the values as little-endian float32 (NaN where there is no value)."""
    a = np.asarray(values, dtype="<f4").ravel()
    return base64.b64encode(a.tobytes()).decode("ascii")


def _spot(s, xc):
    return {"key": s.key, "name": s.name, "found": bool(s.found), "x_m": s.x_m if s.found else None,
            "dx_cm": 100 * (s.x_m - xc) if s.found else None, "y_cm": 100 * s.y_m if s.found else None,
            "value": s.value if np.isfinite(s.value) else None, "unit": s.unit, "note": s.note,
            "text": s.describe()}


def page_data(data) -> dict:
    """The JSON the page's script reads (see ``explore.js``)."""

    rackets = []
    for r in data.rackets:
        g, p = r.grid, r.properties
        xc = g.center_x_m
        speeds = []
        for sd in r.speeds:
            speeds.append({
                "values": {k: f32(v) for k, v in sd.values.items()},
                "lo": {k: f32(v) for k, v in sd.lo.items()}, "hi": {k: f32(v) for k, v in sd.hi.items()},
                "centreline": {k: f32(v) for k, v in sd.centreline.items()},
                "locations": sd.locations, "spots": [_spot(s, xc) for s in sd.spots], "flags": sd.flags,
            })
        rackets.append({
            "name": r.name, "reference": r.reference, "x0_m": float(g.x_m[0]), "y0_m": float(g.y_m[0]),
            "step_m": g.step_m, "nx": int(g.x_m.size), "ny": int(g.y_m.size), "xc_m": xc,
            "a_m": g.semi_axis_long_m, "b_m": g.semi_axis_cross_m, "grip_m": p.grip_axis_from_butt_m,
            "length_m": p.length_m, "mass_kg": p.mass_kg,
            "centreline_dx_cm": f32(100 * (r.speeds[0].centreline_x_m - xc)),
            "confidence": r.confidence, "n_replicas": r.n_replicas, "notes": list(r.notes), "speeds": speeds,
        })
    grip = {r.name: r.properties.grip_axis_from_butt_m for r in data.rackets}
    ref_grip = grip[data.reference]
    return {
        "quantities": [{"key": q.key, "label": q.label, "unit": q.unit, "scale": q.scale, "sense": q.sense}
                       for q in QUANTITIES],
        "speeds": list(data.ball_speeds_m_per_s),
        "conditions": [html.conditions_text(c, ref_grip) for c in data.conditions],
        "reference": data.reference, "refine": REFINE, "rackets": rackets,
        "map_step_m": DEFAULT_MAP_STEP_M,
    }


def _json(obj) -> str:
    """JSON safe inside a <script> element (no ``</``, NaN written as null)."""
    def clean(o):
        if isinstance(o, float):
            return o if np.isfinite(o) else None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        if isinstance(o, np.generic):
            return clean(o.item())
        return o
    return json.dumps(clean(obj), separators=(",", ":"), allow_nan=False).replace("</", "<\\/")


_STYLE_EXTRA = """
.controls { display: flex; flex-wrap: wrap; gap: 1.2em; align-items: center; background: #f5f5f5;
            padding: 0.6em 1em; border: 1px solid #ddd; position: sticky; top: 0; z-index: 10; }
.controls label { font-weight: 600; } .controls input { width: 7em; }
#maps { width: 100%; height: 640px; } #centreline, #areas { width: 100%; height: 380px; }
#hover td.missing { color: #999; } tr.ref td.text:first-child { font-weight: 600; }
.cols { display: grid; grid-template-columns: minmax(0, 3fr) minmax(0, 2fr); gap: 1em; }
.noscript { color: #a00; }
"""


def explore_page(data, title="Racket explorer") -> str:
    """The whole page (HTML text) of :class:`impact.analysis.explore_data.ExploreData`."""

    po = require_plotly()
    script = (Path(__file__).with_name("explore.js")).read_text(encoding="utf-8")
    names = ", ".join(html.escape(r.name) for r in data.rackets)
    stamp = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    common = conditions_words(data)
    speeds = ", ".join(html.speed(v, 3) for v in data.ball_speeds_m_per_s)
    body = f"""
<h1>{html.escape(title)}</h1>
<p>Rackets: {names}; reference: {html.escape(data.reference)}. Predicted (Kawazoe's method unless stated) at
the conditions: <b>{html.escape(common)}</b>; ball speed{"s" if len(data.ball_speeds_m_per_s) > 1 else ""}
{speeds} (chosen below).</p>
<noscript><p class="noscript">This page needs JavaScript.</p></noscript>
<div class="controls">
 <span><label for="quantity">quantity</label> <select id="quantity"></select></span>
 <span><label for="speed">ball speed</label> <select id="speed"></select></span>
 <span><label for="threshold">sweet area where</label> <span id="sense"></span>
   <input id="threshold" type="number" step="any"> <span id="unit"></span></span>
 <button id="default-threshold" type="button">default threshold</button>
 <button id="fig11-threshold" type="button">Kawazoe Fig. 11 threshold</button>
 <span id="rule" class="small"></span>
</div>
<h2>Face maps</h2>
<p class="small">Every racket at the same offset from its own head centre (vertical: along the long axis,
+ toward the tip; horizontal: across the face), in cm. The white line bounds the sweet area; the markers are the
sweet spots. Hover to read every quantity of every racket at that point; click to pin it in the table below.</p>
<div id="maps"></div>
<p class="small">Sweet spots: \u2605 maximum V_B, \u25b2 maximum e_r, \u25bc maximum e, \u25a1 node of mode 1,
\u25cb centre of percussion about the grip axis, \u2716 dead spot (e = 0); a red cross follows the pointer.</p>
<div class="cols"><div><h2>At the point</h2><div id="hover"><p class="small">hover over a map or the
centreline plot</p></div></div>
<div><h2>Sweet spots</h2><div id="spots"></div></div></div>
<h2>Pinned points</h2><div id="pinned"><p class="small">click a map to pin a point</p></div>
<button id="clear-pins" type="button">clear the pinned points</button>
<h2>Along the centreline (Kawazoe Figs. 9 and 10)</h2><div id="centreline"></div>
<h2>Sweet areas against the reference (Kawazoe Fig. 11)</h2><div id="areas"></div><div id="areas-table"></div>
<h2>Notes</h2><ul id="notes"></ul>
<p class="small">Written by impact explore (modalid-impact {html.escape(__version__)}) at {stamp.isoformat()};
plotly.js inlined, no network needed. Values are computed in SI units and shown in display units.</p>
"""
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{html._STYLE}{_STYLE_EXTRA}</style>\n"
            f"<script>{po.get_plotlyjs()}</script>\n</head><body>{body}\n"
            f"<script id=\"explore-data\" type=\"application/json\">{_json(page_data(data))}</script>\n"
            f"<script>{script}</script>\n</body></html>\n")


def conditions_words(data) -> str:
    """The conditions common to every ball speed, in words (the ball's speed left out)."""
    ref = next(r for r in data.rackets if r.name == data.reference)
    text = html.conditions_text(data.conditions[0], ref.properties.grip_axis_from_butt_m)
    return text.split("; ", 1)[1] if "; " in text else text
