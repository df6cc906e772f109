"""The back half's plots state facts a reader needs (facts, not pixels).

Round colour-bar ticks and the threshold on the bar; the sweet spots each with a marker
and a label that no other label covers; the clamped region shown as clamped; the force
pulse's axis scaled to the pulse; difference maps that use their whole colour scale with
0 white; the mode-1 amplitudes with face and frame points apart.
"""
from __future__ import annotations


import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from impact.analysis import maps  # noqa: E402
from impact.conditions import Conditions  # noqa: E402
from impact.views.plotting import CLAMPED_LABEL, SPOT_STYLE, clamped_mask, plot_face_map, round_levels  # noqa: E402
from impact.views import timedomain_plots as tdplots  # noqa: E402
from tests.support.impact_models import is10, is10_properties, modal_from_fields  # noqa: E402

COND = Conditions(ball_speed_m_per_s=10.0, racket_speed_m_per_s=20.0)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _is_round(step):
    k = np.floor(np.log10(step))
    return any(np.isclose(step / 10 ** k, m) for m in (1, 2, 2.5, 5, 10))


@pytest.mark.parametrize("lo,hi", [(8.23, 31.84), (11.6, 29.2), (-0.031, 0.27), (0.6, 0.83)])
def test_round_levels_span_the_range_at_round_steps(lo, hi):
    lv = round_levels(lo, hi, 12)
    steps = np.diff(lv)
    assert np.allclose(steps, steps[0]) and _is_round(steps[0])
    assert lv[0] <= lo and lv[-1] >= hi and 4 <= lv.size <= 16
    assert np.allclose(lv / steps[0], np.round(lv / steps[0]))   # ticks at multiples of the step


@pytest.fixture(scope="module")
def tip_heavy_map():
    """A racket whose 60 Hz mode is large toward the tip: e_r clamps to 0 near the tip only."""
    props = is10_properties()
    xc, a = props.head_center_from_butt_m, props.head_semi_axis_long_m
    model = is10(modal=modal_from_fields(props, [60.0], [lambda x, y: 4.0 * np.clip((x - xc) / a, 0, None) ** 2]))
    return maps.face_map(model, "e_r", COND, step_m=0.01)


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_clamped_region_is_drawn_as_clamped(tip_heavy_map):
    fm = tip_heavy_map
    mask = clamped_mask(fm)
    clamped = fm.prediction.has_flag("cor_clamped")
    assert clamped.any() and not clamped.all()
    assert mask.sum() == clamped.sum()
    xs = fm.prediction["x_m"][clamped]
    assert xs.min() > fm.properties.head_center_from_butt_m          # near the tip, as built
    fig, ax = plt.subplots(figsize=(7, 6))
    plot_face_map(fm, ax=ax)
    hatched = [c for c in ax.collections if any(getattr(c, "hatches", None) or [])
               or getattr(c, "get_hatch", lambda: None)()]
    assert hatched, "no hatched (clamped) region"
    assert CLAMPED_LABEL in [t.get_text() for t in ax.get_legend().get_texts()]


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_every_spot_has_its_own_marker_and_a_label_no_other_covers(tip_heavy_map):
    fm = tip_heavy_map
    fig, ax = plt.subplots(figsize=(7, 6))
    plot_face_map(fm, ax=ax)
    fig.canvas.draw()
    found = [s for s in fm.spots if s.found]
    notes = [t for t in ax.texts if t.get_text().endswith(" cm)")]
    assert len(notes) == len(found) >= 4
    names = {SPOT_STYLE[s.key]["label"] for s in found}
    assert names <= {t.get_text().rsplit(" (", 1)[0] for t in notes}
    from matplotlib.text import Text
    boxes = sorted((Text.get_window_extent(t) for t in notes), key=lambda b: b.y0)   # the text, not its leader
    for lower, upper in zip(boxes, boxes[1:]):
        assert upper.y0 >= lower.y1 - 0.5                          # labels do not overlap
    shapes = [SPOT_STYLE[s.key]["marker"] for s in found if s.key in ("centre_of_percussion", "max_rebound_power")]
    assert len(set(shapes)) == len(shapes)                          # distinct markers where spots crowd


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_colour_bar_ticks_are_round_and_mark_the_threshold(tip_heavy_map):
    fm = tip_heavy_map
    fig, ax = plt.subplots(figsize=(7, 6))
    plot_face_map(fm, ax=ax)
    cax = [a for a in fig.axes if a is not ax][0]
    ticks = np.array([t for t in cax.get_yticks() if cax.get_ylim()[0] <= t <= cax.get_ylim()[1]])
    step = np.diff(ticks)
    assert _is_round(step[0]) and np.allclose(step, step[0])
    lines = [ln for ln in cax.lines if np.allclose(ln.get_ydata(), fm.threshold)]
    assert lines, "threshold not marked on the colour bar"
    assert f"threshold {fm.threshold:.4g}" in cax.get_ylabel()


def _history(tc_td=4.84e-3, tc_ap=2.69e-3, after=15e-3):
    t = np.linspace(0, after, 1500)
    contact = t <= tc_td
    F = np.where(contact, 1.2e3 * np.sin(np.pi * t / tc_td), 0.0)
    Fa = np.where(t <= tc_ap, 1.45e3 * np.sin(np.pi * t / tc_ap), 0.0)
    return {"time_s": t, "force_n": F, "in_contact": contact.astype(int), "approximate_force_n": Fa,
            "contact_time_s": tc_td, "deformation_m": np.where(contact, 0.04 * np.sin(np.pi * t / tc_td), 0.0),
            "frame_velocity_m_per_s": -20 + np.sin(t * 1e3), "vibration_velocity_m_per_s": np.sin(t * 1e3)}


@pytest.mark.parametrize("tc", [2.5e-3, 5e-3, 9e-3])
def test_force_pulse_axis_is_scaled_to_the_pulse(tc):
    ax = tdplots.plot_force_history(_history(tc_td=tc, tc_ap=0.6 * tc))
    lo, hi = ax.get_xlim()
    assert lo == 0.0 and hi == pytest.approx(1.3e3 * tc)             # a 5 ms pulse: a 6.5 ms axis
    assert ax.get_xlabel() == "time [ms]" and ax.get_ylabel() == "contact force [kN]"


@pytest.mark.parametrize("d", [np.linspace(0.2, 7.0, 50), np.linspace(-3.0, -0.1, 50), np.linspace(-1.0, 6.0, 50)])
def test_difference_scale_uses_the_whole_colour_map_with_zero_white(d):
    levels, norm, cmap = tdplots.difference_scale(d)
    assert levels[0] <= d.min() + 1e-12 and levels[-1] >= d.max() - 1e-12
    assert norm(min(d.min(), 0.0)) == pytest.approx(0.0) and norm(max(d.max(), 0.0)) == pytest.approx(1.0)
    white = np.asarray(cmap(norm(0.0)))[:3]
    assert np.all(white > 0.9)                                        # 0 is (near) white
    ends = [np.asarray(cmap(norm(v)))[:3] for v in (d.min(), d.max())]
    assert np.linalg.norm(ends[0] - ends[1]) > 0.3                    # the extremes are far apart in colour


def test_mode_amplitudes_keep_face_and_frame_points_apart():
    xy = np.array([[0.1, 0.0], [0.3, 0.0], [0.5, -0.05], [0.5, 0.0], [0.5, 0.05], [0.6, 0.0]])
    modes = {"point_xy_m": xy, "point_region": ["frame", "frame", "face", "face", "face", "face"],
             "frequency_hz": np.array([205.0]), "approximate_m_per_s": np.arange(6.0)[:, None],
             "timedomain_m_per_s": 0.8 * np.arange(6.0)[:, None]}
    ax = tdplots.plot_mode_amplitudes(modes, 0, region="frame")
    data = [ln for ln in ax.lines if ln.get_marker() not in (None, "None", "")]
    assert len(data) == 2 and all(np.allclose(ln.get_xdata(), [10.0, 30.0]) for ln in data)
    fig, axs = plt.subplots(1, 2)
    tdplots.plot_mode_amplitudes_on_face(modes, 0, axs=axs)
    for a in axs:
        pts = a.collections[0].get_offsets()
        assert len(pts) == 4 and set(np.round(pts[:, 1], 6)) == {50.0, 60.0}   # face points only, on the face
    assert axs[0].collections[0].get_clim() == axs[1].collections[0].get_clim()
    fig = tdplots.history_figure({**_history(), "modes": modes})
    assert len(fig.axes) >= 6
