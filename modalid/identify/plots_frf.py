"""The FRF-fit page of ``modalid fit --plots DIR``: ``frf_fit.png``.

One page, whatever the number of FRFs (docs/identification_plots.rst):

* on top, a driving point and the worst fit in full (:data:`DETAIL_PANELS`) -- magnitude
  |H| [unit of the FRF kind] on a log axis over the phase [deg], measured and synthesised;
* below, every measured FRF as a small multiple: |H| measured and synthesised on a log
  scale, each cell its own range (its decades written in the cell), the natural
  frequencies as faint lines, the pair (output/input), its fit error and the cell's range
  as the cell's label.

The small multiples share one axes and are drawn as two line collections (measured,
synthesised), so the page costs about the same for 16 FRFs as for 100; the phase of every
FRF is in ``frf_fit.html`` (:mod:`modalid.identify.plots_html`).
"""
from __future__ import annotations

import numpy as np

from modalid.data import FRF_UNITS
from modalid.identify.plots import frf_fit_pairs, plot_frf_fit

#: FRFs drawn in full on top of the page: a driving point first, then the worst fits
DETAIL_PANELS = 2
#: fraction of a cell (width, height) the curves of a small multiple fill; the rest is margin and label
CELL_X, CELL_Y = (0.04, 0.96), (0.06, 0.72)


def detail_pairs(frf_set, fit_error, pairs) -> list[tuple[int, int]]:
    """The pairs drawn in full: the first driving point then the worst fits, :data:`DETAIL_PANELS` in all."""
    s = frf_set
    driving = [(o, i) for o, i in pairs if s.output_point_id[o] == s.input_point_id[i]][:1]
    err = np.array([fit_error[o, i] for o, i in pairs], dtype=float)
    worst = [pairs[k] for k in np.argsort(-np.nan_to_num(err, nan=-np.inf), kind="stable")]
    out = list(driving)
    for p in worst:
        if len(out) >= min(DETAIL_PANELS, len(pairs)):
            break
        if p not in out:
            out.append(p)
    return out


def grid_shape(n: int) -> tuple[int, int]:
    """(rows, columns) of the small multiples of ``n`` FRFs: about twice as many columns as rows."""
    nc = max(1, min(n, int(round(np.sqrt(2.0 * n)))))
    return int(np.ceil(n / nc)), nc


def cell_ranges(ident, pairs) -> np.ndarray:
    """(n, 2) log10 |H| range (low, high) of each pair's cell: the measured FRF over the band, padded 5 %."""
    rf, s = ident.residue_fit, ident.frf_set
    mask = np.isin(s.frequency_hz, rf.frequency_hz)
    out = np.empty((len(pairs), 2))
    for k, (o, i) in enumerate(pairs):
        m = np.abs(s.frf[mask, o, i])
        lg = np.log10(m[m > 0]) if np.any(m > 0) else np.zeros(1)
        lo, hi = float(lg.min()), float(lg.max())
        pad = 0.05 * (hi - lo) if hi > lo else 0.5
        out[k] = lo - pad, hi + pad
    return out


def cell_curves(frequency_hz, magnitude, k, nc, band_hz, log_range) -> np.ndarray:
    """(n_freq, 2) points of one curve in the small-multiple axes: cell ``k`` of a grid of ``nc`` columns.

    Cell k spans x in [k % nc, k % nc + 1] and y in [-(k // nc) - 1, -(k // nc)] (row 0 on top);
    the band maps onto :data:`CELL_X`, ``log_range`` of log10 |H| onto :data:`CELL_Y` (clipped to it).
    """
    col, row = k % nc, k // nc
    f0, f1 = band_hz
    x = col + CELL_X[0] + (CELL_X[1] - CELL_X[0]) * (np.asarray(frequency_hz, float) - f0) / (f1 - f0)
    with np.errstate(divide="ignore"):
        lg = np.log10(np.abs(magnitude))
    lo, hi = log_range
    u = np.clip((np.nan_to_num(lg, neginf=lo) - lo) / (hi - lo), 0.0, 1.0)
    y = -row - 1 + CELL_Y[0] + (CELL_Y[1] - CELL_Y[0]) * u
    return np.column_stack([x, y])


def _detail(fig, spec, ident, pair, label):
    inner = spec.subgridspec(2, 1, height_ratios=(2.2, 1.0), hspace=0.08)
    ax = fig.add_subplot(inner[0])
    pax = fig.add_subplot(inner[1], sharex=ax)
    plot_frf_fit(ident, *pair, ax, phase_ax=pax, legend=False)
    ax.set_title(f"{label}: {ax.get_title()}", fontsize=9)
    ax.vlines(ident.natural_frequency_hz, 0, 1, transform=ax.get_xaxis_transform(), color="0.6", lw=0.6, ls=":")
    return ax


def small_multiples(ax, ident, pairs, highlight=()):
    """Every pair of ``pairs`` as one cell of ``ax`` (:func:`cell_curves`): two line collections and one label
    per cell.  Returns (measured, synthesised) collections."""
    from matplotlib.collections import LineCollection, PolyCollection
    rf, s = ident.residue_fit, ident.frf_set
    mask = np.isin(s.frequency_hz, rf.frequency_hz)
    f = rf.frequency_hz
    nr, nc = grid_shape(len(pairs))
    ranges = cell_ranges(ident, pairs)
    meas = [cell_curves(f, s.frf[mask, o, i], k, nc, ident.band_hz, ranges[k]) for k, (o, i) in enumerate(pairs)]
    synth = [cell_curves(f, rf.synthesized[:, o, i], k, nc, ident.band_hz, ranges[k])
             for k, (o, i) in enumerate(pairs)]
    cols, rows = np.arange(len(pairs)) % nc, np.arange(len(pairs)) // nc
    boxes = [[(c + 0.01, -r - 0.99), (c + 0.99, -r - 0.99), (c + 0.99, -r - 0.01), (c + 0.01, -r - 0.01)]
             for c, r in zip(cols, rows)]
    face = ["#fff4e0" if p in highlight else "white" for p in pairs]
    ax.add_collection(PolyCollection(boxes, facecolors=face, edgecolors="0.75", linewidths=0.6))
    fx = CELL_X[0] + (CELL_X[1] - CELL_X[0]) * (np.asarray(ident.natural_frequency_hz) - ident.band_hz[0]) \
        / (ident.band_hz[1] - ident.band_hz[0])
    ticks = [[(c + x, -r - 1 + CELL_Y[0]), (c + x, -r - 1 + CELL_Y[1])] for c, r in zip(cols, rows) for x in fx]
    ax.add_collection(LineCollection(ticks, colors="0.8", linewidths=0.5, linestyles=":"))
    lm = ax.add_collection(LineCollection(meas, colors="0.2", linewidths=0.8, label="measured"))
    ls = ax.add_collection(LineCollection(synth, colors="tab:red", linewidths=0.8, linestyles="--",
                                          label="synthesised"))
    for k, (o, i) in enumerate(pairs):
        drive = " drive" if s.output_point_id[o] == s.input_point_id[i] else ""
        ax.text(cols[k] + 0.03, -rows[k] - 0.06, f"{s.output_point_id[o]}/{s.input_point_id[i]}{drive}  "
                f"{rf.fit_error[o, i]:.1e}  {ranges[k][1] - ranges[k][0]:.1f} dec", fontsize=6.5, va="top")
    ax.set_xlim(0, nc)
    ax.set_ylim(-nr, 0)
    ax.set_axis_off()
    return lm, ls


def frf_fit_figure(ident, pairs=None, figure=None):
    """The page ``frf_fit.png``: the driving point(s) and worst fits in full, every FRF as a small multiple.

    ``figure(figsize)`` makes the figure (default: :func:`matplotlib.pyplot.figure`).
    """
    if figure is None:
        import matplotlib.pyplot as plt

        def figure(size):
            return plt.figure(figsize=size)
    pairs = frf_fit_pairs(ident.frf_set) if pairs is None else list(pairs)
    rf, s = ident.residue_fit, ident.frf_set
    top = detail_pairs(s, rf.fit_error, pairs)
    nr, nc = grid_shape(len(pairs))
    h_top, h_grid = 4.0, 1.05 * nr + 0.5
    fig = figure((15.0, h_top + h_grid))
    h = h_top + h_grid
    outer = fig.add_gridspec(1, len(top), left=0.05, right=0.99, top=1 - 0.45 / h, bottom=(h_grid + 0.55) / h,
                             wspace=0.25)
    n_drive = sum(s.output_point_id[o] == s.input_point_id[i] for o, i in top)
    for n, p in enumerate(top):
        ax = _detail(fig, outer[0, n], ident, p, "driving point" if n < n_drive else "worst fit")
        if n:
            ax.set_ylabel("")
    gax = fig.add_axes((0.01, 0.01, 0.98, (h_grid - 0.4) / h))
    lm, ls = small_multiples(gax, ident, pairs, highlight=top)
    fig.legend([lm, ls], ["measured", "synthesised"], loc="upper right", ncol=2, fontsize=8, frameon=False)
    fig.text(0.01, (h_grid - 0.3) / h,
             f"every FRF ({len(pairs)}): output/input, fit error, the cell's range in decades; |H| "
             f"[{FRF_UNITS[s.frf_kind]}] on a log scale over {ident.band_hz[0]:g}-{ident.band_hz[1]:g} Hz; dotted: "
             "the natural frequencies; shaded: drawn in full above; every FRF's phase: frf_fit.html", fontsize=8)
    return fig
