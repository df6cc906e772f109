"""FRF estimation from simulated hammer records against the exact FRF of the truth."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.data import ModalModel
from modalid.errors import InputError, ValidationError
from modalid.frf.estimate import convert_frf_set, estimate, frf_set_from_hits
from modalid.synth import convert_frf
from modalid.frf.hits import find_pulse
from modalid.io.points import PointTable
from modalid.simulate import Fault, exact_frf, rigid_body_accelerance, simulate_campaign, simulate_hit
from modalid.frf.windows import added_damping_ratio, exponential_window, force_window

from tests.support.hammer_truth import FS, N, POINTS, PULSE_S, RIGID, TABLE, TRUTH

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

BAND = (10.0, 1000.0)            # the useful band of a 1 ms blow
ALIAS_TOL = 0.02                 # relative error of noise-free records: aliasing of the pulse above fs/2
NOISE_F, NOISE_X = 0.05, 0.05    # N, m/s^2 (std of white noise on force and response)

FAULTS = {("2", 2): Fault(double_hit_delay_s=0.004), ("4", 1): Fault(double_hit_delay_s=0.012, double_hit_ratio=0.3),
          ("3", 3): Fault(clip_fraction=0.6), ("5", 2): Fault(clip_fraction=0.7, clip_channel="force"),
          ("1", 4): Fault(weak_factor=0.1)}


def _campaign(faults=FAULTS, hits_per_point=4, noise=True, **kw):
    return simulate_campaign(TRUTH, RIGID, POINTS, ["6", "1"], hits_per_point, faults, seed=7,
                             sample_rate_hz=FS, n_samples=N, pulse_width_s=PULSE_S,
                             force_noise_n=NOISE_F if noise else 0.0, response_noise=NOISE_X if noise else 0.0, **kw)


def _noise_std(hits, log, result, tau=0.0):
    """Std of the H1 error per line from the known noise: output noise sigma_x sqrt(sum w^2 / sum |F|^2),
    input noise |H| sigma_f sqrt(sum (w_f w)^2 / sum |F|^2) (first order)."""
    s = result.frf_set
    g_ff = np.zeros((s.frequency_hz.size, len(s.input_point_id)))
    sw_x = np.zeros(len(s.input_point_id))
    sw_f = np.zeros(len(s.input_point_id))
    for h, ok in zip(hits, log.accepted):
        if not ok:
            continue
        j = s.input_point_id.index(h.input_point_id)
        p = find_pulse(h.force_n)
        ew = exponential_window(h.n_samples, h.sample_rate_hz, p.onset, tau)
        fw = force_window(h.n_samples, h.sample_rate_hz, p.onset, result.force_window_s)
        g_ff[:, j] += np.abs(np.fft.rfft(h.force_n * fw * ew)[1:]) ** 2
        sw_x[j] += np.sum(ew ** 2)
        sw_f[j] += np.sum((fw * ew) ** 2)
    # per hit the noise energy sum w^2 enters with that hit's |F|^2; all hits here have about the same
    n_avg = s.n_averaged[0]
    var_x = NOISE_X ** 2 * (sw_x / n_avg)[None, None, :] / g_ff[:, None, :]
    var_f = NOISE_F ** 2 * (sw_f / n_avg)[None, None, :] / g_ff[:, None, :] * np.abs(s.frf) ** 2
    return np.sqrt(var_x + var_f)


def test_h1_equals_exact_frf_within_the_noise_and_bad_hits_are_rejected():
    hits = _campaign()
    result = frf_set_from_hits(hits, TABLE, estimator="H1", progress=False)
    s = result.frf_set
    log = s.hits
    # every hit is in the log; exactly the injected ones are rejected, for the right reason
    assert len(log.hit) == len(hits) == 24
    expect = {("2", 2): "double hit", ("4", 1): "double hit", ("3", 3): "clipping", ("5", 2): "clipping",
              ("1", 4): "too weak"}
    for p, h, ok, reason in zip(log.input_point_id, log.hit, log.accepted, log.reason):
        if (p, int(h)) in expect:
            assert not ok and reason.startswith(expect[(p, int(h))]), (p, h, reason)
        else:
            assert ok and reason == "", (p, h, reason)
    assert s.n_averaged.tolist() == [[3, 3, 3, 3, 3, 4]] * 2
    assert s.frf_kind == "accelerance" and s.estimator == "H1"
    # H1 equals the exact FRF (mass line included) within aliasing + 5 standard deviations of the noise
    E = exact_frf(TRUTH, RIGID, s.output_point_id, s.input_point_id, s.frequency_hz)
    sigma = _noise_std(hits, log, result)
    band = (s.frequency_hz >= BAND[0]) & (s.frequency_hz <= BAND[1])
    err = np.abs(s.frf - E)[band]
    assert np.all(err <= ALIAS_TOL * np.abs(E[band]) + 5 * sigma[band])
    # and the noise matters: the bound is not vacuous (median error well under 1 % of |E|)
    assert np.median(err / np.abs(E[band])) < 0.01
    # the mass line: far below mode 1 (10-20 Hz) the accelerance is the rigid-body r_ij of the free racket
    r = rigid_body_accelerance(RIGID, TABLE.point_xy_m[[5, 0]], TABLE.point_xy_m)      # outputs 6 and 1
    low = (s.frequency_hz >= 10) & (s.frequency_hz <= 20)
    np.testing.assert_allclose(np.real(s.frf[low]).mean(axis=0), r, rtol=0.03)


@pytest.mark.parametrize("estimator", ["H1", "H2", "Hv"])
def test_estimators_equal_exact_frf_without_noise(estimator):
    hits = _campaign(faults={}, hits_per_point=1, noise=False)
    s = frf_set_from_hits(hits, TABLE, estimator=estimator, progress=False).frf_set
    E = exact_frf(TRUTH, RIGID, s.output_point_id, s.input_point_id, s.frequency_hz)
    band = (s.frequency_hz >= BAND[0]) & (s.frequency_hz <= BAND[1])
    rel = np.abs(s.frf - E)[band] / np.abs(E[band])
    assert rel.max() < ALIAS_TOL
    np.testing.assert_allclose(s.coherence[band], 1.0, atol=1e-9)


def test_exponential_window_tau_is_stored_and_the_frf_is_that_of_the_windowed_truth():
    tau = 0.05
    hits = _campaign(faults={}, hits_per_point=2, noise=False, )
    s = frf_set_from_hits(hits, TABLE, exp_window_s=tau, progress=False).frf_set
    assert s.exponential_window_tau_s == tau
    band = (s.frequency_hz >= BAND[0]) & (s.frequency_hz <= BAND[1])
    Ew = exact_frf(TRUTH, RIGID, s.output_point_id, s.input_point_id, s.frequency_hz, exp_window_tau_s=tau)
    assert (np.abs(s.frf - Ew)[band] / np.abs(Ew[band])).max() < ALIAS_TOL
    # the window adds sigma = 1/tau to every decay rate: the windowed resonance peak of mode 1 is lower by
    # about (zeta) / (zeta + 1/(tau w1)) (SDOF-dominated peak)
    E = exact_frf(TRUTH, RIGID, ["6"], ["6"], [TRUTH.natural_frequency_hz[0]])
    Ew1 = exact_frf(TRUTH, RIGID, ["6"], ["6"], [TRUTH.natural_frequency_hz[0]], exp_window_tau_s=tau)
    z = TRUTH.damping_ratio[0]
    ratio = z / (z + added_damping_ratio(TRUTH.natural_frequency_hz[0], tau))
    assert abs(abs(Ew1[0, 0, 0]) / abs(E[0, 0, 0]) - ratio) < 0.1 * ratio


def test_sdof_receptance_has_negative_imaginary_part_at_resonance():
    m = ModalModel([200.0], [0.02], ["1"], [[0.5, 0.0]], ["face"], [[1.0]])
    h = simulate_hit(m, None, "1", ["1"], sample_rate_hz=8192, n_samples=8192, pulse_width_s=1e-3,
                     response_kind="displacement")
    s = frf_set_from_hits([h], PointTable(["1"], [[0.5, 0.0]], ["face"]), progress=False).frf_set
    assert s.frf_kind == "receptance"
    k = np.argmin(np.abs(s.frequency_hz - 200.0))
    assert s.frf[k, 0, 0].imag < 0
    assert abs(s.frf[k, 0, 0].imag + 1 / (2 * 0.02 * (2 * np.pi * 200) ** 2)) < 0.05 / (2 * 0.02 * (2 * np.pi * 200) ** 2)
    # and the phase lags by 90 degrees there
    assert abs(np.degrees(np.angle(s.frf[k, 0, 0])) + 90) < 5
    # the accelerance of the same system, converted, keeps the sign convention
    acc = convert_frf(s.frf, s.frequency_hz, "receptance", "accelerance")
    assert acc[k, 0, 0].imag > 0


def test_kind_conversions_round_trip_and_match_the_analytic_kinds():
    f = np.linspace(5, 1000, 300)
    rec = exact_frf(TRUTH, RIGID, ["6"], ["3"], f, "receptance")
    mob = exact_frf(TRUTH, RIGID, ["6"], ["3"], f, "mobility")
    acc = exact_frf(TRUTH, RIGID, ["6"], ["3"], f, "accelerance")
    np.testing.assert_allclose(convert_frf(rec, f, "receptance", "mobility"), mob, rtol=1e-12)
    np.testing.assert_allclose(convert_frf(rec, f, "receptance", "accelerance"), acc, rtol=1e-12)
    np.testing.assert_allclose(convert_frf(acc, f, "accelerance", "receptance"), rec, rtol=1e-12)
    np.testing.assert_allclose(convert_frf(mob, f, "mobility", "accelerance"), acc, rtol=1e-12)
    with pytest.raises(ValidationError, match="0 Hz"):
        convert_frf(acc, np.r_[0.0, f[1:]], "accelerance", "receptance")
    with pytest.raises(ValidationError):
        convert_frf(acc, f, "accelerance", "compliance")


def test_convert_frf_set_keeps_everything_else():
    hits = _campaign(faults={}, hits_per_point=1, noise=False)
    s = frf_set_from_hits(hits, TABLE, progress=False).frf_set
    r = convert_frf_set(s, "receptance")
    assert r.frf_kind == "receptance" and r.hits is s.hits
    np.testing.assert_allclose(r.frf * -(2 * np.pi * s.frequency_hz[:, None, None]) ** 2, s.frf, rtol=1e-12)


def test_estimate_h1_h2_hv_on_spectra_with_known_bias():
    # input noise biases H1 low, output noise biases H2 high; Hv lies between
    rng = np.random.default_rng(3)
    H = 2.0 - 1.0j
    F = rng.normal(size=(4000,)) + 1j * rng.normal(size=(4000,))
    X = H * F
    Fm = F + 0.3 * (rng.normal(size=F.shape) + 1j * rng.normal(size=F.shape))
    Xm = X + 0.3 * abs(H) * (rng.normal(size=F.shape) + 1j * rng.normal(size=F.shape))
    g_ff, g_xx, g_xf = np.sum(abs(Fm) ** 2), np.sum(abs(Xm) ** 2), np.sum(Xm * np.conj(Fm))
    h1, c = estimate(g_ff, g_xx, g_xf, "H1")
    h2, _ = estimate(g_ff, g_xx, g_xf, "H2")
    hv, _ = estimate(g_ff, g_xx, g_xf, "Hv")
    assert abs(h1) < abs(H) < abs(h2)
    assert abs(h1) < abs(hv) < abs(h2)
    # expected H1 bias: 1/(1 + 0.09)
    assert abs(abs(h1) / abs(H) - 1 / 1.09) < 0.02
    assert 0.7 < c < 0.9


def test_refusals():
    hits = _campaign(faults={}, hits_per_point=1, noise=False)
    with pytest.raises(InputError, match="frf.estimator: must be one of H1, H2, Hv"):
        frf_set_from_hits(hits, TABLE, estimator="H3", progress=False)
    with pytest.raises(InputError, match="shorter than the force pulse"):
        frf_set_from_hits(hits, TABLE, force_window_s=1e-4, progress=False)
    with pytest.raises(InputError, match="no coordinates for point"):
        frf_set_from_hits(hits, PointTable(["1"], [[0.2, 0.0]], ["frame"]), progress=False)
    weak = _campaign(faults={(p, 1): Fault(weak_factor=1e-6) for p in POINTS}, hits_per_point=1)
    with pytest.raises(InputError, match="no hit was accepted"):
        frf_set_from_hits(weak, TABLE, progress=False)
