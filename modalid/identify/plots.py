"""Plots of a modal fit (adapters over :class:`modalid.identify.pipeline.Identification`).

Every function draws on ``ax`` (a new figure when None) and returns the axes;
:mod:`modalid.identify.fit_plots` makes the pages of ``modalid fit --plots DIR`` of them.
Frequencies in Hz, shapes in 1/sqrt(kg) (or unscaled), display units only.
"""
from __future__ import annotations

import numpy as np

from modalid.data import FRF_UNITS
from modalid.identify.metrics import auto_mac

STATUS_STYLE = {"o": ("o", "0.75", "new"), "f": ("x", "tab:orange", "frequency"),
                "d": ("+", "tab:blue", "frequency + damping"), "v": ("^", "tab:purple", "frequency + vector"),
                "s": ("s", "tab:green", "all stable")}


def _ax(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots()
    return ax


def plot_stabilization(ident, ax=None):
    """Stabilisation diagram over the sum of |FRF| of the band (log scale, right axis)."""
    ax = _ax(ax)
    d = ident.diagram
    orders = np.asarray(d.orders, dtype=float)
    for code, (marker, color, label) in STATUS_STYLE.items():
        m = d.status == code
        if np.any(m):
            ax.scatter(d.frequency_hz[m], orders[d.order_index[m]], marker=marker, s=12 if code != "s" else 14,
                       facecolors="none" if marker in "os^" else color, edgecolors=color if marker in "os^" else None,
                       linewidths=0.8, label=label)
    ax.vlines(ident.natural_frequency_hz, 0, 1, transform=ax.get_xaxis_transform(), color="k", lw=0.6, ls=":")
    sel = d.order_index[ident.selection.index]
    ax.scatter(d.frequency_hz[ident.selection.index], orders[sel], marker="*", s=90, c="red", label="selected",
               zorder=5)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("model order [pole pairs]")
    ax.set_xlim(*ident.band_hz)
    ax2 = ax.twinx()
    f = ident.residue_fit.frequency_hz
    s = np.abs(ident.frf_set.frf[np.isin(ident.frf_set.frequency_hz, f)]).sum(axis=(1, 2))
    ax2.semilogy(f, s, color="0.3", lw=0.8, label="sum of |H| over all FRFs")
    _plain_log_axis(ax2)
    kind = ident.frf_set.frf_kind
    ax2.set_ylabel(f"sum of |H| [{FRF_UNITS[kind]}] ({kind})")
    # the legend sits above the axes, outside the data (one row)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="lower left", bbox_to_anchor=(0.0, 1.01), ncol=4, fontsize=7, frameon=False,
              borderaxespad=0.0)
    ax.set_title(f"stabilisation diagram ({ident.pole_set.method})", pad=34)
    return ax


def _plain_log_axis(ax):
    """A log y axis labelled 1e-02, 1e-01 ... without mathtext and without minor ticks (a page holds dozens)."""
    from matplotlib.ticker import FuncFormatter, NullLocator
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.0e}"))
    ax.yaxis.set_minor_locator(NullLocator())


def _few_ticks(ax, n=4):
    """At most ``n`` + 1 ticks a side (matplotlib makes every tick an object of five artists: a page of panels
    spends most of its drawing time on them)."""
    from matplotlib.ticker import MaxNLocator
    ax.xaxis.set_major_locator(MaxNLocator(n))
    ax.yaxis.set_major_locator(MaxNLocator(n))


def plot_frf_fit(ident, output=0, input=0, ax=None, phase_ax=None, legend=True, ylabel=True):
    """Measured and synthesised FRF (output index, input index) over the band.

    ``ax`` gets the magnitude |H| [unit of the FRF kind] (log scale), ``phase_ax`` (when
    given) the phase [deg] of both, sharing the frequency axis; the title names the pair and
    the fit error.  ``legend`` / ``ylabel``: draw them on this axes (a page of fits draws
    one legend and labels its first column).  Returns ``ax``.
    """
    ax = _ax(ax)
    rf = ident.residue_fit
    s = ident.frf_set
    mask = np.isin(s.frequency_hz, rf.frequency_hz)
    meas, synth = s.frf[mask, output, input], rf.synthesized[:, output, input]
    ax.semilogy(rf.frequency_hz, np.abs(meas), color="0.2", lw=1, label="measured")
    ax.semilogy(rf.frequency_hz, np.abs(synth), color="tab:red", lw=1, ls="--", label="synthesised")
    _plain_log_axis(ax)
    if ylabel:
        ax.set_ylabel(f"|H| [{FRF_UNITS[s.frf_kind]}]")
    ax.set_title(f"{s.frf_kind} out {s.output_point_id[output]} / in {s.input_point_id[input]}, "
                 f"fit error {rf.fit_error[output, input]:.1e}", fontsize=9)
    if legend:
        ax.legend(fontsize=7)
    if phase_ax is None:
        ax.set_xlabel("frequency [Hz]")
    else:
        phase_ax.plot(rf.frequency_hz, np.degrees(np.angle(meas)), color="0.2", lw=1)
        phase_ax.plot(rf.frequency_hz, np.degrees(np.angle(synth)), color="tab:red", lw=1, ls="--")
        phase_ax.set_ylim(-180, 180)
        phase_ax.set_yticks([-180, -90, 0, 90, 180])
        if ylabel:
            phase_ax.set_ylabel("phase [deg]")
        phase_ax.set_xlabel("frequency [Hz]")
        ax.tick_params(labelbottom=False)
    return ax


#: auto-MAC values written in their cells beyond 8 modes: the off-diagonal ones from this value up
WRITTEN_MAC = 0.05


def plot_auto_mac(ident, ax=None):
    """Auto-MAC of the identified shapes: colour 0-1 and the value in each cell (beyond 8 modes in the
    off-diagonal cells of at least :data:`WRITTEN_MAC` only, and a colour bar)."""
    ax = _ax(ax)
    m = auto_mac(ident.real_modes.shape)
    im = ax.imshow(m, vmin=0, vmax=1, cmap="viridis", origin="lower")
    n = m.shape[0]
    labels = [f"{k + 1}: {f:.0f}" for k, f in enumerate(ident.natural_frequency_hz)]
    ax.set_xticks(range(n), labels, rotation=0 if n <= 8 else 90, fontsize=7)
    ax.set_yticks(range(n), labels, fontsize=7)
    # every value up to 8 modes; beyond, the off-diagonal values of at least WRITTEN_MAC only (a text is an
    # artist of its own: 144 of them for 12 modes would cost more than the figure)
    for i, j in zip(*np.nonzero((np.ones_like(m, bool) if n <= 8 else (m >= WRITTEN_MAC) & ~np.eye(n, dtype=bool)))):
        ax.text(j, i, f"{m[i, j]:.2f}", ha="center", va="center", fontsize=6, color="w" if m[i, j] < 0.5 else "k")
    if n > 8:                  # the colours' scale where not every value is written
        ax.figure.colorbar(im, ax=ax, label="MAC")
    ax.set_xlabel("mode: natural frequency [Hz]")
    ax.set_ylabel("mode: natural frequency [Hz]")
    ax.set_title("auto-MAC of the identified shapes")
    return ax


def is_planar(xy) -> bool:
    """Whether the points (n, 2) [m] span an area (a racket's face) rather than a line (a beam)."""
    span = np.ptp(xy, axis=0) if len(xy) else np.zeros(2)
    return len(xy) >= 3 and span[1] > 1e-9 * max(span[0], 1e-12) and span[0] > 1e-9 * max(span[1], 1e-12)


def face_outline(xy, face):
    """Head ellipse (x_c, a, b) [m] enclosing the face points: their extent plus 8 %."""
    pts = xy[face] if face.sum() >= 3 else xy
    xc = 0.5 * (pts[:, 0].min() + pts[:, 0].max())
    a = 0.5 * np.ptp(pts[:, 0]) * 1.08 + 1e-3
    b = max(np.abs(pts[:, 1]).max() * 1.08, 1e-3)
    return xc, a, b


def face_triangulation(xy, face):
    """Delaunay triangulation of the face points, triangles outside the head ellipse masked.

    The colour fill of a mode shape is interpolated over these triangles only, so no
    colour is invented between the handle and the head (the frame points are drawn as
    points, not filled).  Returns a :class:`matplotlib.tri.Triangulation`, or None when
    fewer than 3 face points span an area.
    """
    import matplotlib.tri as mtri
    pts = xy[face]
    if len(pts) < 3 or np.ptp(pts[:, 0]) <= 0 or np.ptp(pts[:, 1]) <= 0:
        return None
    try:
        tri = mtri.Triangulation(pts[:, 0], pts[:, 1])
    except (ValueError, RuntimeError):
        return None
    xc, a, b = face_outline(xy, face)
    cx, cy = pts[tri.triangles, 0].mean(axis=1), pts[tri.triangles, 1].mean(axis=1)
    tri.set_mask(((cx - xc) / a) ** 2 + (cy / b) ** 2 > 1.0)
    return tri


def plot_mode_shape(ident, k, ax=None, colorbar=True, normalised=False):
    """Mode k on the racket outline (points in the plane) or along a line (beam).

    In the plane: the shape is filled in colour over the face points only (inside the
    head ellipse, :func:`face_triangulation`), every point is a marker in the colour of
    its value, the frame points are joined along the handle, and the colour scale is
    symmetric about 0 with a colour bar as tall as the panel.  ``normalised``: the shape
    divided by its largest |phi|, which the title gives in its unit (the colours span
    -1..1 for every mode: the page of all modes draws one colour bar for them).
    """
    mm = ident.modal_model()
    ax = _ax(ax)
    xy = mm.point_xy_m
    phi = mm.mode_shape[:, k]
    unit = "1/sqrt(kg)" if mm.mass_normalised else "unscaled"
    peak = float(np.max(np.abs(phi))) if phi.size else 0.0
    if normalised:
        phi = phi / (peak or 1.0)
        unit = "phi / max |phi|"
    if not is_planar(xy):
        span = np.ptp(xy, axis=0) if len(xy) else np.zeros(2)
        axis = 0 if span[0] >= span[1] else 1
        order = np.argsort(xy[:, axis])
        ax.plot(xy[order, axis], phi[order], "o-", color="tab:blue")
        ax.axhline(0, color="0.5", lw=0.6)
        ax.set_xlabel(f"{'xy'[axis]} [m]")
        ax.set_ylabel(unit if normalised else f"phi [{unit}]")
    else:
        face = np.array([r == "face" for r in mm.point_region])
        xc, a, b = face_outline(xy, face)
        t = np.linspace(0, 2 * np.pi, 200)
        ax.plot(xc + a * np.cos(t), b * np.sin(t), color="0.4", lw=1)
        lim = float(np.max(np.abs(phi))) or 1.0
        handle = ~face & (np.abs(xy[:, 1]) < 0.01) & (xy[:, 0] < xc - a)     # frame points on the long axis
        if handle.any():
            hx = np.sort(np.r_[xy[handle, 0], xc - a])
            ax.plot(hx, np.zeros_like(hx), color="0.4", lw=1)
        tri = face_triangulation(xy, face)
        if tri is not None:
            ax.tripcolor(tri, phi[face], shading="gouraud", cmap="RdBu_r", vmin=-lim, vmax=lim)
        sc = ax.scatter(xy[:, 0], xy[:, 1], c=phi, cmap="RdBu_r", vmin=-lim, vmax=lim, edgecolors="k", s=28,
                        zorder=3)
        ax.set_aspect("equal")
        _few_ticks(ax)
        ax.set_xlabel("x from the butt [m]")
        ax.set_ylabel("y [m]")
        if colorbar:           # an inset follows the panel's box after set_aspect: the bar is as tall as the panel
            cax = ax.inset_axes((1.02, 0.0, 0.025, 1.0))
            ax.figure.colorbar(sc, cax=cax, label=unit if normalised else f"phi [{unit}]", ticks=[-lim, 0.0, lim],
                               format="%.3g")
    big = f", max |phi| {peak:.3g}" + (" 1/sqrt(kg)" if mm.mass_normalised else " (unscaled)") if normalised else ""
    ax.set_title(f"mode {k + 1}: {ident.natural_frequency_hz[k]:.2f} Hz, zeta {ident.damping_ratio[k]:.4f}{big}",
                 fontsize=10)
    return ax


def mode_grid(n: int) -> tuple[int, int]:
    """(rows, columns) of the mode-shape panels: no empty panel (2 columns when n is even,
    3 when n is a multiple of 3, else one column)."""
    for nc in (2, 3):
        if n % nc == 0 and n > nc - 1:
            return n // nc, nc
    return n, 1


def frf_fit_pairs(frf_set) -> list[tuple[int, int]]:
    """Every measured (output, input) index pair, driving points first."""
    s = frf_set
    meas = s.measured_mask
    pairs = [(o, i) for i, p in enumerate(s.input_point_id) for o, q in enumerate(s.output_point_id)
             if p == q and meas[o, i]]
    pairs += [(o, i) for o in range(len(s.output_point_id)) for i in range(len(s.input_point_id))
              if (o, i) not in pairs and meas[o, i]]
    return pairs
