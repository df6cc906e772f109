"""The page ``mode_shapes.png`` of ``modalid fit --plots DIR``: every mode as a small multiple in one axes.

Each mode is drawn as :func:`modalid.identify.plots.plot_mode_shape` draws it -- the shape
filled in colour over the face points only (inside the head ellipse), every point a marker
in the colour of its value, the head's outline and the handle -- divided by its largest
|phi| (given in the cell's title with its frequency and damping ratio), so that one colour
bar serves every mode.  The cells are copies of the racket shifted in one axes of equal
aspect: one triangulated fill, one scatter, one line collection for all modes, a title a
cell, whatever the number of modes (docs/identification_plots.rst).  A set of points along
a line (a beam) gets one panel a mode instead (:func:`modalid.identify.plots.plot_mode_shape`).
"""
from __future__ import annotations

import numpy as np

from modalid.identify.plots import face_outline, face_triangulation, is_planar, mode_grid, plot_mode_shape

#: the racket's extent times these: the width and height of a cell (room for the title and a gap)
CELL_PAD_X, CELL_PAD_Y = 1.08, 1.45


def cell_layout(xy, n_modes) -> tuple[int, int, float, float]:
    """(rows, columns, cell width, cell height) [m] of the small multiples of ``n_modes`` shapes at ``xy``."""
    nr, nc = mode_grid(n_modes)
    face_span = np.ptp(xy, axis=0)
    return nr, nc, float(face_span[0]) * CELL_PAD_X, float(face_span[1]) * CELL_PAD_Y


def cell_offsets(xy, n_modes) -> np.ndarray:
    """(n_modes, 2) shift [m] of each mode's copy of the racket: row 0 on top, left to right."""
    nr, nc, w, h = cell_layout(xy, n_modes)
    k = np.arange(n_modes)
    return np.column_stack([(k % nc) * w, -(k // nc) * h])


def normalised_shapes(mm) -> tuple[np.ndarray, np.ndarray]:
    """(shapes / their largest |phi| (n_points, n_modes), largest |phi| (n_modes,))."""
    phi = np.asarray(mm.mode_shape, dtype=float)
    peak = np.max(np.abs(phi), axis=0) if phi.size else np.zeros(phi.shape[1])
    return phi / np.where(peak > 0, peak, 1.0), peak


def mode_shapes_figure(ident, figure):
    """The page ``mode_shapes.png`` (``figure(figsize)`` makes the figure)."""
    mm = ident.modal_model()
    xy = np.asarray(mm.point_xy_m, dtype=float)
    n = ident.n_modes
    if not is_planar(xy):                     # a beam: one panel a mode
        nr, nc = mode_grid(n)
        fig = figure((7.0 * nc, 3.2 * nr))
        axes = fig.subplots(nr, nc, squeeze=False)
        fig.subplots_adjust(left=0.7 / (7 * nc), right=1 - 0.3 / (7 * nc), bottom=0.5 / (3.2 * nr),
                            top=1 - 0.35 / (3.2 * nr), wspace=0.3, hspace=0.5)
        for k, ax in enumerate(axes.ravel()):
            plot_mode_shape(ident, k, ax)
        return fig
    nr, nc, w, h = cell_layout(xy, n)
    width_in = min(6.0 * nc, 14.0)
    height_in = width_in * (nr * h) / (nc * w) + 0.5
    fig = figure((width_in + 1.0, height_in))
    ax = fig.add_axes((0.01, 0.01, width_in / (width_in + 1.0), 1 - 0.45 / height_in))
    draw_shapes(ax, ident, mm, xy)
    cax = fig.add_axes(((width_in + 0.25) / (width_in + 1.0), 0.08, 0.12 / (width_in + 1.0), 0.8))
    fig.colorbar(ax.collections[-1], cax=cax, label="phi / max |phi| of each mode", ticks=[-1, -0.5, 0, 0.5, 1])
    fig.text(0.01, 1 - 0.3 / height_in, f"mode shapes at {len(xy)} points, x from the butt to the tip, "
             f"each divided by its largest |phi| ({'1/sqrt(kg)' if mm.mass_normalised else 'unscaled'})",
             fontsize=9)
    return fig


def draw_shapes(ax, ident, mm, xy):
    """Every mode's copy of the racket in ``ax`` (:func:`cell_offsets`); the scatter of every point is the last
    collection."""
    import matplotlib.tri as mtri
    from matplotlib.collections import LineCollection
    n = ident.n_modes
    phi, peak = normalised_shapes(mm)
    off = cell_offsets(xy, n)
    face = np.array([r == "face" for r in mm.point_region])
    xc, a, b = face_outline(xy, face)
    t = np.linspace(0, 2 * np.pi, 120)
    outline = np.column_stack([xc + a * np.cos(t), b * np.sin(t)])
    handle = ~face & (np.abs(xy[:, 1]) < 0.01) & (xy[:, 0] < xc - a)     # frame points on the long axis
    hx = np.sort(np.r_[xy[handle, 0], xc - a])
    lines = [outline + o for o in off] + ([np.column_stack([hx, np.zeros_like(hx)]) + o for o in off]
                                          if handle.any() else [])
    ax.add_collection(LineCollection(lines, colors="0.4", linewidths=1.0))
    tri = face_triangulation(xy, face)
    if tri is not None:                       # one triangulation of every mode's copy of the face
        m = face.sum()
        keep = tri.triangles[~tri.mask] if tri.mask is not None else tri.triangles
        nodes = np.concatenate([xy[face] + o for o in off])
        many = mtri.Triangulation(nodes[:, 0], nodes[:, 1], np.concatenate([keep + k * m for k in range(n)]))
        ax.tripcolor(many, phi[face].T.ravel(), shading="gouraud", cmap="RdBu_r", vmin=-1, vmax=1)
    pts = np.concatenate([xy + o for o in off])
    ax.scatter(pts[:, 0], pts[:, 1], c=phi.T.ravel(), cmap="RdBu_r", vmin=-1, vmax=1, edgecolors="k", s=24,
               linewidths=0.6, zorder=3)
    unit = " 1/sqrt(kg)" if mm.mass_normalised else " (unscaled)"
    top = xy[:, 1].max() + 0.12 * np.ptp(xy[:, 1])
    for k in range(n):
        ax.text(xy[:, 0].min() + off[k, 0], top + off[k, 1], f"mode {k + 1}: {ident.natural_frequency_hz[k]:.2f} Hz, "
                f"zeta {ident.damping_ratio[k]:.4f}, max |phi| {peak[k]:.3g}{unit}", fontsize=9, va="bottom")
    nr, nc, w, h = cell_layout(xy, n)
    x0, y0 = xy[:, 0].min(), xy[:, 1].min()
    ax.set_xlim(x0 - 0.02 * w, x0 + (nc - 0.02) * w)
    ax.set_ylim(y0 - (nr - 1) * h - 0.04 * h, y0 + 0.96 * h)
    ax.set_aspect("equal")                    # the box shrinks to the cells: no limit is changed
    ax.set_axis_off()
