"""Identification on lab set-ups: a mode weak at the reference, one mode reported once, any structure.

Truth: the racket sets of :mod:`racket_sets` and the beams of :mod:`lab_sets` (seeded noise, default
settings).  Tolerances as in test_identify_selection.py: frequency within 0.3 %, damping within 25 %,
MAC > 0.98 against the truth shape.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from modalid.data import FrfSet
from modalid.identify.evidence import mode_evidence
from modalid.identify.metrics import mac
from modalid.identify.pipeline import identify
from modalid.settings import FitSettings
from modalid.identify.residues import lsfd
from modalid.identify.rules import AutoRule
from modalid.identify.support import span_mac
from modalid.synth import poles_from_modal
from tests.support.lab_sets import _noisy, beam_modes, beam_set, hanning_leakage, mass_loaded_shaker_set
from tests.support.racket_sets import RACKET, check_modes, racket_points, racket_set, truth_modes

BAND = (60.0, 1150.0)


def fit(s, band=BAND, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # the weak mode's scaling is flagged uncertain
        return identify(s, FitSettings(band_hz=band, **kw), progress=False)


def weak_torsion_set(y_ref, noise, f_b2=424.0):
    """The racket without its 2nd torsion, the accelerometer (the only reference) y_ref from the long axis:
    the twist node line of the 1st torsion (412 Hz), the 2nd bending mode at f_b2 beside it."""
    modes = [("B1", 150.0, 0.010), ("T1", 412.0, 0.008), ("B2", f_b2, 0.009), ("B3", 760.0, 0.011),
             ("B4", 1080.0, 0.013)]
    return racket_set(modes, accelerometers=((0.60, y_ref),), noise=noise)


@pytest.mark.parametrize("y_ref, noise, f_b2", [(0.0002, 0.01, 424.0), (0.0005, 0.04, 424.0),
                                                (0.0002, 0.01, 428.0), (0.0005, 0.01, 418.0)],
                         ids=["51x 1% 2.9% away", "20x 4% 2.9% away", "51x 1% 3.9% away", "20x 1% 1.5% away"])
def test_a_mode_weak_at_the_reference_is_found_and_flagged(y_ref, noise, f_b2):
    s, truth = weak_torsion_set(y_ref, noise, f_b2)
    phi = truth["shape"]
    level = np.abs(phi * phi[-1]).mean(axis=0)                 # the mean |residue| of each mode
    assert 10 <= level[2] / level[1] <= 60 and level.min() == level[1]
    ident = fit(s)
    check_modes(ident, truth, scale_tol=None)                  # all five: frequency 0.3 %, MAC 0.98
    flags = ident.mode_flags()
    assert "R" in flags[1] and all("R" not in fl for k, fl in enumerate(flags) if k != 1)
    note = [n for n in ident.notes if n.startswith("weak at the reference: 41")]
    assert len(note) == 1 and "of the modes' median" in note[0] and "add a reference or move it" in note[0]
    rho = float(note[0].split("its residues are ")[1].split(" ")[0])
    assert rho < 0.1
    assert "(flag R: weak at the reference" in ident.format_table()
    assert ident.modal_model().extras["mode_weak_at_reference"][0].tolist() == [0, 1, 0, 0, 0]
    # the rule that keeps it: without it (a weak column must span every order) the contribution rejects it
    strict = fit(s, rule=AutoRule(weak_min_orders=1.0))
    assert strict.n_modes == 4 and any("contribution" in r for _, r in strict.rejected)


def _leaky_racket(zeta_760=0.0003, noise=0.003):
    """The racket's FRFs as an H1 estimate with a Hanning window sees them, the 760 Hz mode sharp."""
    modes = [list(m) for m in RACKET]
    modes[3][2] = zeta_760
    ids, xy, region = racket_points()
    phi = truth_modes(xy, [m[0] for m in modes])
    f = np.arange(1, 2401) * 0.5
    fn, z = np.array([m[1] for m in modes]), np.array([m[2] for m in modes])
    H = _noisy(hanning_leakage(f, fn, z, phi[-1:], phi), noise, 7)
    s = FrfSet(f, H, np.ones(H.shape), ids[-1:], ids, ids, xy, region, frf_kind="accelerance", estimator="H1")
    return s, fn, z, phi


@pytest.mark.parametrize("noise", [0.01, 0.02])
def test_the_racket_with_its_reference_on_the_twist_node_line_gives_six_modes(noise):
    # both torsions (412 and 905 Hz) are zero on the long axis; the accelerometer 0.5 mm from it: their residues
    # 20 and 31 times smaller than the 424 Hz bending mode's; the 905 Hz one is kept as weak at the reference
    s, truth = racket_set(RACKET, accelerometers=((0.60, 0.0005),), noise=noise)
    ident = fit(s)
    check_modes(ident, truth, scale_tol=None)
    flags = ident.mode_flags()
    assert "R" in flags[4] and not any("R" in fl for fl in flags[:4] + flags[5:])


def test_a_pole_that_copies_its_neighbours_shape_is_no_weak_mode():
    # the true poles plus one 2.5 Hz above the sharp, smeared 760 Hz peak: its residues copy that peak's shape
    # (MAC 1: it fits the leakage); with a rule it passes but for the contribution, it is still no mode
    s, fn, z, phi = _leaky_racket()
    lam = poles_from_modal(np.r_[fn, 762.5], np.r_[z, 0.001])
    band = (s.frequency_hz >= 40) & (s.frequency_hz <= 1200)
    f_fit = lsfd(s.frequency_hz[band], s.frf[band], lam, "accelerance")
    rule = AutoRule(min_gain=1.0, weak_min_gain=1.0, min_contribution=0.3)
    ev = mode_evidence(f_fit, s.frf[band], None, rule, sizes=np.full(7, 90))
    assert list(ev.keep) == [True] * 6 + [False] and not ev.weak.any()
    assert span_mac(f_fit.residues[:, :, 6].reshape(-1), f_fit.residues[:, :, 3].reshape(-1, 1)) > 0.99
    assert "not kept as weak: its shape copies the stronger neighbour(s) at 760.00 Hz" in ev.reason[6]
    # the default rule rejects it for what removing it costs the fit: nothing
    ev = mode_evidence(f_fit, s.frf[band], None, AutoRule(), sizes=np.full(7, 90))
    assert not ev.keep[6] and "fit gain" in ev.reason[6]


def test_span_mac_is_the_mac_with_the_nearest_combination():
    rng = np.random.default_rng(1)
    B = rng.standard_normal((20, 2)) + 1j * rng.standard_normal((20, 2))
    a = B @ np.array([0.3, -1.2j])
    assert span_mac(a, B) == pytest.approx(1.0, abs=1e-12)
    assert span_mac(B[:, 0], B[:, 1:]) == pytest.approx(mac(B[:, 0], B[:, 1]), abs=1e-12)
    assert span_mac(a, np.zeros((20, 0))) == 0.0


@pytest.mark.parametrize("zeta, noise", [(0.0003, 0.01), (0.0001, 0.003)])
def test_leakage_poles_beside_a_strong_sharp_peak_are_not_reported(zeta, noise):
    # an H1 estimate with a Hanning window smears the 760 Hz peak (half-power band 0.2-0.5 Hz, lines 0.5 Hz):
    # pLSCF fits it with extra poles of its own shape; one mode is reported there
    s, fn, z, phi = _leaky_racket(zeta, noise)
    ident = fit(s)
    assert ident.n_modes == 6
    np.testing.assert_allclose(ident.natural_frequency_hz, fn, rtol=3e-3)
    mm = ident.modal_model()
    assert np.all(np.diag(mac(mm.mode_shape, phi)) > 0.98)
    near = [n for n in ident.notes if "fitted twice" in n] + [r for x, r in ident.rejected if abs(x - 760) < 5]
    assert near, (ident.notes, ident.rejected)


def test_a_mode_split_by_a_mass_loaded_shaker_run_is_reported_once():
    # every FRF holds each mode at f and at f / sqrt(1 + m phi_d^2) (0.9-2.2 zeta lower): one shape, two poles
    s, truth = mass_loaded_shaker_set(added_kg=0.025, zeta=0.004)
    lo, hi = truth["loaded_hz"], truth["frequency_hz"]
    assert np.all((hi - lo) / hi < 2.5 * truth["damping_ratio"])
    ident = fit(s, band=(10.0, 1.1 * hi[-1]))
    assert ident.n_modes == hi.size, ident.natural_frequency_hz
    fn = ident.natural_frequency_hz
    assert np.all((fn >= lo * (1 - 3e-3)) & (fn <= hi * (1 + 3e-3))), (fn, lo, hi)
    mm = ident.modal_model()
    rows = [list(s.point_id).index(p) for p in mm.point_id]
    assert np.all(np.diag(mac(mm.mode_shape, truth["shape"][rows])) > 0.98)
    twice = [n for n in ident.notes if "fitted twice" in n]
    assert twice and all("kept the better-supported pole" in n for n in twice)
    # without the rule (collinear only at MAC 1) a mode is reported twice
    loose = fit(s, band=(10.0, 1.1 * hi[-1]), rule=AutoRule(collinear_mac=1.0 - 1e-12))
    assert loose.n_modes > hi.size


def test_a_close_pair_with_independent_shapes_stays_two():
    # 300.0 / 300.6 Hz, 10 % of the half-power bandwidth apart (zeta 1 %), torsion and bending, two references
    modes = [("B1", 150.0, 0.010), ("T1", 300.0, 0.010), ("B2", 300.6, 0.010), ("B3", 760.0, 0.011),
             ("T2", 905.0, 0.012), ("B4", 1080.0, 0.013)]
    s, truth = racket_set(modes, accelerometers=((0.60, 0.115), (0.30, 0.0)), noise=0.02)
    ident = fit(s)
    check_modes(ident, truth, f_tol=1e-3, scale_tol=None)
    assert not [n for n in ident.notes if "fitted twice" in n]


def test_a_mode_close_to_a_threshold_is_named_as_nearly_lost():
    s, truth = weak_torsion_set(0.0005, 0.02)
    ident = fit(s)
    assert ident.n_modes == 5
    texts = [n for n in ident.notes if n.startswith(("nearly lost", "weak at the reference"))]
    assert any("41" in n.split(":")[1] for n in texts), ident.notes
    assert ident.settings["notes"] == list(ident.notes)


def test_a_free_beam_of_1_5_m_is_fitted_like_a_racket():
    s, truth = beam_set(length_m=1.5, n_points=16, accelerometers=(0.1,), noise=0.01)
    assert s.point_xy_m[:, 0].max() > 1.4
    ident = fit(s, band=(10.0, 1.1 * truth["frequency_hz"][-1]))
    np.testing.assert_allclose(ident.natural_frequency_hz, truth["frequency_hz"], rtol=1e-3)
    np.testing.assert_allclose(ident.damping_ratio, truth["damping_ratio"], rtol=0.1)
    mm = ident.modal_model()
    rows = [list(s.point_id).index(p) for p in mm.point_id]
    assert np.all(np.diag(mac(mm.mode_shape, truth["shape"][rows])) > 0.99)
    msf = np.sum(mm.mode_shape * truth["shape"][rows], axis=0) / np.sum(truth["shape"][rows] ** 2, axis=0)
    np.testing.assert_allclose(np.abs(msf), 1.0, atol=0.05)          # shapes have no sign


def test_beam_modes_are_the_free_free_analytic_ones():
    # f_1 = 22.373 / (2 pi L^2) sqrt(EI / rho A) (Blevins table 8-1); orthonormal in the mass
    L, EI, mu = 1.5, 700.0, 3.14
    x = np.linspace(0, L, 4001)
    fn, phi = beam_modes(x, L, EI, mu, 4)
    assert fn[0] == pytest.approx(22.3733 / (2 * np.pi * L ** 2) * np.sqrt(EI / mu), rel=1e-5)
    w = np.full(x.size, x[1] - x[0])
    w[[0, -1]] /= 2
    np.testing.assert_allclose(mu * (phi * w[:, None]).T @ phi, np.eye(4), atol=1e-6)


def _beam_truth(length_m=1.5, n_points=12):
    from modalid.data import ModalModel
    x = np.linspace(0.05, length_m - 0.03, n_points)
    fn, phi = beam_modes(x, length_m, n_modes=5)
    ids = tuple(str(i + 1) for i in range(n_points))
    return ModalModel(fn, np.full(fn.size, 0.01), ids, np.c_[x, np.zeros(n_points)], ("frame",) * n_points, phi)


def test_a_1_5_m_beam_through_modalid_frf_and_fit(tmp_path, capsys):
    # a roving-hammer test of a free 1.5 m steel bar (x up to 1.47 m: no racket's point): frf and fit take it,
    # with one warning line for the points table; the analytic free-free modes come out
    from modalid.cli import main
    from modalid.io.table import write_table
    from modalid.io.uff import write_uff_time_records
    from modalid.model.file import read_model
    from modalid.simulate import simulate_campaign
    truth = _beam_truth()
    hits = simulate_campaign(truth, None, truth.point_id, ["3"], 2, seed=21, sample_rate_hz=4096.0, n_samples=16384,
                             pulse_width_s=1.5e-3, force_noise_n=0.01, response_noise=0.002)
    uff = write_uff_time_records(tmp_path / "beam.uff", hits, binary=True)
    pts = tmp_path / "points.csv"
    write_table(pts, {"point": list(truth.point_id), "x_m": truth.point_xy_m[:, 0], "y_m": truth.point_xy_m[:, 1],
                      "region": list(truth.point_region)})
    frf = tmp_path / "beam_frf.h5"
    assert main(["frf", str(uff), "--points", str(pts), "--exp-window-s", "0.5", "-o", str(frf)]) == 0
    err = [x for x in capsys.readouterr().err.splitlines() if x.strip()]
    assert len(err) == 1 and "column 'x_m' (and 3 more line(s)): 1.08273 m is beyond a racket" in err[0], err
    assert "kept as given" in err[0] and "Traceback" not in err[0]
    out = tmp_path / "beam_modes.h5"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rc = main(["fit", str(frf), "--points", str(pts), "--band-hz", "10", "420", "-o", str(out)])
    o, err = capsys.readouterr()
    assert rc == 0, err
    m = read_model(out, require=("modal",)).modal
    np.testing.assert_allclose(m.natural_frequency_hz, truth.natural_frequency_hz, rtol=1e-3)
    assert np.all(np.diag(mac(m.mode_shape, truth.mode_shape)) > 0.99)
    assert m.point_xy_m[:, 0].max() > 1.4


def test_a_racket_campaign_still_refuses_points_off_any_racket(tmp_path):
    from modalid.errors import InputError
    from modalid.io.points import read_points
    from modalid.io.table import write_table
    pts = tmp_path / "points.csv"
    write_table(pts, {"point": ["1", "2"], "x_m": [0.2, 1.05], "y_m": [0.0, 0.0], "region": ["frame", "frame"]})
    with pytest.raises(InputError, match="1.05 m is no point on a racket"):
        read_points(pts)                                        # a racket's points (campaign, build)
    with pytest.warns(UserWarning, match="line 3, column 'x_m': 1.05 m is beyond a racket.*kept as given"):
        t = read_points(pts, racket=False)                      # any structure (frf, fit)
    assert t.point_xy_m[1, 0] == 1.05
