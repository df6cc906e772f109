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


def stabilisation_figure(ident):
    """The plotly Figure of the interactive stabilisation diagram."""
    import plotly.graph_objects as go

    d = ident.diagram
    orders = np.asarray(d.orders, dtype=float)[d.order_index]
    vec = np.asarray(d.vectors)
    pole_mpc = np.where(np.any(vec != 0, axis=1), mpc(vec.T), np.nan) if vec.size else np.full(orders.size, np.nan)
    cluster_of, words, _ = pole_explanations(ident)
    fig = go.Figure()
    f = ident.residue_fit.frequency_hz
    s = np.abs(ident.frf_set.frf[np.isin(ident.frf_set.frequency_hz, f)]).sum(axis=(1, 2))
    kind = ident.frf_set.frf_kind
    fig.add_trace(go.Scatter(x=f, y=s, yaxis="y2", mode="lines", line=dict(color="#888", width=1),
                             name="sum of |H| over all FRFs", hovertemplate="%{x:.2f} Hz: %{y:.4g}<extra></extra>",
                             meta={"role": "frf"}))
    for code, (symbol, color) in STATUS_STYLE.items():
        m = np.flatnonzero(d.status == code)
        if not m.size:
            continue
        custom = np.column_stack([d.damping_ratio[m] * 100, pole_mpc[m], orders[m], cluster_of[m] + 1, m]).tolist()
        text = [words[i] for i in m]
        fig.add_trace(go.Scatter(
            x=d.frequency_hz[m], y=orders[m], mode="markers", name=STATUS_WORDS[code], text=text, customdata=custom,
            marker=dict(symbol=symbol, color=color, size=7, line=dict(width=1.2, color=color)),
            hovertemplate=("%{x:.3f} Hz, damping %{customdata[0]:.3f} %, MPC %{customdata[1]:.3f}, order "
                           "%{customdata[2]:.0f}<br>" + STATUS_WORDS[code] + "<br>%{text}<extra></extra>"),
            meta={"role": "poles", "status": code}))
    idx = np.asarray(ident.selection.index, dtype=int)
    fig.add_trace(go.Scatter(x=d.frequency_hz[idx], y=orders[idx], mode="markers", name="selected",
                             marker=dict(symbol="star", size=14, color="red", line=dict(color="black", width=1)),
                             text=[f"mode {k + 1}: {fn:.3f} Hz, damping {100 * z:.3f} %, MPC {m:.3f}"
                                   for k, (fn, z, m) in enumerate(zip(ident.natural_frequency_hz,
                                                                      ident.damping_ratio, ident.mpc))],
                             hovertemplate="%{text}<extra>selected</extra>", meta={"role": "selected"}))
    shapes = [dict(type="line", xref="x", yref="paper", x0=fn, x1=fn, y0=0, y1=1,
                   line=dict(color="black", width=0.8, dash="dot")) for fn in ident.natural_frequency_hz]
    fig.update_layout(
        title=f"Stabilisation diagram ({ident.pole_set.method}): {ident.n_modes} mode(s) in "
              f"{ident.band_hz[0]:g}-{ident.band_hz[1]:g} Hz",
        xaxis=dict(title="frequency [Hz]", range=list(ident.band_hz)),
        yaxis=dict(title="model order [pole pairs]"),
        yaxis2=dict(title=f"sum of |H| [{FRF_UNITS[kind]}] ({kind})", overlaying="y", side="right", type="log", tickformat=".2g",
                    showgrid=False),
        shapes=shapes, hovermode="closest", legend=dict(orientation="h", y=-0.15), height=680,
        margin=dict(l=60, r=80, t=60, b=40), plot_bgcolor="white")
    return fig


def write_stabilisation_html(ident, path) -> None:
    """Write the interactive stabilisation diagram (self-contained HTML) to ``path``."""
    fig = stabilisation_figure(ident)
    text = fig.to_html(include_plotlyjs=True, full_html=True, div_id="stabilisation",
                       config={"displaylogo": False, "responsive": True})
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
