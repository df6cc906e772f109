"""The front half's plots state facts a reader needs: units, every FRF, readable shapes.

Facts, not pixels: axis labels and units, where the legend sits, which points the colour
fill covers, how many panels and pages, the time span of a force panel.
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from modalid.frf.plots import plot_frf, plot_hits, pulse_window_ms  # noqa: E402
from modalid.frf.hits import check_hits  # noqa: E402
from modalid.identify import fit_plots, plots, plots_frf, plots_shapes  # noqa: E402
from modalid.identify.pipeline import identify  # noqa: E402
from modalid.settings import FitSettings  # noqa: E402
from modalid.io.records import Hit  # noqa: E402
from modalid.outputs import OutputSet  # noqa: E402
from tests.modalid.identify.test_pipeline import racket_truth  # noqa: E402


@pytest.fixture(scope="module")
def ident():
    s, _ = racket_truth()
    return identify(s, FitSettings(band_hz=(60.0, 1000.0), max_order=30), progress=False)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_stabilisation_legend_is_off_the_data_and_the_right_axis_has_a_unit(ident):
    fig, ax = plt.subplots(figsize=(10, 6))
    plots.plot_stabilization(ident, ax)
    fig.tight_layout()
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    assert legend.y0 >= ax.get_window_extent().y1 - 1          # above the data area
    right = [a for a in fig.axes if a is not ax][0]
    assert "[m/s^2/N]" in right.get_ylabel() and "accelerance" in right.get_ylabel()
    assert ax.get_xlabel() == "frequency [Hz]" and "[pole pairs]" in ax.get_ylabel()


def test_stabilisation_draws_every_pole_once_and_marks_every_selected_pole(ident):
    fig, ax = plt.subplots(figsize=(10, 6))
    plots.plot_stabilization(ident, ax)
    d = ident.diagram
    by_label = {c.get_label(): c.get_offsets() for c in ax.collections}
    statuses = [lab for _, (_, _, lab) in plots.STATUS_STYLE.items() if lab in by_label]
    assert sum(len(by_label[s]) for s in statuses) == d.frequency_hz.size        # one marker a pole
    sel = np.asarray(by_label["selected"])
    idx = np.asarray(ident.selection.index)
    np.testing.assert_allclose(sel[:, 0], d.frequency_hz[idx], rtol=1e-12)
    np.testing.assert_array_equal(sel[:, 1], np.asarray(d.orders)[d.order_index[idx]])
    assert sel.shape[0] == ident.n_modes


def _grid_curves(ident, pairs, collection):
    """The drawn |H| of every cell of the small multiples, mapped back from the cell (plots_frf.cell_curves)."""
    nr, nc = plots_frf.grid_shape(len(pairs))
    ranges = plots_frf.cell_ranges(ident, pairs)
    out = []
    for k, seg in enumerate(collection.get_segments()):
        row = k // nc
        lo, hi = ranges[k]
        u = (seg[:, 1] - (-row - 1 + plots_frf.CELL_Y[0])) / (plots_frf.CELL_Y[1] - plots_frf.CELL_Y[0])
        out.append(10.0 ** (lo + u * (hi - lo)))
    return out


def test_frf_fit_page_holds_every_frf_and_its_synthesis_with_unit_and_phase(ident, tmp_path):
    pairs = plots.frf_fit_pairs(ident.frf_set)
    assert len(pairs) == 16 and pairs[0] == (0, ident.frf_set.input_point_id.index("P12"))   # driving point first
    fig = plots_frf.frf_fit_figure(ident)
    rf, s = ident.residue_fit, ident.frf_set
    # on top: the driving point, then the worst fits, magnitude [unit] over phase
    top = plots_frf.detail_pairs(s, rf.fit_error, pairs)
    errs = np.array([rf.fit_error[o, i] for o, i in pairs])
    worst = pairs[int(np.argmax(errs))]
    assert top[0] == pairs[0] and worst in top and len(top) == plots_frf.DETAIL_PANELS
    mags = [a for a in fig.axes if a.get_title().startswith(("driving point:", "worst fit:"))]
    assert len(mags) == len(top) and mags[0].get_ylabel() == "|H| [m/s^2/N]"
    phases = [a for a in fig.axes if a.get_ylabel() == "phase [deg]"]
    assert len(phases) == len(top)
    assert all(a.get_ylim() == (-180, 180) and a.get_xlabel() == "frequency [Hz]" for a in phases)
    assert all(len(a.lines) == 2 for a in phases)               # measured and synthesised phase
    # below: every FRF once, measured and synthesised, as drawn equal to the data within the pixel-free mapping
    grid = [a for a in fig.axes if any(c.get_label() == "synthesised" for c in a.collections)][0]
    coll = {c.get_label(): c for c in grid.collections}
    mask = np.isin(s.frequency_hz, rf.frequency_hz)
    assert len(coll["measured"].get_segments()) == len(coll["synthesised"].get_segments()) == len(pairs)
    ranges = plots_frf.cell_ranges(ident, pairs)
    for k, ((o, i), m, y) in enumerate(zip(pairs, _grid_curves(ident, pairs, coll["measured"]),
                                           _grid_curves(ident, pairs, coll["synthesised"]))):
        np.testing.assert_allclose(m, np.abs(s.frf[mask, o, i]), rtol=1e-9)
        want = np.clip(np.abs(rf.synthesized[:, o, i]), 10 ** ranges[k][0], 10 ** ranges[k][1])
        np.testing.assert_allclose(y, want, rtol=1e-9)
    labels = [t.get_text() for t in grid.texts]
    assert len(labels) == len(pairs)
    assert all(lab.startswith(f"{s.output_point_id[o]}/{s.input_point_id[i]}") for lab, (o, i) in zip(labels, pairs))
    with OutputSet() as outs:
        written = fit_plots.save_fit_plots(ident, tmp_path / "p", outs)
    names = sorted(p.name for p in written)
    assert names == ["auto_mac.png", "frf_fit.png", "mode_shapes.png", "stabilization.png"]
    assert all((tmp_path / "p" / n).read_bytes()[:4] == b"\x89PNG" for n in names)


def test_frf_fit_page_of_many_frfs_is_one_page_with_every_frf():
    for n in (1, 2, 16, 26, 60, 200):
        r, c = plots_frf.grid_shape(n)
        assert r * c >= n and (r - 1) * c < n and c <= max(1, 2 * r + 1)


def test_auto_mac_title_and_axis_labels(ident):
    ax = plots.plot_auto_mac(ident)
    assert "[Hz]" not in ax.get_title()
    assert ax.get_xlabel() == ax.get_ylabel() == "mode: natural frequency [Hz]"
    assert [t.get_text() for t in ax.get_xticklabels()][0] == f"1: {ident.natural_frequency_hz[0]:.0f}"


@pytest.mark.parametrize("n", range(1, 9))
def test_mode_panels_leave_no_empty_panel(n):
    r, c = plots.mode_grid(n)
    assert r * c == n and c <= 3


def test_mode_shape_fill_covers_the_face_only_and_the_colour_bar_matches_the_panel(ident):
    mm = ident.modal_model()
    face = np.array([r == "face" for r in mm.point_region])
    tri = plots.face_triangulation(mm.point_xy_m, face)
    assert tri.x.size == face.sum()                             # frame points never enter the fill
    xc, a, b = plots.face_outline(mm.point_xy_m, face)
    keep = ~tri.mask
    cx, cy = tri.x[tri.triangles[keep]].mean(axis=1), tri.y[tri.triangles[keep]].mean(axis=1)
    assert np.all(((cx - xc) / a) ** 2 + (cy / b) ** 2 <= 1.0)
    # a triangle that would bridge a handle point and the head does not exist: no vertex left of the face
    assert tri.x.min() >= mm.point_xy_m[face, 0].min()
    fig, ax = plt.subplots(figsize=(7, 3.2))
    plots.plot_mode_shape(ident, 0, ax)
    fig.canvas.draw()
    cax = ax.child_axes[0]                                      # the colour bar, inset beside the panel
    h_ax, h_cb = ax.get_window_extent().height, cax.get_window_extent().height
    assert h_cb == pytest.approx(h_ax, abs=2.0)
    lim = np.max(np.abs(mm.mode_shape[:, 0]))
    assert ax.collections[-1].get_clim() == pytest.approx((-lim, lim))   # symmetric about 0


def test_mode_shapes_page_draws_every_mode_at_every_point_normalised_with_its_title(ident):
    from matplotlib.figure import Figure
    fig = plots_shapes.mode_shapes_figure(ident, lambda size: Figure(figsize=size))
    mm = ident.modal_model()
    ax = [a for a in fig.axes if a.texts][0]
    sc = ax.collections[-1]
    n, xy = ident.n_modes, mm.point_xy_m
    off = plots_shapes.cell_offsets(xy, n)
    want_xy = np.concatenate([xy + o for o in off])
    np.testing.assert_allclose(sc.get_offsets(), want_xy, rtol=0, atol=1e-12)       # every point of every mode
    phi = mm.mode_shape / np.max(np.abs(mm.mode_shape), axis=0)
    np.testing.assert_allclose(sc.get_array(), phi.T.ravel(), rtol=1e-12, atol=1e-15)   # its value, -1..1
    assert sc.get_clim() == (-1, 1)
    titles = [t.get_text() for t in ax.texts]
    assert len(titles) == n
    for k, title in enumerate(titles):
        assert title.startswith(f"mode {k + 1}: {ident.natural_frequency_hz[k]:.2f} Hz")
        assert f"max |phi| {np.max(np.abs(mm.mode_shape[:, k])):.3g} 1/sqrt(kg)" in title
    # the cells do not overlap: each mode's points lie in its own column and row
    nr, nc, w, h = plots_shapes.cell_layout(xy, n)
    span = np.ptp(xy, axis=0)
    assert w > span[0] and h > span[1]


def _hit(point, fs=4096.0, n=2048, onset=40, width=4, second=None):
    f = np.zeros(n)
    f[onset:onset + width] = 100 * np.sin(np.pi * (np.arange(width) + 0.5) / width)
    if second is not None:
        f[second:second + width] = 40 * np.sin(np.pi * (np.arange(width) + 0.5) / width)
    resp = np.exp(-np.arange(n) / 200.0)[:, None] * np.sin(np.arange(n) / 5.0)[:, None]
    return Hit(input_point_id=point, hit=1, force_n=f, response=resp, output_point_id=("21",),
               sample_rate_hz=fs, response_kind="acceleration")


def test_force_panel_is_zoomed_to_the_pulse_and_shows_a_double_hit():
    fs = 4096.0
    lo, hi = pulse_window_ms([_hit("5")], "5")
    onset_ms, end_ms = 40 / fs * 1e3, 44 / fs * 1e3
    assert lo <= onset_ms and hi >= end_ms and hi - lo < 6.0    # a 1 ms pulse: a few ms, not 500 ms
    lo2, hi2 = pulse_window_ms([_hit("5", second=80)], "5")
    assert hi2 >= 84 / fs * 1e3                                 # the second pulse is inside
    assert pulse_window_ms([_hit("5")], "6") is None


def test_one_point_frf_plot_labels_every_frequency_panel():
    s, _ = racket_truth()
    hits = [_hit(p) for p in s.input_point_id[:1]]
    fig, axs = plt.subplots(4, 1)
    plot_frf(s, 0, 0, ax=axs[:3])
    plot_hits(hits, check_hits(hits, progress=False), s.input_point_id[0], ax=axs[3])
    assert [a.get_xlabel() for a in axs[:3]] == ["frequency [Hz]"] * 3
    assert axs[3].get_xlabel() == "time [ms]"
    assert axs[3].get_xlim()[1] - axs[3].get_xlim()[0] < 10.0
