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
from modalid.identify import plots  # noqa: E402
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


def test_frf_fit_pages_hold_every_frf_with_magnitude_unit_and_phase(ident, tmp_path):
    pairs = plots.frf_fit_pairs(ident.frf_set)
    assert len(pairs) == 16 and pairs[0] == (0, ident.frf_set.input_point_id.index("P12"))   # driving point first
    fig = plots.frf_fit_figure(ident, pairs[:plots.FRF_FIT_PER_PAGE])
    mags = [a for a in fig.axes if a.get_ylabel().startswith("|H| [")]
    phases = [a for a in fig.axes if a.get_ylabel() == "phase [deg]"]
    assert len(mags) == len(phases) == plots.FRF_FIT_PER_PAGE
    assert all(a.get_ylabel() == "|H| [m/s^2/N]" for a in mags)
    assert all(a.get_ylim() == (-180, 180) and a.get_xlabel() == "frequency [Hz]" for a in phases)
    assert all(len(a.lines) == 2 for a in phases)               # measured and synthesised phase
    with OutputSet() as outs:
        written = plots.save_fit_plots(ident, tmp_path / "p", outs)
    names = sorted(p.name for p in written)
    assert names == ["auto_mac.png", "frf_fit.png", "frf_fit_2.png", "mode_shapes.png", "stabilization.png"]
    assert all((tmp_path / "p" / n).stat().st_size > 0 for n in names)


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
    cax = [x for x in fig.axes if x is not ax][0]
    h_ax, h_cb = ax.get_window_extent().height, cax.get_window_extent().height
    assert h_cb == pytest.approx(h_ax, abs=2.0)
    lim = np.max(np.abs(mm.mode_shape[:, 0]))
    assert ax.collections[-1].get_clim() == pytest.approx((-lim, lim))   # symmetric about 0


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
