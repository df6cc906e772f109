"""Whole identification on synthetic truth (mass line, noise, a close pair) and on real accelerances."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from modalid.data import RacketModel
from modalid.data import FrfSet
from modalid.errors import PhysicsWarning
from modalid.identify.pipeline import identify
from modalid.settings import FitSettings
from modalid.identify.metrics import mac
from modalid.model.file import read_model, write_model
from modalid.synth import poles_from_modal, synthesize_poles, synthesize_real
from tests.support.paths import DATA as TEST_DATA

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

DATA = TEST_DATA / "meas_point"

# ---------------------------------------------------------------- synthetic racket truth

TRUTH_HZ = np.array([142.0, 390.0, 397.8, 610.0, 880.0])     # 390 / 397.8: 2 % apart
TRUTH_ZETA = np.array([0.012, 0.008, 0.010, 0.015, 0.011])
ABOVE_HZ, ABOVE_ZETA = 1400.0, 0.02                            # residual mode above the band
MASS_KG, I_GY, I_GX, X_G = 0.32, 0.0155, 0.0016, 0.33          # rigid body of a free racket


def racket_points():
    """16 points: 12 on the face (ellipse around x = 0.56 m), 4 on the frame toward the handle."""
    pts = []
    for x in (0.46, 0.53, 0.60, 0.67):
        for y in (-0.07, 0.0, 0.07):
            pts.append((x, y, "face"))
    for x in (0.10, 0.20, 0.30, 0.38):
        pts.append((x, 0.0, "frame"))
    ids = [f"P{i + 1}" for i in range(len(pts))]
    xy = np.array([(p[0], p[1]) for p in pts])
    return ids, xy, [p[2] for p in pts]


def truth_shapes(xy):
    """Mass-normalised-like shapes [1/sqrt(kg)]: bending in x, torsion in y (the close pair differ)."""
    x, y = xy[:, 0] / 0.68, xy[:, 1] / 0.10
    cols = [
        2.0 * np.cos(2.6 * np.pi * x / 1.6 + 0.4) + 0.5,         # 1st bending
        3.0 * y * (0.4 + x),                                     # 1st torsion (antisymmetric)
        2.2 * np.cos(3.9 * np.pi * x / 1.6 + 0.9) + 0.3 * y,     # 2nd bending, 2 % above the torsion
        2.0 * np.sin(5.1 * np.pi * x / 1.6) * (1 + 0.3 * y),
        1.8 * np.cos(6.3 * np.pi * x / 1.6) + 1.2 * y * x,
        1.5 * np.cos(8.0 * np.pi * x / 1.6),                    # above the band
    ]
    return np.array(cols).T


def rigid_residual(xy):
    """Lower residual of the rigid-body modes (free-free): sum of phi_i phi_j [1/kg]."""
    r = np.c_[np.full(len(xy), 1 / np.sqrt(MASS_KG)), (xy[:, 0] - X_G) / np.sqrt(I_GY), xy[:, 1] / np.sqrt(I_GX)]
    return r @ r.T


def racket_truth(noise=0.005, seed=11, tau_s=0.0, accelerometers=("P12",), df=0.5, fmax=1100.0):
    """A roving-hammer FRF set (hammer at every point, accelerometer(s) at ``accelerometers``), accelerance.

    Seeded complex noise of ``noise`` x the RMS of each FRF.  With ``tau_s`` the FRFs
    are those of exponentially windowed responses (every pole moved by -1/tau).
    """
    ids, xy, reg = racket_points()
    phi = truth_shapes(xy)
    f = np.arange(1, int(fmax / df) + 1) * df
    outs = [ids.index(a) for a in accelerometers]
    fn = np.r_[TRUTH_HZ, ABOVE_HZ]
    zeta = np.r_[TRUTH_ZETA, ABOVE_ZETA]
    lr = rigid_residual(xy)[outs]
    if tau_s:
        lam = poles_from_modal(fn, zeta) - 1.0 / tau_s
        A = np.einsum("ok,ik->oik", phi[outs], phi) / (2j * poles_from_modal(fn, zeta).imag)
        H = synthesize_poles(f, lam, A, "accelerance", lower_residual=lr)
    else:
        H = synthesize_real(f, fn, zeta, phi[outs], phi, "accelerance", lower_residual=lr)
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(np.abs(H) ** 2, axis=0, keepdims=True))
    H = H + noise * rms * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    s = FrfSet(f, H, np.ones(H.shape), [ids[o] for o in outs], ids, ids, xy, reg, frf_kind="accelerance",
               estimator="H1", exponential_window_tau_s=tau_s)
    return s, phi[:, :TRUTH_HZ.size]


def _match(ident, phi_true):
    """Indices of identified modes nearest each truth frequency."""
    return [int(np.argmin(np.abs(ident.natural_frequency_hz - f))) for f in TRUTH_HZ]


# Tolerances (0.5 % noise, 0.5 Hz lines, band 60-1000 Hz):
F_TOL = 1e-3        # relative frequency
Z_TOL = 0.05        # relative damping
MAC_MIN = 0.995     # shape correlation with the truth
SCALE_TOL = 0.03    # mass normalisation: modal scale factor within 3 %


@pytest.fixture(scope="module")
def truth_fit():
    s, phi = racket_truth()
    return s, phi, identify(s, FitSettings(band_hz=(60.0, 1000.0), max_order=30), progress=False)


def test_every_mode_and_both_of_the_close_pair_found_automatically(truth_fit):
    s, phi, ident = truth_fit
    assert ident.n_modes == TRUTH_HZ.size
    np.testing.assert_allclose(ident.natural_frequency_hz, TRUTH_HZ, rtol=F_TOL)
    np.testing.assert_allclose(ident.damping_ratio, TRUTH_ZETA, rtol=Z_TOL)
    # the pair is really resolved: two modes between 385 and 402 Hz
    assert np.sum((ident.natural_frequency_hz > 385) & (ident.natural_frequency_hz < 402)) == 2


def test_shapes_match_truth_and_are_mass_normalised(truth_fit):
    s, phi, ident = truth_fit
    mm = ident.modal_model()
    assert mm.mass_normalised
    assert mm.point_id == s.point_id
    est = mm.mode_shape
    m = np.diag(mac(est, phi))
    assert np.all(m > MAC_MIN), m
    # modal scale factor of the estimate on the truth: 1 within SCALE_TOL (up to the sign)
    msf = np.sum(est * phi, axis=0) / np.sum(phi * phi, axis=0)
    np.testing.assert_allclose(np.abs(msf), 1.0, atol=SCALE_TOL)
    # the pair has different shapes, and so do the estimates
    assert mac(est[:, 1], est[:, 2]) < 0.2


def test_lower_residual_is_the_mass_line(truth_fit):
    s, phi, ident = truth_fit
    lr = ident.residue_fit.lower_residual[0].real
    np.testing.assert_allclose(lr, rigid_residual(s.point_xy_m)[11], rtol=0.05, atol=0.1)


def test_quality_metrics(truth_fit):
    s, phi, ident = truth_fit
    assert ident.mpc.shape == (TRUTH_HZ.size,)
    assert np.all(ident.mpc > 0.98)
    # fit error of every FRF close to the noise floor (0.5 % amplitude -> 2.5e-5 in energy)
    assert ident.fit_error.shape == (1, 16)
    assert np.all(ident.fit_error < 1e-4)
    assert np.all(ident.fit_error > 5e-6)


def test_manual_selection_picks_the_pair(truth_fit):
    s, phi, _ = truth_fit
    ident = identify(s, FitSettings(band_hz=(60.0, 1000.0), max_order=30, modes=[391, 397]), progress=False)
    np.testing.assert_allclose(ident.natural_frequency_hz, TRUTH_HZ[1:3], rtol=F_TOL)


def test_exponential_window_damping_removed():
    tau = 0.25                                  # adds 1/tau = 4 1/s: zeta 0.012 -> ~0.0165 at 142 Hz
    s, phi = racket_truth(tau_s=tau, noise=0.002)
    ident = identify(s, FitSettings(band_hz=(60.0, 1000.0), max_order=30), progress=False)
    np.testing.assert_allclose(ident.natural_frequency_hz, TRUTH_HZ, rtol=F_TOL)
    np.testing.assert_allclose(ident.damping_ratio, TRUTH_ZETA, rtol=Z_TOL)
    # the identified (windowed) poles carry the extra 1/tau
    np.testing.assert_allclose(-ident.identified_poles.real + ident.poles.real, 1 / tau, rtol=1e-12)
    assert ident.modal_model().mass_normalised


def test_two_accelerometers_poly_reference():
    s, phi = racket_truth(accelerometers=("P12", "P7"))
    ident = identify(s, FitSettings(band_hz=(60.0, 1000.0), max_order=20), progress=False)
    np.testing.assert_allclose(ident.natural_frequency_hz, TRUTH_HZ, rtol=F_TOL)
    m = np.diag(mac(ident.modal_model().mode_shape, phi))
    assert np.all(m > MAC_MIN)
    assert ident.real_modes.driving_points == ("P12", "P7")


def test_lsce_estimator_finds_the_modes():
    s, phi = racket_truth(noise=0.001)
    ident = identify(s, FitSettings(band_hz=(60.0, 1000.0), max_order=30, method="lsce"), progress=False)
    np.testing.assert_allclose(ident.natural_frequency_hz, TRUTH_HZ, rtol=2e-3)
    np.testing.assert_allclose(ident.damping_ratio, TRUTH_ZETA, rtol=0.15)


def test_no_driving_point_gives_unscaled_flagged_shapes():
    s, phi = racket_truth()
    # rename the accelerometer point: no input shares it any more
    ids = list(s.point_id) + ["ACC"]
    xy = np.vstack([s.point_xy_m, [[0.53, 0.0]]])
    s2 = FrfSet(s.frequency_hz, s.frf, s.coherence, ["ACC"], s.input_point_id, ids, xy,
                list(s.point_region) + ["face"], frf_kind="accelerance")
    ident = identify(s2, FitSettings(band_hz=(60.0, 1000.0), max_order=30), progress=False)
    mm = ident.modal_model()
    assert not mm.mass_normalised
    assert mm.point_id == s.point_id                # the hammer points; "ACC" has no consistent scale
    np.testing.assert_allclose(np.max(np.abs(mm.mode_shape), axis=0), 1.0)
    assert np.all(np.diag(mac(mm.mode_shape, phi)) > MAC_MIN)


def test_plots_draw_on_given_axes(truth_fit):
    import matplotlib.pyplot as plt
    s, phi, ident = truth_fit
    fig, axes = plt.subplots(2, 2)
    assert ident.plot("stabilization", ax=axes[0, 0]) is axes[0, 0]
    ident.plot("frf", ax=axes[0, 1], output=0, input=11)
    ident.plot("auto_mac", ax=axes[1, 0])
    ident.plot("shape", ax=axes[1, 1], k=1)
    assert len(axes[0, 0].collections) >= 3            # status groups + the selected poles
    assert len(axes[0, 1].lines) == 2                  # measured and synthesised
    np.testing.assert_allclose(axes[1, 0].images[0].get_array(), mac(ident.real_modes.shape, ident.real_modes.shape))


def test_modal_model_round_trip(tmp_path, truth_fit):
    s, phi, ident = truth_fit
    mm = ident.modal_model()
    p = write_model(tmp_path / "m.h5", RacketModel(name="t", modal=mm))
    back = read_model(p, require=("modal",)).modal
    np.testing.assert_allclose(back.mode_shape, mm.mode_shape)
    assert back.extras["mpc"][0].shape == (TRUTH_HZ.size,)
    assert back.extras["fit_error"][0].shape == (1, 16)
    assert back.extras["residues"][0].dtype.kind == "c"


# ---------------------------------------------------------------- real measured accelerances

# sdypy-EMA 0.31.0 on the same data (lines 1..1000 Hz of meas_point_1..3, line 0 dropped), obtained once with
#   m = sdypy.EMA.Model(H, f, lower=20, upper=1000, pol_order_high=40, frf_form="accelerance", driving_point=0)
#   m.get_poles(); m.select_closest_poles([52, 142, 279, 460, 687, 959], f_window=50)
# -> m.nat_freq, m.nat_xi:
SDYPY_HZ = np.array([51.51681938, 142.17629407, 278.66246294, 460.39511887, 687.16538249, 958.53286392])
SDYPY_ZETA = np.array([0.00060145, 0.00036757, 0.00019119, 0.00018813, 0.0001655, 0.00014643])


def real_frf_set():
    """meas_point_k: accelerance, hammer at point k, accelerometer at point 1; 0..1000 Hz at 1 Hz."""
    H = np.array([[complex(line) for line in (DATA / f"meas_point_{k}.txt").read_text().split()] for k in (1, 2, 3)])
    f = np.arange(H.shape[1], dtype=float)
    f, H = f[1:], H[:, 1:]                      # line 0 is not a measurement
    # the geometry is not published: points placed along a line, 0.1 m apart (shapes only, not fitted)
    return FrfSet(f, H.T[:, None, :], np.ones((f.size, 1, 3)), ["1"], ["1", "2", "3"], ["1", "2", "3"],
                  [[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]], ["frame"] * 3, frf_kind="accelerance", estimator="imported")


@pytest.mark.parametrize("method", ["plscf", "lsce"])
def test_real_accelerances_against_sdypy(method):
    s = real_frf_set()
    with pytest.warns(Warning, match="wrong sign"):
        ident = identify(s, FitSettings(band_hz=(20.0, 1000.0), max_order=40, method=method), progress=False)
    # the same six modes; damping is ~2e-4 (half-power band below the 1 Hz line spacing), so frequencies
    # agree to about the line spacing / 1e4 and damping to 25 %
    assert ident.n_modes == 6
    np.testing.assert_allclose(ident.natural_frequency_hz, SDYPY_HZ, rtol=1e-4)
    np.testing.assert_allclose(ident.damping_ratio, SDYPY_ZETA, rtol=0.25)
    assert np.all(ident.mpc > 0.95)
    assert np.all(ident.fit_error < 5e-3)
    # point 1 is the driving point; the data give negative driving-point residues for the modes at 142, 460
    # and 958 Hz, so the shapes are flagged as not mass-normalised (a fact of the data set)
    r11 = ident.real_modes.modal_residues[0, 0].real
    assert np.all(r11[[0, 2, 4]] > 0) and np.all(r11[[1, 3, 5]] < 0)
    assert list(ident.real_modes.mode_scaled) == [True, False, True, False, True, False]
    assert not ident.real_modes.mass_normalised


def test_real_accelerances_default_settings():
    # modalid fit with its defaults (max order 100, automatic selection) on the whole measured band 1..1000 Hz:
    # the six modes and nothing else (no pole of the 1-20 Hz edge, the leakage of the sharp peaks or the noise)
    s = real_frf_set()
    with pytest.warns(Warning, match="wrong sign"):
        ident = identify(s, FitSettings(band_hz=(1.0, 1000.0)), progress=False)
    assert ident.n_modes == 6
    np.testing.assert_allclose(ident.natural_frequency_hz, SDYPY_HZ, rtol=1e-4)
    np.testing.assert_allclose(ident.damping_ratio, SDYPY_ZETA, rtol=0.25)


# ---------------------------------------------------------------- lab-like data, default settings

# 12 modes in 50..1000 Hz: a pair 1 % apart (240 / 242.4 Hz) and one 2 % apart (360 / 367.2 Hz), damping
# from 0.2 % to 5 %; a free body (mass line of 0.2 kg plus a rotation) below the band
LAB_HZ = np.array([80.0, 160.0, 240.0, 242.4, 360.0, 367.2, 480.0, 560.0, 650.0, 720.0, 810.0, 900.0])
LAB_ZETA = np.array([0.002, 0.01, 0.003, 0.004, 0.006, 0.005, 0.02, 0.008, 0.05, 0.012, 0.03, 0.015])


def lab_truth(kind="accelerance", noise=0.02, accelerometers=("P26",), df=0.5, f0=None, mass_kg=0.2,
              h1=False, seed=1):
    """Roving hammer over a 6 x 5 grid (30 points), accelerometer(s) fixed; ``kind`` FRFs.

    Seeded complex noise of ``noise`` x the RMS of each accelerance, added to the
    accelerance (the measured quantity) before converting it to ``kind``; with
    ``h1`` the noise grows as ``sqrt(rms / |H|)`` toward the antiresonances (the
    low coherence there).  Shapes are mass-normalised for a 0.2 kg plate.
    """
    x, y = np.meshgrid(np.linspace(0, 0.3, 6), np.linspace(0, 0.2, 5))
    xy = np.c_[x.ravel(), y.ravel()]
    ids = [f"P{i + 1}" for i in range(len(xy))]
    rng = np.random.default_rng(3)
    X, Y = xy[:, 0] / 0.3, xy[:, 1] / 0.2
    cols = []
    for k in range(LAB_HZ.size):
        c = np.cos((1 + k % 4) * np.pi * X + rng.uniform()) * np.cos((1 + (k // 4) % 3) * np.pi * Y + rng.uniform())
        c = c + 0.3 * rng.standard_normal(X.size)
        cols.append(c / np.sqrt(0.2 / X.size * np.sum(c ** 2)))
    phi = np.array(cols).T
    start = df if f0 is None else f0
    f = start + np.arange(int((1100.0 - start) / df) + 1) * df
    outs = [ids.index(a) for a in accelerometers]
    rig = np.c_[np.full(len(ids), 1.0), 3 * (xy[:, 0] - 0.15)] / np.sqrt(mass_kg)
    H = synthesize_real(f, LAB_HZ, LAB_ZETA, phi[outs], phi, "accelerance", lower_residual=rig[outs] @ rig.T)
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(np.abs(H) ** 2, axis=0, keepdims=True))
    amp = noise * rms * (np.clip(np.sqrt(rms / np.abs(H)), 0.3, 10) if h1 else 1.0)
    H = H + amp * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    H = H / ((2j * np.pi * f) ** {"receptance": 2, "mobility": 1, "accelerance": 0}[kind])[:, None, None]
    s = FrfSet(f, H, np.ones(H.shape), [ids[o] for o in outs], ids, ids, xy, ["face"] * len(ids), frf_kind=kind)
    return s, phi


def check_lab_fit(ident, phi, truth=slice(None), msf_tol=0.25):
    """Every truth mode found once, nothing else; frequency within a tenth of the half-power half-band
    (|df|/f <= 0.1 zeta), damping within 30 %, MAC >= 0.995, mass normalisation within ``msf_tol``."""
    fn, zeta, phi = LAB_HZ[truth], LAB_ZETA[truth], phi[:, truth]
    assert ident.n_modes == fn.size, ident.natural_frequency_hz
    assert np.all(np.abs(ident.natural_frequency_hz - fn) / fn <= 0.1 * zeta)
    np.testing.assert_allclose(ident.damping_ratio, zeta, rtol=0.3)
    mm = ident.modal_model()
    assert mm.mass_normalised and mm.point_id == ident.frf_set.point_id
    assert np.all(np.diag(mac(mm.mode_shape, phi)) >= 0.995)
    msf = np.sum(mm.mode_shape * phi, axis=0) / np.sum(phi * phi, axis=0)
    np.testing.assert_allclose(np.abs(msf), 1.0, atol=msf_tol)


@pytest.mark.parametrize("case", [
    dict(),                                                     # accelerance, 2 % noise, 0.5 Hz lines
    dict(kind="receptance", h1=True),                           # receptance, noise larger at antiresonances
    dict(kind="mobility", f0=37.3, df=2.0),                     # axis from 37.3 Hz, 2 Hz lines (1.2 a half-power band at 80 Hz)
    dict(accelerometers=("P26", "P29"), noise=0.05),            # two accelerometers, 5 % noise
])
def test_lab_data_default_settings(case):
    s, phi = lab_truth(**case)
    check_lab_fit(identify(s, FitSettings(band_hz=(50.0, 1000.0)), progress=False), phi,
                  msf_tol=0.05 if len(s.output_point_id) == 2 else 0.25)


def test_band_edge_cutting_a_mode_and_strong_mass_line():
    # the band stops 2 Hz above the 5 %-damped 650 Hz mode, the mass line is ten times stronger: the cut mode
    # is reported with the band-edge flag (its peak region crosses the edge), the others are not flagged and
    # nothing spurious is added
    s, phi = lab_truth(mass_kg=0.02)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)      # the cut mode's scaling may be flagged uncertain
        ident = identify(s, FitSettings(band_hz=(50.0, 652.0)), progress=False)
    assert ident.mode_flags()[:8] == [""] * 8 and ident.mode_flags()[8] in ("E", "ES")
    assert abs(ident.natural_frequency_hz[8] - 650.0) / 650.0 < 0.1 * 0.05
    np.testing.assert_allclose(ident.damping_ratio[8], 0.05, rtol=0.3)
    assert ident.modal_model().extras["mode_cut_by_band_edge"][0].tolist() == [0] * 8 + [1]
    # the band stopping below the mode: it is fitted (out of the band) and not reported
    below = identify(s, FitSettings(band_hz=(50.0, 620.0)), progress=False)
    check_lab_fit(below, phi, truth=slice(0, 8))
    assert np.any(np.abs(np.abs(below.out_of_band_poles) / (2 * np.pi) - 650.0) < 10.0)
