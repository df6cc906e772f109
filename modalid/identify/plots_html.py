"""The interactive stabilisation diagram of ``modalid fit --plots DIR``: ``stabilisation.html``.

Every pole of the diagram is a point (frequency, model order) whose hover says
its frequency, damping ratio, MPC of its residue vector, order, stability
status, the cluster it belongs to and why that cluster was kept or rejected by
the selection rule (:mod:`modalid.identify.stabilization`, steps 1-7), or why
it belongs to none; the selected poles are marked, the identified natural
frequencies drawn as lines, and the sum of |H| over every FRF of the band sits
behind them on a log axis, as in ``stabilization.png``.  One self-contained
page (plotly.js inlined, offline); written when the plotly package (the
``explore`` extra) is installed.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from modalid.data import FRF_UNITS
from modalid.identify.metrics import mpc
from modalid.identify.rules import AutoRule
from modalid.identify.stabilization import cluster_mpc

STATUS_WORDS = {"o": "new (not stable)", "f": "stable in frequency", "d": "stable in frequency and damping",
                "v": "stable in frequency and vector", "s": "stable in frequency, damping and vector"}
STATUS_STYLE = {"o": ("circle-open", "#aaaaaa"), "f": ("x-thin-open", "#ff7f0e"), "d": ("cross-thin-open", "#1f77b4"),
                "v": ("triangle-up-open", "#9467bd"), "s": ("square-open", "#2ca02c")}


def plotly_available() -> bool:
    import importlib.util
    return importlib.util.find_spec("plotly") is not None


def _rule(settings):
    names = {f.name for f in dataclasses.fields(AutoRule)} - {"levels", "window"}
    return AutoRule(**{k: settings[k] for k in names if k in settings})


def pole_explanations(ident) -> tuple:
    """Per pole of the diagram: its cluster (-1: none) and why it was kept or rejected.

    Returns
    -------
    (ndarray of int (n,), list of str (n,), list of dict)
        The cluster index of every pole into ``selection.all_clusters``, the words,
        and one dict per cluster (``median_hz``, ``orders``, ``mpc``, ``kept``, ``why``).
    """

    d, sel, st = ident.diagram, ident.selection, ident.settings
    rule = _rule(st)
    n = d.frequency_hz.size
    cluster_of = np.full(n, -1)
    sizes = np.array([c.size for c in sel.all_clusters]) if sel.all_clusters else np.zeros(0, int)
    need = max(rule.min_orders, rule.keep_fraction * sizes.max()) if sizes.size else rule.min_orders
    chosen = {tuple(np.asarray(c).tolist()): k for k, c in enumerate(sel.clusters)}
    mode_of = {int(i): k for k, i in enumerate(sel.index)}
    info = []
    for c_idx, c in enumerate(sel.all_clusters):
        c = np.asarray(c)
        cluster_of[c] = c_idx
        med = float(np.median(d.frequency_hz[c]))
        m = cluster_mpc(d, c)
        key = tuple(c.tolist())
        if key in chosen:
            k = chosen[key]
            f = float(ident.natural_frequency_hz[k])
            why = f"kept: mode {k + 1} at {f:.2f} Hz" + (f" ({sel.mode} selection)" if sel.mode == "manual" else "")
            kept = True
        elif sel.mode == "manual":
            why, kept = "rejected: no --modes frequency chose it", False
        elif c.size < need:
            why, kept = f"rejected: spans {c.size} orders, fewer than {need:g} (--min-orders / --keep-fraction)", False
        elif m < rule.min_mpc:
            why, kept = f"rejected: median MPC {m:.3f} below {rule.min_mpc:g} (--min-mpc)", False
        else:
            band = ident.band_hz
            near = [(abs(x - med), r) for x, r in ident.rejected if abs(x - med) <= 0.05 * med]
            if near:
                why = f"rejected by the data check (step 7): {min(near)[1]}"
            elif not band[0] <= med <= band[1]:
                why = f"outside the band {band[0]:g}-{band[1]:g} Hz (a pole of the edge margin, not reported)"
            else:
                why = "rejected by the data check (step 7)"
            kept = False
        info.append({"median_hz": med, "orders": int(c.size), "mpc": m, "kept": kept, "why": why})
    words = []
    for i in range(n):
        c_idx = cluster_of[i]
        if c_idx >= 0:
            ci = info[c_idx]
            w = f"cluster {c_idx + 1} (median {ci['median_hz']:.2f} Hz, {ci['orders']} orders): {ci['why']}"
            if i in mode_of:
                w += "; the selected pole of its mode"
        else:
            z = d.damping_ratio[i]
            if d.status[i] not in rule.levels:
                w = f"in no cluster: not stable enough ({STATUS_WORDS.get(d.status[i], d.status[i])})"
            elif not z > 0:
                w = "in no cluster: not damped (damping ratio <= 0)"
            elif z >= rule.max_damping:
                w = f"in no cluster: damping ratio {z:.3f} at or above {rule.max_damping:g} (--max-damping)"
            else:
                w = "in no cluster: another pole of the same order lies nearer the cluster's median"
        words.append(w)
    return cluster_of, words, info


def stabilisation_figure(ident) -> dict:
    """The plotly figure of the interactive stabilisation diagram, as the dict plotly.js draws (``data``,
    ``layout``): built without plotly's Python classes, whose checks of every property cost more than the
    fit's plots (:func:`page_parts`)."""
    d = ident.diagram
    orders = np.asarray(d.orders, dtype=float)[d.order_index]
    vec = np.asarray(d.vectors)
    pole_mpc = np.where(np.any(vec != 0, axis=1), mpc(vec.T), np.nan) if vec.size else np.full(orders.size, np.nan)
    cluster_of, words, _ = pole_explanations(ident)
    f = ident.residue_fit.frequency_hz
    s = np.abs(ident.frf_set.frf[np.isin(ident.frf_set.frequency_hz, f)]).sum(axis=(1, 2))
    kind = ident.frf_set.frf_kind
    data = [dict(type="scatter", x=f, y=s, yaxis="y2", mode="lines", line=dict(color="#888", width=1),
                 name="sum of |H| over all FRFs", hovertemplate="%{x:.2f} Hz: %{y:.4g}<extra></extra>",
                 meta={"role": "frf"})]
    for code, (symbol, color) in STATUS_STYLE.items():
        m = np.flatnonzero(d.status == code)
        if not m.size:
            continue
        custom = np.column_stack([d.damping_ratio[m] * 100, pole_mpc[m], orders[m], cluster_of[m] + 1, m])
        data.append(dict(
            type="scatter", x=d.frequency_hz[m], y=orders[m], mode="markers", name=STATUS_WORDS[code],
            text=[words[i] for i in m], customdata=custom,
            marker=dict(symbol=symbol, color=color, size=7, line=dict(width=1.2, color=color)),
            hovertemplate=("%{x:.3f} Hz, damping %{customdata[0]:.3f} %, MPC %{customdata[1]:.3f}, order "
                           "%{customdata[2]:.0f}<br>" + STATUS_WORDS[code] + "<br>%{text}<extra></extra>"),
            meta={"role": "poles", "status": code}))
    idx = np.asarray(ident.selection.index, dtype=int)
    data.append(dict(type="scatter", x=d.frequency_hz[idx], y=orders[idx], mode="markers", name="selected",
                     marker=dict(symbol="star", size=14, color="red", line=dict(color="black", width=1)),
                     text=[f"mode {k + 1}: {fn:.3f} Hz, damping {100 * z:.3f} %, MPC {m:.3f}"
                           for k, (fn, z, m) in enumerate(zip(ident.natural_frequency_hz,
                                                              ident.damping_ratio, ident.mpc))],
                     hovertemplate="%{text}<extra>selected</extra>", meta={"role": "selected"}))
    layout = dict(
        title=dict(text=f"Stabilisation diagram ({ident.pole_set.method}): {ident.n_modes} mode(s) in "
                        f"{ident.band_hz[0]:g}-{ident.band_hz[1]:g} Hz"),
        xaxis=dict(title=dict(text="frequency [Hz]"), range=list(ident.band_hz)),
        yaxis=dict(title=dict(text="model order [pole pairs]")),
        yaxis2=dict(title=dict(text=f"sum of |H| [{FRF_UNITS[kind]}] ({kind})"), overlaying="y", side="right",
                    type="log", tickformat=".2g", showgrid=False),
        shapes=_frequency_lines(ident.natural_frequency_hz), hovermode="closest",
        legend=dict(orientation="h", y=-0.15), height=680, margin=dict(l=60, r=80, t=60, b=40),
        plot_bgcolor="white")
    return {"data": data, "layout": layout}


def _frequency_lines(frequency_hz, yref="paper") -> list:
    return [dict(type="line", xref="x", yref=yref, x0=fn, x1=fn, y0=0, y1=1,
                 line=dict(color="black", width=0.8, dash="dot")) for fn in frequency_hz]


def _plain(obj):
    """JSON of what :mod:`json` does not know: arrays as lists (NaN as null), NumPy scalars as numbers."""
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind == "f" and not np.all(np.isfinite(obj)):
            return np.where(np.isfinite(obj), obj, None).tolist()
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"cannot write {type(obj).__name__} into a page")


def plotly_js() -> bytes:
    """plotly.js of the installed plotly package, UTF-8 (inlined: the page opens offline)."""
    from importlib.resources import files
    return (files("plotly") / "package_data" / "plotly.min.js").read_bytes()


def page_parts(figure: dict, div_id: str, title: str = "") -> tuple[bytes, bytes]:
    """``figure`` (a dict of ``data`` and ``layout``, what ``Plotly.newPlot`` takes) as one self-contained page,
    UTF-8, in two parts: the page is ``before + plotly.js + after`` (:func:`page_bytes`; the helper of ``fit
    --plots`` sends the parts, the command adds plotly.js as it writes the file).

    The page is made directly rather than through ``plotly.io.to_html``, whose first call (plotly's imports
    and JSON encoders) costs about as much as drawing a PNG figure; NaN becomes null, as plotly's own encoder
    does, and "</" is escaped so that no text can end the script.
    """
    import json

    def js(obj):
        return json.dumps(obj, default=_plain, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    height = figure.get("layout", {}).get("height")
    style = f"height:{height}px; width:100%;" if height else "height:100vh; width:100%;"
    config = {"displaylogo": False, "responsive": True}
    tail = (f'</script>\n</head>\n<body>\n<div id="{div_id}" class="plotly-graph-div" style="{style}"></div>\n'
            f'<script>Plotly.newPlot("{div_id}", {js(figure.get("data", []))}, {js(figure.get("layout", {}))}, '
            f"{js(config)});</script>\n</body>\n</html>\n")
    return page_head(div_id, title), tail.encode()


def page_head(div_id: str, title: str = "") -> bytes:
    """The part of a page of :func:`page_parts` before plotly.js (it depends on the page's names only)."""
    return (f'<!doctype html>\n<html>\n<head>\n<meta charset="utf-8" />\n<title>{title or div_id}</title>\n'
            "<script>window.PlotlyConfig = {MathJaxConfig: 'local'};</script>\n<script>").encode()


def page_bytes(parts: tuple[bytes, bytes]) -> bytes:
    """The whole page of :func:`page_parts`: plotly.js between its two parts."""
    return parts[0] + plotly_js() + parts[1]


def frf_fit_page(ident) -> dict:
    """The plotly figure of ``frf_fit.html``: every measured FRF (a menu picks it), magnitude |H| on a log axis over
    the phase [deg], measured and synthesised, the natural frequencies as dotted lines.

    Four traces a FRF (``meta``: role "measured" / "synthesised", part "magnitude" / "phase", the pair's index
    into :func:`modalid.identify.plots.frf_fit_pairs`); the first FRF (a driving point when there is one) shows.
    """
    from modalid.identify.plots import frf_fit_pairs
    rf, s = ident.residue_fit, ident.frf_set
    f = rf.frequency_hz
    mask = np.isin(s.frequency_hz, f)
    pairs = frf_fit_pairs(s)
    unit = FRF_UNITS[s.frf_kind]
    data, labels = [], []
    for k, (o, i) in enumerate(pairs):
        drive = " (driving point)" if s.output_point_id[o] == s.input_point_id[i] else ""
        labels.append(f"out {s.output_point_id[o]} / in {s.input_point_id[i]}{drive}, fit error "
                      f"{rf.fit_error[o, i]:.1e}")
        for role, h, style in (("measured", s.frf[mask, o, i], dict(color="#333", width=1.2)),
                               ("synthesised", rf.synthesized[:, o, i], dict(color="#d62728", width=1.2,
                                                                             dash="dash"))):
            for part, y, axis, fmt in (("magnitude", np.abs(h), "y", "%{y:.4g} " + unit),
                                       ("phase", np.degrees(np.angle(h)), "y2", "%{y:.1f} deg")):
                data.append(dict(type="scatter", x=f, y=y, yaxis=axis, mode="lines", line=style, name=role,
                                 legendgroup=role, showlegend=part == "magnitude", visible=k == 0,
                                 hovertemplate=f"%{{x:.2f}} Hz: {fmt}<extra>{role}</extra>",
                                 meta={"role": role, "part": part, "pair": k}))
    n = len(pairs)
    buttons = [dict(label=labels[k], method="update",
                    args=[{"visible": [j // 4 == k for j in range(4 * n)]},
                          {"title.text": f"FRF fit: {labels[k]}"}]) for k in range(n)]
    layout = dict(
        title=dict(text=f"FRF fit: {labels[0]}" if labels else "FRF fit"),
        xaxis=dict(title=dict(text="frequency [Hz]"), range=list(ident.band_hz), anchor="y2"),
        yaxis=dict(title=dict(text=f"|H| [{unit}] ({s.frf_kind})"), type="log", domain=[0.36, 1.0],
                   exponentformat="e"),
        yaxis2=dict(title=dict(text="phase [deg]"), range=[-180, 180], tickvals=[-180, -90, 0, 90, 180],
                    domain=[0.0, 0.3], matches=None),
        shapes=_frequency_lines(ident.natural_frequency_hz),
        updatemenus=[dict(buttons=buttons, direction="down", x=0.0, xanchor="left", y=1.12, yanchor="bottom",
                          showactive=True)],
        hovermode="x unified", height=720, margin=dict(l=70, r=30, t=110, b=50), plot_bgcolor="white",
        legend=dict(orientation="h", x=1.0, xanchor="right", y=1.02, yanchor="bottom"))
    return {"data": data, "layout": layout}


#: the interactive pages of ``modalid fit --plots DIR``: (div id, title) of each
FIT_PAGE_NAMES = {"stabilisation.html": ("stabilisation", "stabilisation diagram"),
                  "frf_fit.html": ("frf_fit", "FRF fits")}


def frf_fit_html(ident) -> tuple[bytes, bytes]:
    """``frf_fit.html`` (:func:`page_parts`): every FRF fit, magnitude and phase (:func:`frf_fit_page`)."""
    return page_parts(frf_fit_page(ident), *FIT_PAGE_NAMES["frf_fit.html"])


def stabilisation_html(ident) -> tuple[bytes, bytes]:
    """``stabilisation.html`` (:func:`page_parts`): the interactive stabilisation diagram."""
    return page_parts(stabilisation_figure(ident), *FIT_PAGE_NAMES["stabilisation.html"])


#: the interactive pages of ``modalid fit --plots DIR`` and the function making each (ident -> page parts)
FIT_PAGES = {"stabilisation.html": stabilisation_html, "frf_fit.html": frf_fit_html}


def write_stabilisation_html(ident, path) -> None:
    """Write the interactive stabilisation diagram (self-contained HTML) to ``path``."""
    with open(path, "wb") as fh:
        fh.write(page_bytes(stabilisation_html(ident)))


def write_frf_fit_html(ident, path) -> None:
    """Write every FRF fit, magnitude and phase (self-contained HTML, :func:`frf_fit_page`) to ``path``."""
    with open(path, "wb") as fh:
        fh.write(page_bytes(frf_fit_html(ident)))
