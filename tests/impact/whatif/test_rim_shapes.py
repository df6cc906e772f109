"""One shape field through every measured point (impact.shapes): lead tape at the rim, hits near the frame.

Truth: the finite-element rackets of sample_data (sample_data/racket_truth.py, beam_fe.py) and
variants of them not in sample_data (the generator's parameters changed, whatif_truth.VARIANTS),
with point masses solved in the FE model itself; hammer-test models of them with exact shapes at
the campaign's points and at a layout with frame points every 30 degrees around the rim.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from tests.support import whatif_truth as wt  # noqa: E402

from impact.shapes import EXTRAPOLATION_M, ShapeField, flag_extrapolated, shape_field  # noqa: E402
from impact.vibration import FaceShapes  # noqa: E402
from impact.whatif import apply_edits, check_masses  # noqa: E402
from impact.whatif.sdm import modify  # noqa: E402
from modalid.errors import PhysicsWarning  # noqa: E402

pytestmark = pytest.mark.numerics


def _quiet_edits(model, masses):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        return apply_edits(model, masses)


@pytest.fixture(scope="module")
def rim_models():
    """{folder: (truth, model measured around the rim to 2 kHz)} for the four sample rackets."""
    out = {}
    for folder in wt.FOLDERS:
        tr = wt.truth(folder)
        out[folder] = (tr, wt.wide_model(folder, tr, "rim"))
    return out


# --------------------------------------------------------------------------- the field itself

@pytest.mark.parametrize("layout", ["sample", "rim"])
def test_field_is_exact_at_every_point_and_the_face_spline_inside_the_face_points(layout):
    tr = wt.truth("tsl")
    model = wt.wide_model("tsl", tr, layout)
    m = model.modal
    field = shape_field(m)
    np.testing.assert_allclose(field(m.point_xy_m), m.mode_shape, atol=1e-9 * np.abs(m.mode_shape).max())
    # inside the hull of the face points: the face spline alone, as the predictions always had it
    face = FaceShapes(m.point_xy_m[m.face_mask], m.mode_shape[m.face_mask])
    from impact.points import face_grid
    grid = face_grid(model.properties, 0.005)
    inside = field.weight(grid) == 0
    assert inside.sum() > 0.4 * len(grid)
    np.testing.assert_array_equal(field(grid[inside]), face(grid[inside]))


def test_field_is_continuous_across_the_hand_over(rim_models):
    """Steps of 0.1 mm across the taper and the axis blend change the shapes by a bounded slope."""
    tr, model = rim_models["is10"]
    field = shape_field(model.modal)
    xc, af, bf, throat, _ = wt.frame_geometry("is10")
    paths = [np.column_stack([np.linspace(xc, xc + af, 1801), np.zeros(1801)]),          # to 12 o'clock
             np.column_stack([np.full(1501, xc), np.linspace(0.0, bf, 1501)]),          # to 3 o'clock
             np.column_stack([np.linspace(0.02, xc, 4001), np.zeros(4001)])]            # handle to centre
    scale = np.abs(model.modal.mode_shape).max(axis=0)
    for p in paths:
        phi = field(p) / scale
        step = np.hypot(*np.diff(p, axis=0).T)[:, None]
        slope = np.abs(np.diff(phi, axis=0)) / step               # [1/m] of the normalised shape
        assert slope.max() < 200.0, slope.max()                  # a jump of 1 % in 0.1 mm would be 100


def test_field_is_linear_in_the_shapes():
    """Replicas are interpolated stacked column by column: the field of a sum is the sum of the fields."""
    tr = wt.truth("eos120a")
    m = wt.wide_model("eos120a", tr, "sample").modal
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=m.mode_shape.shape), rng.normal(size=m.mode_shape.shape)
    q = np.column_stack([rng.uniform(0.02, 0.68, 200), rng.uniform(-0.1, 0.1, 200)])
    fa, fb = ShapeField(m.point_xy_m, a, m.face_mask), ShapeField(m.point_xy_m, b, m.face_mask)
    fab = ShapeField(m.point_xy_m, np.hstack([a, 2 * a + b]), m.face_mask)
    np.testing.assert_allclose(fab(q), np.hstack([fa(q), 2 * fa(q) + fb(q)]), atol=1e-9)


def test_predictions_near_the_rim_follow_the_truths_shapes(rim_models):
    """Between the last face points and the rim the field is within 10 % of the truth's largest shape
    amplitude, 2 % in the median (the face spline alone was 13-50 % off there, 4-10 x more), and the
    predicted E1 follows the truth's E1."""
    from impact.chain import predict
    from impact.conditions import Conditions
    from modalid.stringbed.default import default_stringbed
    for folder, (tr, model) in rim_models.items():
        m, props = model.modal, model.properties
        xc, a, b = props.head_center_from_butt_m, props.head_semi_axis_long_m, props.head_semi_axis_cross_m
        t = np.linspace(0, 2 * np.pi, 73)[:-1]
        ring = np.vstack([np.column_stack([xc + r * a * np.cos(t), r * b * np.sin(t)]) for r in (0.93, 0.97)])
        field = shape_field(m)
        assert np.all(field.weight(ring) > 0)                    # beyond the face points: the frame's turn
        truth = tr.mode_shapes(ring[:, 0], ring[:, 1])[:, tr.frequency_hz < wt.WIDE_BAND_HZ]
        scale = np.abs(m.mode_shape).max(axis=0)
        err = np.abs(field(ring) - truth)[:, :5] / scale[:5]
        old = np.abs(FaceShapes(m.point_xy_m[m.face_mask], m.mode_shape[m.face_mask])(ring) - truth)[:, :5] / scale[:5]
        assert err.max() < 0.1 and np.median(err) < 0.02 and old.max() > 4 * err.max(), (folder, err.max(), old.max())
        pred = predict(model.replace(stringbed=default_stringbed()), ring, Conditions())
        S = pred.intermediate["spectrum_n_s"]
        e1_truth = 0.5 * np.sum((truth * S) ** 2, axis=1)
        e1 = pred.intermediate["vibration_energy_spectral_j"]
        assert np.median(np.abs(e1 / e1_truth - 1)) < 0.05 and np.max(np.abs(e1 - e1_truth)) < 0.1 * e1_truth.max()
        assert not pred.has_flag("shape_extrapolated").any()


def test_the_shape_error_estimate_follows_the_same_points(rim_models):
    """field_sigma: zero at every measured point, face or frame; between the last face points and the rim
    the true error of the field lies within 2 sigma at >= 90 % of the points (96-100 % measured), sigma's
    RMS 1.9-7.4 times the error's (conservative: docs/uncertainty.rst)."""
    from impact.shape_error import field_sigma
    for folder, (tr, model) in rim_models.items():
        m, props = model.modal, model.properties
        phi = m.mode_shape[:, :5]
        np.testing.assert_array_equal(field_sigma(m.point_xy_m, phi, m.face_mask, m.point_xy_m), 0.0)
        xc, a, b = props.head_center_from_butt_m, props.head_semi_axis_long_m, props.head_semi_axis_cross_m
        t = np.linspace(0, 2 * np.pi, 97)[:-1]
        ring = np.vstack([np.column_stack([xc + r * a * np.cos(t), r * b * np.sin(t)]) for r in (0.9, 0.95, 1.0)])
        err = np.abs(ShapeField(m.point_xy_m, phi, m.face_mask)(ring) - tr.mode_shapes(ring[:, 0], ring[:, 1])[:, :5])
        sig = field_sigma(m.point_xy_m, phi, m.face_mask, ring)
        assert np.all((err <= 2 * sig).mean(axis=0) >= 0.9), (folder, (err <= 2 * sig).mean(axis=0))
        assert np.all(np.sqrt((sig ** 2).mean(0)) < 8 * np.sqrt((err ** 2).mean(0))), folder


# --------------------------------------------------------------------------- lead tape against the FE truth

PLACES = ("12 o'clock", "3 and 9 o'clock", "10 and 2 o'clock", "throat", "handle", "12 + 3 and 9",
          "12 + throat + handle")
#: the largest error of the first five modes measured at 15 g on the rackets of whatif_truth.VARIANTS
#: (docs/whatif.rst), with a margin for the other rackets and masses tried here
TOLERANCE = {"12 o'clock": 0.003, "3 and 9 o'clock": 0.003, "10 and 2 o'clock": 0.003, "throat": 0.003,
             "handle": 0.003, "12 + 3 and 9": 0.003, "12 + throat + handle": 0.003}


@pytest.mark.parametrize("place", PLACES)
@pytest.mark.parametrize("grams", [3.0, 9.0, 15.0])
def test_lead_tape_at_every_place_against_the_fe_truth(rim_models, place, grams):
    """The first five modes within the place's tolerance of the FE truth with the same masses, MAC > 0.98,
    and the error within the what-if's own estimate (truncation + 2 sigma of the shape + the FE's 0.02 %)."""
    for folder in ("is10", "eos120a"):
        tr, model = rim_models[folder]
        masses = [(w * grams * 1e-3, x, y) for w, x, y in wt.lead_places(folder)[place]]
        new, report = _quiet_edits(model, masses)
        e = wt.paired_errors(new.modal, wt.truth(folder, masses))
        assert np.all(np.abs(e[:, 0]) < TOLERANCE[place]), (folder, e)
        assert np.all(e[:, 1] > 0.98), (folder, e)
        mod = report.modification
        est = mod.truncation_error[:5] + 2 * mod.shape_error[:5] + 2e-4
        assert np.all(np.abs(e[:, 0]) <= est), (folder, e[:, 0], est)


@pytest.mark.parametrize("variant", sorted(wt.VARIANTS))
@pytest.mark.parametrize("layout, band_hz", [("rim", 2000.0), ("sample", 1000.0), ("sample", 1400.0)])
def test_done_when_tip_three_nine_throat_on_rackets_not_in_sample_data(variant, layout, band_hz):
    """5-15 g at the tip, at 3 and 9 o'clock (2 mm inside the frame's centre line, and on the rim points at 90
    and 270 degrees) and at the throat: the first five modes within 0.3 % of the FE truth, MAC > 0.98, measured
    around the rim to 2 kHz and at the sample campaigns' points to 1 and 1.4 kHz (0.18 % at most measured,
    docs/whatif.rst; 0.75-1.22 % at 3 and 9 o'clock to 1-1.4 kHz before the fitted rod's twist tail)."""
    folder, changes = wt.VARIANTS[variant]
    s = wt.spec(folder, **changes)
    model = wt.wide_model(folder, wt.solve(s), layout, band_hz=band_hz)
    xc, _, bf, _, _ = wt.frame_geometry(folder)
    places = dict(wt.lead_places(folder))
    places["on the rim points"] = [(0.5, xc, bf), (0.5, xc, -bf)]
    for place in ("12 o'clock", "throat", "3 and 9 o'clock", "on the rim points"):
        for g in (5.0, 10.0, 15.0):
            masses = [(w * g * 1e-3, x, y) for w, x, y in places[place]]
            new, report = _quiet_edits(model, masses)
            e = wt.paired_errors(new.modal, wt.solve(s, masses))
            assert np.all(np.abs(e[:, 0]) < 0.003) and np.all(e[:, 1] > 0.98), (variant, place, g, e)
            if place != "12 o'clock" and place != "throat":
                assert report.modification.twist_tail == "rod", report.modification.rod


def test_a_mass_on_a_measured_frame_point_uses_the_measured_shape(rim_models):
    """On a measured frame point the SDM is the one with the truth's shapes at the mass (to rounding)."""
    tr, model = rim_models["tsl"]
    m = model.modal
    frame = np.flatnonzero(~m.face_mask)
    tip = frame[np.argmax(m.point_xy_m[frame, 0])]
    x, y = m.point_xy_m[tip]
    field = shape_field(m)
    np.testing.assert_allclose(field([[x, y]])[0], m.mode_shape[tip], atol=1e-10 * np.abs(m.mode_shape).max())
    masses = check_masses(model.properties, [(0.01, x, y)])
    mod = modify(m, model.properties, masses, warn=False)
    # the same modification with the exact shapes at the mass, written out: the rigid-body and identified
    # modes, and one static pseudo-coordinate of the residual flexibility r there (stiffness 1, no mass: on
    # the axis the fitted rod's twist, and its second-order term, are nil; the law's has none)
    from scipy import linalg

    from impact.whatif.residual import family_tail, twist_family
    from impact.whatif.sdm import rigid_shapes
    phi = tr.mode_shapes([x], [y])[:, tr.frequency_hz < wt.WIDE_BAND_HZ]
    omega = 2 * np.pi * m.natural_frequency_hz
    assert y == 0.0
    twist = twist_family(field, m.point_xy_m)
    r = float((phi[0] ** 2 * family_tail(omega, twist)).sum())
    psi = np.hstack([rigid_shapes(model.properties, [[x, y]]), phi, [[np.sqrt(r)]]])
    n = m.n_modes
    K = np.diag(np.concatenate([np.zeros(3), omega ** 2, [1.0]]))
    M = np.diag(np.concatenate([np.ones(n + 3), [0.0]])) + 0.01 * psi.T @ psi
    lam = linalg.eigh(K, M, eigvals_only=True)[3:3 + n]
    np.testing.assert_allclose(mod.modal.natural_frequency_hz, np.sqrt(lam) / (2 * np.pi), rtol=1e-9)
    e = wt.paired_errors(mod.modal, wt.truth("tsl", [(0.01, x, y)]))
    assert np.all(np.abs(e[:, 0]) < 0.001)


def test_a_mass_between_a_face_point_and_a_frame_point():
    """Tape between the last face point on the axis and the measured tip point of the
    sample campaign.  The face spline extrapolated there (0.3-1 % off on the second bending mode, no
    warning); the field interpolates between the two points: within 0.1 % and no warning."""
    for folder in wt.FOLDERS:
        tr = wt.truth(folder)
        model = wt.wide_model(folder, tr, "sample")
        m = model.modal
        face_x = m.point_xy_m[m.face_mask & (m.point_xy_m[:, 1] == 0), 0].max()
        tip_x = m.point_xy_m[:, 0].max()
        for x in (0.5 * (face_x + tip_x), tip_x - 0.008):
            masses = [(0.010, x, 0.0)]
            with warnings.catch_warnings():
                warnings.simplefilter("error", PhysicsWarning)
                new, report = apply_edits(model, masses)
            truth = wt.truth(folder, masses)
            e = wt.paired_errors(new.modal, truth)
            # MAC where the truth's mode is apart from its neighbours (wood's 635/644 Hz pair mixes)
            f = truth.frequency_hz
            apart = [np.min(np.abs(f[np.arange(len(f)) != j] / f[j] - 1)) > 0.03
                     for j in [int(np.argmin(np.abs(f - fk))) for fk in new.modal.natural_frequency_hz[:5]]]
            assert np.all(np.abs(e[:, 0]) < 0.001) and np.all(e[apart, 1] > 0.999), (folder, x, e)
            assert report.modification.shape_error[:5].max() < 0.005


def test_extrapolation_is_warned_where_nothing_is_measured_nearby():
    """A model without frame points: tape at 12 o'clock is outside the points (a warning naming the
    distance); an impact farther than 50 mm from every point is flagged ``shape_extrapolated`` and warned."""
    from impact.chain import predict
    from impact.conditions import Conditions
    from modalid.stringbed.default import default_stringbed
    tr = wt.truth("is10")
    model = wt.wide_model("is10", tr, "sample")
    m = model.modal
    xc, af, bf, throat, _ = wt.frame_geometry("is10")
    a = model.properties.head_center_from_butt_m + model.properties.head_semi_axis_long_m - xc
    keep = m.face_mask & (np.abs(m.point_xy_m[:, 0] - xc) <= 0.5 * a)      # the middle of the face measured only
    inner = model.replace(modal=type(m)(m.natural_frequency_hz, m.damping_ratio,
                                        [p for p, k in zip(m.point_id, keep) if k], m.point_xy_m[keep],
                                        ["face"] * int(keep.sum()), m.mode_shape[keep]),
                          stringbed=default_stringbed())
    with pytest.warns(PhysicsWarning, match=r"extrapolated.*measure a frame"):
        apply_edits(inner, [(0.01, xc + af - 0.002, 0.0)])
    with pytest.warns(PhysicsWarning, match=r"lies outside the points of /modal \(nearest \d+ mm"):
        apply_edits(inner, [(0.01, 0.06, 0.0)])                         # the handle: nothing there
    xy = np.array([[xc, 0.0], [xc + 0.4 * a, 0.0], [xc + 0.98 * a, 0.0]])
    far = shape_field(inner.modal).nearest_m(xy) > EXTRAPOLATION_M
    assert far.tolist() == [False, False, True]
    with pytest.warns(PhysicsWarning, match="shape_extrapolated"):
        pred = predict(inner, xy, Conditions())
    assert pred.has_flag("shape_extrapolated").tolist() == far.tolist()
    # the same points with the campaign's face and frame points: measured nearby, nothing flagged
    with warnings.catch_warnings():
        warnings.simplefilter("error", PhysicsWarning)
        pred = predict(model.replace(stringbed=default_stringbed()), xy, Conditions())
    assert not pred.has_flag("shape_extrapolated").any()
    assert flag_extrapolated(pred, model.replace(modal=None)) is pred


def test_whatif_prints_loading_and_error_estimates_per_mode(rim_models, tmp_path, capsys):
    from impact.cli import main as impact_main
    from modalid.model.file import write_model
    tr, model = rim_models["is10"]
    src = tmp_path / "r.h5"
    write_model(src, model)
    xc, af, bf, throat, _ = wt.frame_geometry("is10")
    rc = impact_main(["whatif", str(src), "--add-mass", "0.010", f"{xc + af - 0.002:.4f}", "0",
                      "--add-mass", "0.005", f"{xc:.4f}", f"{bf - 0.002:.4f}",
                      "--add-mass", "0.005", f"{xc:.4f}", f"{-(bf - 0.002):.4f}", "-o", str(tmp_path / "v.h5")])
    out = capsys.readouterr().out
    assert rc == 0
    lines = [ln for ln in out.splitlines() if ln.startswith("mode ")]
    assert len(lines) == model.modal.n_modes
    assert all("loading" in ln and "truncation" in ln and "shape at the masses" in ln for ln in lines)
    assert "twist: a free rod fitted to the" in out and "not estimated" not in out


def test_whatif_says_where_its_estimates_do_not_hold(tmp_path, capsys):
    """Tape wrapped around the shaft, off the long axis where no point measures the twist: the warning names
    the mass, and no shape error is printed (the estimate, from the points, said +-0.10 Hz on a mode the FE
    truth puts 12 Hz lower).  Heavy tape at 3 and 9 o'clock reorders the modes: each line names the
    identified mode it descends from, as the FE truth pairs them.  One twist mode: the note says why the law."""
    from impact.cli import main as impact_main
    from modalid.model.file import write_model
    model = wt.identified_model("is10")
    src = tmp_path / "r.h5"
    write_model(src, model)
    shaft = [(0.0025, 0.2, 0.019), (0.0025, 0.2, -0.019)]
    rc = impact_main(["whatif", str(src), *[a for m in shaft for a in ("--add-mass", *map(str, m))],
                      "-o", str(tmp_path / "shaft.h5")])
    out, err = capsys.readouterr()
    assert rc == 0 and "the mass at (0.2, 0.019) m lies outside the points of /modal" in err
    lines = [ln for ln in out.splitlines() if ln.startswith("mode ")]
    assert len(lines) == 4 and all("shape at the masses not estimated (extrapolated)" in ln for ln in lines)
    heavy = [(0.02, 0.5089, 0.1446), (0.02, 0.5089, -0.1446)]
    rc = impact_main(["whatif", str(src), *[a for m in heavy for a in ("--add-mass", *map(str, m))],
                      "-o", str(tmp_path / "heavy.h5")])
    out = capsys.readouterr().out
    new, _ = _quiet_edits(model, heavy)
    e = wt.paired_errors(new.modal, wt.truth("is10", heavy), n=4)
    assert np.all(np.abs(e[:, 0]) < 0.001) and np.all(e[:, 1] > 0.99), e      # the pairing is the truth's
    assert "mode 3 (identified 4)" in out and "mode 4 (identified 3)" in out
    # and the label is the SDM's own descent: new mode 3 is identified mode 4 in shape
    mod = _quiet_edits(model, heavy)[1].modification
    assert list(mod.base_index[:4]) == [0, 1, 3, 2]
    assert wt.mac(new.modal.mode_shape[:, 2], model.modal.mode_shape[:, 3]) > 0.9
    assert wt.mac(new.modal.mode_shape[:, 3], model.modal.mode_shape[:, 2]) > 0.9
    # a zero mass (a sweep's 0 g level) beside measured ones hides no error estimate, and is not warned about
    rc = impact_main(["whatif", str(src), *[a for m in heavy for a in ("--add-mass", *map(str, m))],
                      "--add-mass", "0", "0.01", "0", "-o", str(tmp_path / "zero.h5")])
    out, err = capsys.readouterr()
    assert rc == 0 and "not estimated" not in out and "lies outside" not in err
    assert "not estimated" not in out
    wood = wt.identified_model("wood")
    write_model(tmp_path / "w.h5", wood)
    rc = impact_main(["whatif", str(tmp_path / "w.h5"), "--add-mass", "0.005", "0.5", "0.1",
                      "--add-mass", "0.005", "0.5", "-0.1", "-o", str(tmp_path / "wv.h5")])
    out = capsys.readouterr().out
    assert rc == 0 and "the asymptotic laws, since no rod could be fitted (it needs 2 or more twist modes" in out


@pytest.mark.parametrize("layout, worst, median", [("sample", 0.16, 0.02), ("rim", 0.045, 0.02)])
def test_the_fitted_rods_twist_carries_the_field_where_the_points_say_least(layout, worst, median):
    """Rings at 0.93 and 0.97 of the head ellipse, all round: with the racket's properties the spline through
    the head's points rests on the fitted rod's twist (impact.twist.twist_trend), and the first five modes are
    within `worst` of their largest amplitude (measured 8.7-14.7 % on the sample campaigns' points, 1.5-3.8 %
    around the rim), at least 2.5 times better than the polynomial twist trend on the sample points (35-47 %
    there, beside the throat) -- and still exact at every measured point."""
    for folder in wt.FOLDERS:
        tr = wt.truth(folder)
        model = wt.wide_model(folder, tr, layout)
        m, props = model.modal, model.properties
        rod, poly = shape_field(m, props), shape_field(m)
        assert rod.twist is not None and poly.twist is None
        np.testing.assert_allclose(rod(m.point_xy_m), m.mode_shape, atol=1e-9 * np.abs(m.mode_shape).max())
        xc, a, b = props.head_center_from_butt_m, props.head_semi_axis_long_m, props.head_semi_axis_cross_m
        t = np.linspace(0, 2 * np.pi, 73)[:-1]
        ring = np.vstack([np.column_stack([xc + r * a * np.cos(t), r * b * np.sin(t)]) for r in (0.93, 0.97)])
        truth = tr.mode_shapes(ring[:, 0], ring[:, 1])[:, tr.frequency_hz < wt.WIDE_BAND_HZ][:, :5]
        scale = np.abs(m.mode_shape).max(axis=0)[:5]
        err = (np.abs(rod(ring)[:, :5] - truth) / scale).max(axis=1)
        old = (np.abs(poly(ring)[:, :5] - truth) / scale).max(axis=1)
        assert err.max() < worst and np.median(err) < median, (folder, err.max(), np.median(err))
        if layout == "sample":
            assert old.max() > 2.5 * err.max(), (folder, old.max(), err.max())


def test_the_replicas_rest_on_the_nominal_rod():
    """Bootstrap replicas take the nominal field's fitted-rod twist: carried as a table in each replica's /modal
    extra (a ModalModel extra is an array and its unit) and tiled over the stacked replicas, so that replicas equal
    to the nominal predict the nominal near the rim, stacked and one by one; with no rod for the nominal, none for
    the replicas (an empty table: no replica fits a rod of its own)."""
    from impact.analysis.uncertainty import predict_replicas, replica_inputs, replica_model
    from impact.chain import predict
    from modalid.data.replicas import ModalReplicas
    from modalid.stringbed.default import default_stringbed
    tr = wt.truth("is10")
    model = wt.wide_model("is10", tr, "sample", band_hz=1400.0)
    m, R = model.modal, 3
    reps = ModalReplicas(np.repeat(m.natural_frequency_hz[None], R, 0), np.repeat(m.damping_ratio[None], R, 0),
                         np.repeat(np.asarray(m.mode_shape)[None], R, 0), np.ones((R, m.n_modes), bool),
                         np.ones((R, m.n_modes)), m.natural_frequency_hz, m.damping_ratio)
    model = model.replace(stringbed=default_stringbed(), modal_replicas=reps)
    inputs = replica_inputs(model)
    nominal = shape_field(m, model.properties)
    assert nominal.twist is not None and inputs.twist_trend is not None
    np.testing.assert_array_equal(inputs.twist_trend.table(), nominal.twist.table())
    one = replica_model(model, inputs, 1)
    field = shape_field(one.modal, one.properties)
    xc, a, b = model.properties.head_center_from_butt_m, model.properties.head_semi_axis_long_m, model.properties.head_semi_axis_cross_m
    ring = np.array([[xc + 0.95 * a * np.cos(t), 0.95 * b * np.sin(t)] for t in np.radians([100.0, 150.0, 210.0])])
    np.testing.assert_allclose(field(ring), nominal(ring), rtol=1e-12, atol=1e-12 * np.abs(m.mode_shape).max())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)                 # beside the throat: flagged, 55 mm off
        e_nominal = predict(model.replace(modal_replicas=None), ring).columns["rebound_power"]
        for per in (False, True):
            rp = predict_replicas(model, ring, per_replica=per, shape_interpolation=False)
            np.testing.assert_allclose(rp.columns["rebound_power"], np.broadcast_to(e_nominal, (R, len(ring))),
                                       rtol=1e-9)
    # no rod for the nominal (one twist mode): an empty table, and the replicas' fields take none
    wood = wt.identified_model("wood").replace(stringbed=default_stringbed())
    w = wood.modal
    wreps = ModalReplicas(np.repeat(w.natural_frequency_hz[None], 2, 0), np.repeat(w.damping_ratio[None], 2, 0),
                          np.repeat(np.asarray(w.mode_shape)[None], 2, 0), np.ones((2, w.n_modes), bool),
                          np.ones((2, w.n_modes)), w.natural_frequency_hz, w.damping_ratio)
    wood = wood.replace(modal_replicas=wreps)
    winputs = replica_inputs(wood)
    assert winputs.twist_trend is None
    assert shape_field(replica_model(wood, winputs, 0).modal, wood.properties).twist is None
