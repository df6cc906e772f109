"""Bootstrap of the modal fit: per-hit spectra, resampling, the batched local refit, coverage of the truth.

Truth first: campaigns simulated from a known modal model (tests/support/bootstrap_truth.py)
with seeded noise.  The repeated-coverage study of the whole pipeline (200
campaigns, pLSCF nominal) is benchmarks/bench_bootstrap.py (docs/uncertainty.rst
quotes it); here a smaller statistical test with a tolerance from the binomial
distribution, plus the exact facts: noise-free replicas coincide, intervals
shrink as hits are added, the refit reproduces the LSFD, the FRFs re-estimated
from the spectra are the set's.
"""
from __future__ import annotations

import dataclasses

import h5py
import numpy as np
import pytest
from scipy import stats

from modalid.errors import FitError
from modalid.frf.estimate import convert_frf_set
from modalid.io.frf_set import read_frf_set, write_frf_set
from modalid.identify.bootstrap import (MATCH_DISTANCE, FitSpec, _match, bootstrap_modes, format_replicas,
                                        local_fit, replica_frfs, resample_weights, strata)
from modalid.identify.pipeline import identify
from modalid.settings import FitSettings
from modalid.identify.refine_batch import refine_poles_batch
from modalid.identify.residues import lsfd
from modalid.synth import synthesize_real
from modalid.data.replicas import percentile_interval

from tests.support.bootstrap_truth import BAND, FREQ_HZ, POLES, ZETA, campaign


@pytest.fixture(scope="module")
def noisy():
    return campaign(7)


# --------------------------------------------------------------------------- the FRF set keeps what is needed


def test_spectra_reproduce_the_frfs_and_survive_the_file(tmp_path, noisy):
    s = noisy
    assert s.spectra is not None and s.spectra.n_used == 9
    lines = np.arange(s.frequency_hz.size)
    H, coh = replica_frfs(s, np.ones((1, s.spectra.n_used)), lines)
    np.testing.assert_allclose(H[0], s.frf, rtol=1e-12)
    np.testing.assert_allclose(coh[0], s.coherence, rtol=1e-10, atol=1e-12)
    back = read_frf_set(write_frf_set(tmp_path / "frf.h5", s))
    np.testing.assert_array_equal(back.spectra.force, s.spectra.force)
    np.testing.assert_array_equal(back.spectra.response, s.spectra.response)
    np.testing.assert_array_equal(back.spectra.input_index, s.spectra.input_index)
    with h5py.File(tmp_path / "frf.h5") as f:
        assert f.attrs["schema_version"] == 2
        assert f["hits/spectra/force"].attrs["units"] == "N"


def test_schema_1_frf_set_still_reads(tmp_path, noisy):
    p = write_frf_set(tmp_path / "frf.h5", noisy)
    with h5py.File(p, "a") as f:
        f.attrs["schema_version"] = 1
        del f["hits/spectra"]
    back = read_frf_set(p)
    assert back.spectra is None
    np.testing.assert_array_equal(back.frf, noisy.frf)


def test_hits_that_measured_different_outputs_are_separate_strata():
    """A roving accelerometer: the hits of one point measured output 2 or output 3, never both."""
    from tests.support.bootstrap_truth import TABLE, TRUTH
    from modalid.frf.estimate import frf_set_from_hits
    from modalid.data import HitLog
    from modalid.simulate import simulate_hit
    rng = np.random.default_rng(0)
    hits = [simulate_hit(TRUTH, None, p, [o], sample_rate_hz=2048.0, n_samples=512, pulse_width_s=2e-3,
                         response_kind="displacement", response_noise=2e-6, seed=rng, hit=k + 1, pretrigger_s=0.005)
            for p in ("1", "2") for k, o in enumerate(("2", "3", "2", "3", "3"))]
    log = HitLog([h.input_point_id for h in hits], [h.hit for h in hits], [True] * 10, [""] * 10)
    s = frf_set_from_hits(hits, TABLE, log=log, progress=False).frf_set
    assert s.frf.shape[1:] == (2, 2) and s.spectra.measured.sum(axis=1).tolist() == [1] * 10
    assert sorted(g.size for g in strata(s.spectra)) == [2, 2, 3, 3]
    H, _ = replica_frfs(s, np.ones((1, 10)), np.arange(s.frequency_hz.size))
    np.testing.assert_allclose(H[0], s.frf, rtol=1e-12)
    W = resample_weights(strata(s.spectra), 10, 50, np.random.default_rng(1))
    Hr, _ = replica_frfs(s, W, np.arange(s.frequency_hz.size))
    assert np.all(np.isfinite(Hr))


def test_converting_the_kind_converts_the_spectra(noisy):
    acc = convert_frf_set(noisy, "accelerance")
    H, _ = replica_frfs(acc, np.ones((1, acc.spectra.n_used)), np.arange(acc.frequency_hz.size))
    np.testing.assert_allclose(H[0], acc.frf, rtol=1e-10)


# --------------------------------------------------------------------------- resampling


def test_stratified_weights_keep_every_stratum_size(noisy):
    groups = strata(noisy.spectra)
    assert sorted(g.size for g in groups) == [3, 3, 3]
    rng = np.random.default_rng(0)
    plain = resample_weights(groups, 9, 500, rng, small_sample=False)
    assert np.all(plain == np.round(plain)) and plain.min() >= 0
    for g in groups:
        np.testing.assert_allclose(plain[:, g].sum(axis=1), 3.0)
    adj = resample_weights(groups, 9, 4000, np.random.default_rng(1), small_sample=True)
    for g in groups:
        np.testing.assert_allclose(adj[:, g].sum(axis=1), 3.0)
    # the adjusted weights have the unbiased variance: var(sum w_h x_h) = n var(x) for x of variance 1
    x = np.random.default_rng(2).normal(size=9)
    for g in groups:
        xc = x[g] - x[g].mean()
        v_plain = np.var(plain[:, g] @ xc)
        v_adj = np.var(adj[:, g] @ xc)
        s2 = xc @ xc / (g.size - 1)
        assert v_adj == pytest.approx(g.size * s2, rel=0.1)
        assert v_plain == pytest.approx((g.size - 1) * s2, rel=0.15)


def test_a_point_with_one_hit_is_held_fixed():
    s = campaign(3, hits=1)
    spec = local_fit(s, BAND, POLES)
    b = bootstrap_modes(spec, 5, progress=False)
    assert b.fixed_points == ("1", "2", "3")
    np.testing.assert_allclose(b.replicas.natural_frequency_hz, np.broadcast_to(b.modal.natural_frequency_hz,
                                                                                  (5, 2)), rtol=1e-10)
    np.testing.assert_allclose(b.modal.natural_frequency_hz, spec.nominal.natural_frequency_hz, rtol=1e-8)


# --------------------------------------------------------------------------- the local refit


def test_refine_poles_recovers_exact_poles_and_matches_lsfd():
    f = np.arange(100.0, 500.0, 2.0)
    rng = np.random.default_rng(4)
    po, pi = rng.normal(size=(1, 2)), rng.normal(size=(4, 2))
    H = synthesize_real(f, FREQ_HZ, ZETA, po, pi, kind="accelerance", lower_residual=np.full((1, 4), 2.0),
                        upper_residual=np.full((1, 4), 1e-8))
    start = POLES * (1 + np.array([3e-3, -2e-3])) + np.array([2.0, -1.0])
    ref = refine_poles_batch(f, H[None], start, "accelerance")
    assert ref.converged[0]
    np.testing.assert_allclose(ref.poles[0], POLES, rtol=1e-9)
    fit = lsfd(f, H, ref.poles[0], "accelerance")
    np.testing.assert_allclose(ref.residues[0], fit.residues, rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(ref.synthesized[0], H, rtol=1e-8, atol=1e-12)


def test_noise_free_replicas_coincide_with_the_nominal_fit():
    s = campaign(5, noise=0.0)
    ident = identify(s, FitSettings(band_hz=BAND, max_order=12), progress=False)
    b = bootstrap_modes(ident, 12, progress=False)
    r, m = b.replicas, b.modal
    assert r.matched.all()
    # the refined nominal and the pLSCF one both hold the truth; the refit's 2 modes + residual terms
    # cannot follow the DFT's aliasing of the blow (a smooth 1-2 % distortion), pLSCF's extra poles can
    np.testing.assert_allclose(m.natural_frequency_hz, FREQ_HZ, rtol=5e-5)
    np.testing.assert_allclose(ident.natural_frequency_hz, FREQ_HZ, rtol=1e-5)
    np.testing.assert_allclose(m.extras["plscf_natural_frequency_hz"][0], ident.natural_frequency_hz)
    np.testing.assert_allclose(r.natural_frequency_hz, np.broadcast_to(m.natural_frequency_hz, (12, 2)), rtol=1e-10)
    np.testing.assert_allclose(r.damping_ratio, np.broadcast_to(m.damping_ratio, (12, 2)), rtol=1e-8)
    np.testing.assert_allclose(r.mode_shape, np.broadcast_to(m.mode_shape, (12, 3, 2)), rtol=1e-8, atol=1e-10)


def test_intervals_shrink_as_hits_are_added():
    def width(hits):
        w = []
        for seed in range(4):
            b = bootstrap_modes(local_fit(campaign(100 + seed, hits=hits), BAND, POLES), 60, seed=seed,
                                progress=False)
            lo, hi = percentile_interval(b.replicas.natural_frequency_hz)
            w.append(hi - lo)
        return np.mean(w, axis=0)
    ratio = width(12) / width(3)
    # 1/sqrt(4) = 0.5 expected (four times the hits)
    assert np.all(ratio < 0.7) and np.all(ratio > 0.3), ratio


def test_coverage_of_the_true_frequencies():
    """40 campaigns of 3 points x 10 hits; the 95 % interval of each frequency holds the truth.

    Tolerance from the binomial distribution: with 40 trials a coverage of 90 %
    (the low end of the 90-99 % the method must reach) gives fewer than
    ``binom.ppf(1e-3, 40, 0.90)`` (30) hits in 0.1 % of runs only.  The
    200-campaign study of the whole pipeline is benchmarks/bench_bootstrap.py.
    """
    n = 40
    hit = np.zeros((n, 2), bool)
    for k in range(n):
        spec = local_fit(campaign(2000 + k, hits=10), BAND, POLES)
        b = bootstrap_modes(spec, 40, seed=k, progress=False)
        lo, hi = percentile_interval(b.replicas.natural_frequency_hz)
        hit[k] = (lo <= FREQ_HZ) & (FREQ_HZ <= hi)
    low = stats.binom.ppf(1e-3, n, 0.90)
    assert np.all(hit.sum(axis=0) >= low), (hit.mean(axis=0), low)


# --------------------------------------------------------------------------- matching, covariance, reports


def test_matching_records_a_missed_mode():
    phi0 = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    f0 = np.array([150.0, 420.0])
    idx, d = _match(f0, phi0, np.array([151.0]), phi0[:, :1])
    assert list(idx) == [0, -1] and np.isnan(d[1])
    idx, _ = _match(f0, phi0, np.array([421.0, 149.0]), phi0[:, ::-1])
    assert list(idx) == [1, 0]
    far = f0[0] * (1 + 2 * MATCH_DISTANCE)
    idx, _ = _match(f0, phi0, np.array([far]), phi0[:, :1])
    assert list(idx) == [-1, -1]


def test_full_refit_matches_the_modes_of_every_replica(noisy):
    ident = identify(noisy, FitSettings(band_hz=BAND, max_order=12), progress=False)
    b = bootstrap_modes(ident, 4, refit="full", progress=False,
                        identify_fn=lambda s: identify(s, FitSettings(band_hz=BAND, max_order=12), progress=False))
    r = b.replicas
    assert r.refit == "full" and r.matched.all()
    assert np.all(np.abs(r.natural_frequency_hz / FREQ_HZ - 1) < 1e-2)
    # without identify_fn the identification reruns with its own settings (FitSettings): the same replicas
    again = bootstrap_modes(ident, 4, refit="full", progress=False).replicas
    np.testing.assert_allclose(again.natural_frequency_hz, r.natural_frequency_hz, rtol=1e-9)
    np.testing.assert_allclose(again.damping_ratio, r.damping_ratio, rtol=1e-7)
    with pytest.raises(FitError, match="needs the identification"):      # a FitSpec carries no settings
        bootstrap_modes(FitSpec.of(ident), 4, refit="full")


def test_without_spectra_the_fit_covariance_stands_in():
    """The parametric stand-in's spread is the true sampling spread of the estimate (24 campaigns)."""
    est, spread = [], []
    for k in range(24):
        s = dataclasses.replace(campaign(500 + k), spectra=None)
        spec = local_fit(s, BAND, POLES)
        b = bootstrap_modes(spec, 40, seed=k, progress=False)
        assert b.replicas.source == "fit-covariance" and b.n_hits == 0
        est.append(spec.nominal.natural_frequency_hz)
        spread.append(np.std(b.replicas.natural_frequency_hz, axis=0))
    assert "covariance of the fit" in format_replicas(spec.nominal, b)
    ratio = np.mean(spread, axis=0) / np.std(est, axis=0)
    # 24 campaigns give the true spread to about +-15 % (one sigma), 40 replicas each spread to +-11 %
    assert np.all((ratio > 0.65) & (ratio < 1.5)), ratio


def test_bad_requests_are_refused(noisy):
    spec = local_fit(noisy, BAND, POLES)
    with pytest.raises(FitError, match="at least 2"):
        bootstrap_modes(spec, 1)
    with pytest.raises(FitError, match="local, full"):
        bootstrap_modes(spec, 4, refit="global")


def test_percentile_interval_of_a_known_distribution():
    from modalid.errors import ValidationError
    z = np.random.default_rng(0).standard_normal((100_000, 2))
    z[::3, 1] = np.nan                                   # missed replicas are ignored
    v = np.column_stack([z, np.full(100_000, np.nan)])
    lo, hi = percentile_interval(v, 0.95)
    # the 2.5 % quantile of 1e5 (6.7e4) normal draws scatters by sqrt(p (1 - p) / n) / pdf = 0.009 (0.011)
    np.testing.assert_allclose(lo[:2], -1.959964, atol=0.05)
    np.testing.assert_allclose(hi[:2], 1.959964, atol=0.05)
    assert np.isnan(lo[2]) and np.isnan(hi[2])
    for bad in (0.0, 1.0, 95, "x"):
        with pytest.raises(ValidationError, match="option --confidence"):
            percentile_interval(v, bad)


def test_a_mode_just_above_the_band_stays_in_the_refit_basis():
    """420 Hz lies 10 % above a 100-380 Hz band: the identification fits it in its widened band and does not
    report it; the bootstrap's refit keeps it in the basis on the same widened band, so its centre holds the
    150 Hz truth as the noise-free nominal does (rtol 5e-5), and does better than a refit without it."""
    from modalid.identify.bootstrap import FitSpec
    s = campaign(5, noise=0.0)
    band = (100.0, 380.0)
    ident = identify(s, FitSettings(band_hz=band, max_order=12), progress=False)
    assert ident.n_modes == 1 and np.size(ident.out_of_band_poles) == 1
    spec = FitSpec.of(ident)
    b = bootstrap_modes(spec, 4, progress=False)
    assert b.replicas.settings["out_of_band_poles"] == 1
    err = abs(b.modal.natural_frequency_hz[0] / FREQ_HZ[0] - 1)
    assert err < 5e-5
    bare = bootstrap_modes(dataclasses.replace(spec, extra_poles=(), fit_band_hz=band), 4, progress=False)
    assert err < abs(bare.modal.natural_frequency_hz[0] / FREQ_HZ[0] - 1)
