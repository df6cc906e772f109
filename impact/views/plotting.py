"""Plots of maps, centreline comparisons and the rebound report.

Every function draws on ``ax`` (a new figure when None) and returns the axes;
the computations live in :mod:`impact.analysis.maps`, :mod:`impact.analysis.compare` and
:mod:`impact.analysis.report`.  Lengths are shown in cm, speeds in m/s with km/h on a
second axis, angles in degrees.  The racket is drawn upright: the long axis x
(from the butt) is vertical, y across the face horizontal.
"""
from __future__ import annotations

import math

import numpy as np

# display labels of the mapped quantities
LABELS = {
    "V_B": ("post-impact ball speed V_B", "m/s", 1.0),
    "e": ("rebound power coefficient e", "", 1.0),
    "e_r": ("coefficient of restitution e_r", "", 1.0),
    "twist": ("twist angle", "deg", 180.0 / math.pi),
    "vibration": ("frame vibration energy E1", "J", 1.0),
}
# distinct marker shapes and sizes, so that spots at (almost) the same place stay visible:
# the larger open markers are drawn first, the small filled ones on top of them
SPOT_STYLE = {
    "mode1_node": dict(marker="s", color="none", markeredgecolor="white", markersize=13, markeredgewidth=2.0,
                       label="node of mode 1"),
    "centre_of_percussion": dict(marker="o", color="none", markeredgecolor="magenta", markersize=15,
                                 markeredgewidth=2.0, label="centre of percussion"),
    "max_cor": dict(marker="^", color="cyan", markeredgecolor="black", markersize=7, label="max e_r"),
    "max_rebound_power": dict(marker="v", color="yellow", markeredgecolor="black", markersize=7, label="max e"),
    "max_ball_exit_speed": dict(marker="*", color="red", markeredgecolor="black", markersize=10, label="max V_B"),
    "dead_spot_tip": dict(marker="X", color="black", markeredgecolor="white", markersize=9,
                          label="dead spot (e = 0)"),
    "dead_spot_throat": dict(marker="X", color="black", markeredgecolor="white", markersize=9,
                             label="dead spot (e = 0)"),
}
CLAMPED_STYLE = dict(colors=["0.55"], alpha=0.55, hatches=["xx"])
CLAMPED_LABEL = "e_r clamped to 0 (E1 > e_BG\u00b2 E0)"
CM = 100.0


def round_levels(lo, hi, n=12):
    """Contour levels at round numbers (1, 2, 2.5, 5 x 10^k steps) spanning [lo, hi]."""
    from matplotlib.ticker import MaxNLocator
    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        return n
    lv = MaxNLocator(nbins=n, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi)
    return lv[(lv >= lo - (lv[1] - lv[0])) & (lv <= hi + (lv[1] - lv[0]))]


def mark_threshold(cb, value, unit=""):
    """A line across the colour bar ``cb`` at the threshold ``value``, named in its label."""
    cb.ax.axhline(value, color="white", lw=3.5)
    cb.ax.axhline(value, color="black", lw=1.2)
    cb.set_label(f"{cb.ax.get_ylabel()}\nline: threshold {value:.4g}" + (f" {unit}" if unit else ""))


def label_spots(ax, spots, x_text_cm, y_min_cm, y_max_cm, min_gap_cm):
    """Markers at the spots and a label for each in a column at ``x_text_cm``, joined by
    leader lines, spread so that no two labels are closer than ``min_gap_cm``.

    Returns the labels written (one per found spot, in the order of x).
    """
    found = [s for s in spots if s.found]
    for s in sorted(found, key=lambda s: -SPOT_STYLE.get(s.key, {}).get("markersize", 9)):
        st = dict(SPOT_STYLE.get(s.key, dict(marker="o", color="white", markeredgecolor="black", markersize=9)))
        st.pop("label", None)
        ax.plot(CM * s.y_m, CM * s.x_m, linestyle="none", zorder=6, **st)
    order = sorted(found, key=lambda s: s.x_m)
    want = np.array([CM * s.x_m for s in order])
    pos = want.copy()
    for k in range(1, len(pos)):                        # push labels up to keep the gap
        pos[k] = max(pos[k], pos[k - 1] + min_gap_cm)
    if len(pos) and pos[-1] > y_max_cm:                 # then back down from the top
        pos[-1] = y_max_cm
        for k in range(len(pos) - 2, -1, -1):
            pos[k] = min(pos[k], pos[k + 1] - min_gap_cm)
    if len(pos) and pos[0] < y_min_cm:                  # and up again from the bottom: never overlapping
        pos[0] = y_min_cm                               # (past the top only when the column cannot hold them)
        for k in range(1, len(pos)):
            pos[k] = max(pos[k], pos[k - 1] + min_gap_cm)
    labels = []
    for s, yl in zip(order, pos):
        name = SPOT_STYLE.get(s.key, {}).get("label", s.name)
        text = f"{name} ({CM * s.x_m:.1f} cm)"
        ax.annotate(text, xy=(CM * s.y_m, CM * s.x_m), xytext=(x_text_cm, yl), fontsize=7, va="center",
                    ha="left", zorder=7, arrowprops=dict(arrowstyle="-", color="0.25", lw=0.7,
                                                         shrinkA=0, shrinkB=4))
        labels.append(text)
    return labels


def axes(ax, figsize=(5.0, 6.0)):
    """``ax``, or the axes of a new figure of ``figsize`` [in] when None."""
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=figsize)
    return ax


_axes = axes


def finish(ax, xlabel, ylabel, title=None, legend=True):
    """Label the axes, add a light grid and the legend, set the title; return ``ax``."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def draw_racket_outline(props, ax=None, color="0.2", lw=2.0):
    """Head ellipse, throat and the start of the handle (schematic), upright, in cm.

    The throat lines join the head's rim (25 degrees either side of its bottom)
    to a handle 3 cm wide that ends at 60 % of the distance from the butt to the
    head (a drawing aid, not a measured shape).
    """
    ax = _axes(ax)
    xc, a, b = props.head_center_from_butt_m, props.head_semi_axis_long_m, props.head_semi_axis_cross_m
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(CM * b * np.sin(t), CM * (xc + a * np.cos(t)), color=color, lw=lw)
    x_head0 = xc - a
    x_handle = 0.6 * x_head0
    hw = 0.015
    phi = np.deg2rad(25.0)           # where the throat meets the rim, from the head's bottom
    for s in (-1, 1):
        ax.plot([CM * s * hw, CM * s * b * np.sin(phi)], [CM * x_handle, CM * (xc - a * np.cos(phi))],
                color=color, lw=lw * 0.8)
        ax.plot([CM * s * hw, CM * s * hw], [CM * x_handle, 0.0], color=color, lw=lw * 0.8)
    ax.plot([-CM * hw, CM * hw], [0.0, 0.0], color=color, lw=lw * 0.8)
    ax.set_aspect("equal")
    return ax


def clamped_mask(fmap):
    """(nx, ny) bool: grid nodes whose prediction has e_r clamped to 0 (``cor_clamped``)."""
    from impact.analysis.maps import values_on_grid
    p = fmap.prediction
    if p is None or not hasattr(p, "has_flag"):
        return np.zeros(fmap.grid.inside.shape, bool)
    return values_on_grid(fmap.grid, p.has_flag("cor_clamped").astype(float)) > 0.5


def plot_face_map(fmap, ax=None, levels=14, cmap="viridis", spots=True, colorbar=True, title=None):
    """Filled contours of a :class:`impact.analysis.maps.FaceMap`, its sweet-area contour and its spots.

    The contours fill the head ellipse exactly (clipped to it) at round levels; the
    sweet area's boundary is the thick white line at the threshold, also marked on the
    colour bar.  Where e_r is clamped to 0 (``cor_clamped``: the approximate method's
    vibration energy exceeds e_BG^2 E0) the face is hatched grey: those values are a
    clamp, not a prediction.  Sweet spots get distinct markers and a label each, in a
    column beside the head with leader lines, so that spots at almost the same place
    (the centre of percussion and the point of maximum e, say) stay readable.
    """
    import matplotlib.patches as mpatches

    ax = _axes(ax)
    g = fmap.grid
    label, unit, scale = LABELS.get(fmap.quantity, (fmap.quantity, "", 1.0))
    vals = np.asarray(fmap.values, dtype=float)
    shown = np.where(g.needed, vals, np.nan) * scale
    Y, X = np.meshgrid(g.y_m, g.x_m, indexing="xy")   # (nx, ny) after transpose below
    ellipse = mpatches.Ellipse((0.0, CM * g.center_x_m), 2 * CM * g.semi_axis_cross_m,
                               2 * CM * g.semi_axis_long_m, transform=ax.transData, facecolor="none",
                               edgecolor="none")
    ax.add_patch(ellipse)
    lo, hi = np.nanmin(shown), np.nanmax(shown)
    if hi - lo <= 1e-9 * max(abs(hi), abs(lo)) or hi == lo:     # constant (rigid e_r, zero vibration)
        d = 1e-3 * abs(hi) if hi != 0 else 1e-3
        levels, shown = [hi - d, hi + d], np.where(np.isfinite(shown), hi, np.nan)
    elif isinstance(levels, (int, np.integer)):
        levels = round_levels(lo, hi, int(levels))
    cs = ax.contourf(CM * Y, CM * X, shown.T, levels=levels, cmap=cmap)
    cs.set_clip_path(ellipse)
    clamped = clamped_mask(fmap) & g.needed
    if clamped.any():
        hatch = ax.contourf(CM * Y, CM * X, clamped.T.astype(float), levels=[0.5, 1.5], **CLAMPED_STYLE)
        hatch.set_clip_path(ellipse)
        import matplotlib.patches as mp
        ax.add_patch(mp.Rectangle((0, 0), 0, 0, facecolor="0.55", alpha=0.55, hatch="xx", label=CLAMPED_LABEL))
    q = np.abs(shown.T) if fmap.sense == "below" else shown.T
    T = fmap.threshold * scale
    if np.nanmin(q) < T < np.nanmax(q):
        line = ax.contour(CM * Y, CM * X, q, levels=[T], colors="white", linewidths=2.2)
        line.set_clip_path(ellipse)
    if colorbar:
        cb = ax.figure.colorbar(cs, ax=ax, shrink=0.8)
        cb.set_label(f"{label}" + (f" [{unit}]" if unit else ""))
        if lo < fmap.threshold * scale < hi:
            mark_threshold(cb, fmap.threshold * scale, unit)
    draw_racket_outline(fmap.properties, ax=ax)
    xc, a, b = g.center_x_m, g.semi_axis_long_m, g.semi_axis_cross_m
    found = spots and any(s.found for s in fmap.spots)
    right = CM * (b + (0.24 if found else 0.02))    # room for the spots' labels beside the head
    ax.set_xlim(-CM * (b + 0.02), right)
    ax.set_ylim(CM * (xc - a - 0.12), CM * (xc + a + 0.02))
    if found:
        # the labels' spacing: 1.7 lines of 7-point text in data units (the axes' height in
        # inches before the aspect is applied is an upper bound, so the gap is a lower bound)
        fig = ax.figure
        height_in = ax.get_position().height * fig.get_figheight()
        span_cm = CM * (2 * a + 0.14)
        gap = max(0.045 * CM * 2 * a, 1.7 * (7.0 / 72.0) * span_cm / max(height_in, 1e-3))
        label_spots(ax, fmap.spots, CM * (b + 0.015), CM * (xc - a), CM * (xc + a) + gap, gap)
    if clamped.any():
        ax.legend(loc="lower left", fontsize=7, framealpha=0.85)
    ax.set_xlabel("y across the face [cm]")
    ax.set_ylabel("x from the butt [cm]")
    shown_T = f"{T:.4g} {unit}".strip()
    rel = "\u2265" if fmap.sense == "above" else "\u2264"
    ax.set_title(title or f"{fmap.racket}: {label}\nsweet area {fmap.sweet_area_m2 * 1e4:.0f} cm\u00b2 "
                          f"({rel} {shown_T})", fontsize=10)
    return ax


def plot_centreline(profiles, quantity, ax=None, title=None):
    """A quantity along the centreline of several rackets.

    Parameters
    ----------
    profiles : sequence of (name, x_m array, values array, is_reference bool)
    quantity : "e_r", "e" or "V_B" (labels; V_B gets a km/h axis on the right)
    """
    ax = _axes(ax, figsize=(6.4, 4.2))
    label, unit, scale = LABELS.get(quantity, (quantity, "", 1.0))
    for name, x, v, ref in profiles:
        ax.plot(CM * np.asarray(x), scale * np.asarray(v), lw=2.2 if ref else 1.6,
                linestyle="--" if ref else "-", label=f"{name} (reference)" if ref else name)
    ax.set_xlabel("impact location x from the butt along the centreline [cm]")
    ax.set_ylabel(label + (f" [{unit}]" if unit else ""))
    if quantity == "V_B":
        sec = ax.secondary_yaxis("right", functions=(lambda v: v * 3.6, lambda k: k / 3.6))
        sec.set_ylabel("[km/h]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def plot_rebound_scatter(measured, predicted, ax=None, title=None):
    """Predicted vs measured rebound power coefficient e, with the 1:1 line."""
    ax = _axes(ax, figsize=(4.8, 4.8))
    m = np.asarray(measured, dtype=float)
    p = np.asarray(predicted, dtype=float)
    ax.plot(m, p, "o", color="C0", label="test points")
    ok = np.isfinite(m) & np.isfinite(p)
    lo = float(min(m[ok].min(), p[ok].min(), 0.0)) if ok.any() else 0.0
    hi = float(max(m[ok].max(), p[ok].max())) if ok.any() else 1.0
    pad = 0.05 * (hi - lo or 1.0)
    ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], "k--", lw=1, label="1:1")
    ax.set_xlim(lo - pad, hi + pad)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_aspect("equal")
    return finish(ax, "measured e (rebound / inbound speed)", "predicted e", title)


def plot_rebound_centreline(lines, x_measured, e_measured, speed_measured, on_axis, ax=None, title=None):
    """Predicted e along the centreline (one line a ball speed) with the measurements.

    Parameters
    ----------
    lines : sequence of (ball_speed_m_per_s, x_m array, e array)
    x_measured, e_measured, speed_measured : arrays of the tests
    on_axis : bool array   tests on the long axis (filled) or off it (open markers)

    Each measurement takes the colour of the curve nearest to it in ball speed.
    """
    ax = _axes(ax, figsize=(6.4, 4.2))
    speeds = [float(s) for s, _, _ in lines]
    for k, (s, x, e) in enumerate(lines):
        ax.plot(CM * np.asarray(x), e, color=f"C{k % 10}", label=f"predicted, {s:.3g} m/s ({s * 3.6:.0f} km/h)")
    xm = np.asarray(x_measured, dtype=float)
    em = np.asarray(e_measured, dtype=float)
    sm = np.asarray(speed_measured, dtype=float)
    on = np.asarray(on_axis, dtype=bool)
    # each measurement in the colour of the curve nearest in ball speed
    nearest = np.argmin(np.abs(sm[:, None] - np.asarray(speeds)[None, :]), axis=1) if speeds else np.zeros(len(sm), int)
    for k in range(max(len(speeds), 1)):
        near = nearest == k
        c = f"C{k % 10}"
        ax.plot(CM * xm[near & on], em[near & on], "o", color=c, markeredgecolor="black")
        ax.plot(CM * xm[near & ~on], em[near & ~on], "o", mfc="none", color=c)
    ax.plot([], [], "o", color="0.5", markeredgecolor="black", label="measured on the long axis")
    if (~on).any():
        ax.plot([], [], "o", mfc="none", color="0.5", label="measured off the axis (shown at its x)")
    return finish(ax, "impact location x from the butt along the centreline [cm]", "rebound power coefficient e", title)
