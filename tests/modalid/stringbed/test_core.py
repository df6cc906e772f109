"""String-bed physics and fits: analytic checks, Kawazoe regression, recovery of known truths."""
from __future__ import annotations

import math

import numpy as np
import pytest

from modalid.physics.contact import contact_constant as impact_constant
from modalid.physics.contact import contact_stiffness
from modalid.physics.contact import contact_stiffness_root
from modalid.physics.contact import contact_time_of_law as contact_time
from modalid.physics.laws import LAWS
from modalid.stringbed.fit import (compare_laws, cor_quantities, default_stringbed, fit_e_bg, fit_law_combined,
                               fit_law_contact_times, fit_law_static, flag_outliers, outlier_threshold,
                               studentized_residuals, synthesize_cor_tests, synthesize_static_tests)

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

M_B = 0.057
EXP = {"alpha_n": 98.0, "beta_per_m": 57.7}
POW = {"k_n_per_m_p": 2.0e6, "exponent": 1.8}
SPEEDS = np.linspace(16.0, 34.0, 14)


def _fit_cor(law, truth, seed, e_bg=0.83, **kw):
    c = synthesize_cor_tests(law, truth, e_bg, SPEEDS, M_B, seed=seed, **kw)
    e = c["rebound_speed_m_per_s"] / c["inbound_speed_m_per_s"]
    return c, e, fit_law_contact_times(law, c["inbound_speed_m_per_s"], e, c["contact_time_s"], M_B)


# --------------------------------------------------------------------------- physics


@pytest.mark.parametrize("law,params", [("exponential", EXP), ("power", POW)])
def test_contact_stiffness_solves_seed_eqs_1_2(law, params):
    C = np.array([0.5, 2.0, 4.0, 8.0])
    K = contact_stiffness(C, law, params)
    # F_mean = C sqrt(K) (eq. 1) equals f(K) (eq. 2)
    np.testing.assert_allclose(LAWS[law].force_of_stiffness(K, **params), C * np.sqrt(K), rtol=1e-12)
    np.testing.assert_allclose(contact_stiffness_root(C, law, params), K, rtol=1e-9)


def test_kawazoe_contact_times_of_the_default_law():
    """3.8 ms at 20 m/s and 2.8 ms at 30 m/s, centre impact, m_B 57 g, M_r 0.2 kg (+-0.1 ms)."""
    sb = default_stringbed()
    for U, published in ((20.0, 3.8e-3), (30.0, 2.8e-3)):
        Tc = float(contact_time(sb.law, sb.params, U, sb.e_bg(U), M_B, reduced_mass_kg=0.2))
        assert abs(Tc - published) <= 0.1e-3, (U, Tc)
    # and by hand, the closed form of docs/equations.rst §3
    C = 20.0 * 1.83 * math.sqrt(M_B) / (math.pi * math.sqrt(1 + M_B / 0.2))
    sK = 57.7 / 2 * (C + math.sqrt(C * C + 4 * 98 / 57.7))
    assert math.pi * math.sqrt(M_B / (sK ** 2 * (1 + M_B / 0.2))) == pytest.approx(
        float(contact_time("exponential", EXP, 20.0, 0.83, M_B, 0.2)), rel=1e-12)
    assert sb.speed_min_m_per_s == 20.0 and sb.speed_max_m_per_s == 30.0 and sb.source.startswith("default")


def test_noise_free_cor_tests_lie_on_the_law():
    c = synthesize_cor_tests("exponential", EXP, (0.86, -0.001), SPEEDS, M_B, e_bg_noise=0.0,
                             contact_time_noise_s=0.0, peak_force_noise=0.0)
    e, K, F = cor_quantities(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"], c["contact_time_s"], M_B)
    np.testing.assert_allclose(e, 0.86 - 0.001 * SPEEDS, rtol=1e-12)
    np.testing.assert_allclose(F, K / EXP["beta_per_m"] - EXP["alpha_n"], rtol=1e-9)   # F_GB = K / beta - alpha
    np.testing.assert_allclose(c["peak_force_n"], math.pi * F / 2, rtol=1e-12)         # half-sine
    np.testing.assert_allclose(impact_constant(SPEEDS, e, M_B) * np.sqrt(K), F, rtol=1e-9)
    fit = fit_law_contact_times("exponential", c["inbound_speed_m_per_s"], e, c["contact_time_s"], M_B)
    for k, v in EXP.items():
        assert fit.params[k] == pytest.approx(v, rel=1e-6)


# --------------------------------------------------------------------------- recovery with noise


@pytest.mark.parametrize("law,truth", [("exponential", EXP), ("power", POW)])
def test_contact_time_fit_recovers_the_law_within_3_sigma(law, truth):
    _, _, fit = _fit_cor(law, truth, seed=5, contact_time_noise_s=4e-5, speed_noise=0.003)
    assert fit.domain == "contact_time_s" and fit.n == SPEEDS.size
    for k, v in truth.items():
        assert abs(fit.params[k] - v) < 3 * fit.standard_errors[k], (k, fit.params[k], fit.standard_errors[k])
    assert 2e-5 < fit.rms < 8e-5          # the 40 us timing noise is seen as such
    assert fit.covariance.shape == (2, 2) and np.allclose(fit.covariance, fit.covariance.T)


def test_contact_time_fit_standard_errors_are_realistic():
    """Over 100 seeds the pulls (fit - truth) / sigma have mean ~0 and spread ~1."""
    pulls = []
    for seed in range(100):
        _, _, fit = _fit_cor("exponential", EXP, seed, contact_time_noise_s=4e-5)
        pulls.append([(fit.params[k] - EXP[k]) / fit.standard_errors[k] for k in EXP])
    pulls = np.array(pulls)
    # the mean of 100 pulls has a standard error of about 0.11
    assert np.all(np.abs(pulls.mean(axis=0)) < 0.35), pulls.mean(axis=0)
    # t-distributed with 12 dof: std ~1.1 (measured 1.09 over 200 seeds); allow the sampling spread
    assert np.all((pulls.std(axis=0) > 0.85) & (pulls.std(axis=0) < 1.35)), pulls.std(axis=0)
    assert np.mean(np.abs(pulls) < 2) > 0.85


@pytest.mark.parametrize("law,truth", [("exponential", EXP), ("power", POW)])
def test_static_fit_recovers_the_law(law, truth):
    pulls = []
    for seed in range(25):
        s = synthesize_static_tests(law, truth, np.linspace(0.002, 0.044, 12), force_noise_n=3.0, seed=seed)
        fit = fit_law_static(law, s["deflection_m"], s["force_n"])
        pulls.append([(fit.params[k] - truth[k]) / fit.standard_errors[k] for k in truth])
        assert 1.0 < fit.rms < 5.5
    pulls = np.array(pulls)
    assert np.all(np.abs(pulls) < 4.0)
    assert np.all(np.abs(pulls.mean(axis=0)) < 0.6) and np.all(pulls.std(axis=0) < 1.5)


def test_combined_fit_is_consistent_and_tighter():
    c, e, dyn = _fit_cor("exponential", EXP, seed=3, contact_time_noise_s=4e-5)
    s = synthesize_static_tests("exponential", EXP, np.linspace(0.002, 0.044, 12), force_noise_n=3.0, seed=4)
    st = fit_law_static("exponential", s["deflection_m"], s["force_n"])
    comb = fit_law_combined("exponential", dyn, st, c["inbound_speed_m_per_s"], e, c["contact_time_s"], M_B,
                            s["deflection_m"], s["force_n"])
    assert comb.n == dyn.n + st.n and comb.domain == "combined"
    for k, v in EXP.items():
        assert abs(comb.params[k] - v) < 3 * comb.standard_errors[k]
        assert comb.standard_errors[k] <= min(dyn.standard_errors[k], st.standard_errors[k]) * 1.05
    d = compare_laws(dyn, st, 25.0, 0.83, M_B)
    assert d.sigma < 3 and abs(d.contact_time_relative) < 0.02


def test_compare_laws_detects_a_stiffer_static_law():
    c, e, dyn = _fit_cor("exponential", EXP, seed=3, contact_time_noise_s=4e-5)
    stiff = {"alpha_n": 98.0, "beta_per_m": 50.0}
    s = synthesize_static_tests("exponential", stiff, np.linspace(0.002, 0.05, 12), force_noise_n=3.0, seed=4)
    st = fit_law_static("exponential", s["deflection_m"], s["force_n"])
    d = compare_laws(dyn, st, 25.0, 0.83, M_B)
    assert d.sigma > 5 and d.p_value < 1e-6
    # a softer law (smaller beta) means a longer contact
    assert d.contact_time_static_s > d.contact_time_dynamic_s


@pytest.mark.parametrize("model", ["constant", "linear"])
def test_e_bg_fit_recovers_truth_with_realistic_errors(model):
    a, b = (0.83, 0.0) if model == "constant" else (0.88, -0.002)
    pulls, slope_pulls = [], []
    for seed in range(40):
        c = synthesize_cor_tests("exponential", EXP, (a, b), SPEEDS, M_B, e_bg_noise=0.01, seed=seed)
        f = fit_e_bg(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"] / c["inbound_speed_m_per_s"], model)
        pulls.append((f.intercept - a) / f.standard_errors["e_bg_intercept"])
        if model == "linear":
            slope_pulls.append((f.slope_s_per_m - b) / f.standard_errors["e_bg_slope_s_per_m"])
        else:
            assert f.slope_s_per_m == 0.0 and f.names == ("e_bg_intercept",)
        assert 0.005 < f.rms < 0.016
        assert (f.speed_min_m_per_s, f.speed_max_m_per_s) == (SPEEDS.min(), SPEEDS.max())
    for p in (pulls, slope_pulls) if model == "linear" else (pulls,):
        # Student's t with n - p dof: median |pull| 0.69 (Gaussian 0.674); heavy tails, so the
        # spread is checked by the median, and a few beyond 3 sigma are expected
        p = np.array(p)
        assert abs(np.median(p)) < 0.4 and 0.5 < np.median(np.abs(p)) < 0.95, p
        assert np.mean(np.abs(p) < 3) >= 0.9 and np.all(np.abs(p) < 7)


def test_e_bg_band_matches_covariance():
    c = synthesize_cor_tests("exponential", EXP, (0.88, -0.002), SPEEDS, M_B, seed=1)
    f = fit_e_bg(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"] / c["inbound_speed_m_per_s"], "linear")
    assert f.standard_error_at(0.0) == pytest.approx(f.standard_errors["e_bg_intercept"])
    # the band is narrowest near the mean speed
    se = f.standard_error_at(SPEEDS)
    assert abs(SPEEDS[np.argmin(se)] - SPEEDS.mean()) < 2.0


# --------------------------------------------------------------------------- outliers and refusals


def test_outlier_flagging_finds_an_injected_outlier_and_spares_clean_data():
    false_flags = 0
    for seed in range(30):
        c = synthesize_cor_tests("exponential", EXP, 0.83, SPEEDS, M_B, seed=seed)
        e = c["rebound_speed_m_per_s"] / c["inbound_speed_m_per_s"]
        false_flags += int(flag_outliers(fit_e_bg(SPEEDS, e).residuals, 1).any())
        e_bad = e.copy()
        e_bad[6] -= 0.08  # an 8-sigma miss
        flags = flag_outliers(fit_e_bg(SPEEDS, e_bad).residuals, 1)
        assert flags[6] and flags.sum() == 1
    assert false_flags <= 5   # about 5 % of clean data sets show a false flag by design
    # Bonferroni threshold of Student's t grows with n and is never below 3.5
    assert outlier_threshold(10, 2) > outlier_threshold(200, 2) >= 3.5
    assert np.all(studentized_residuals(np.zeros(5), 1) == 0)


def test_fits_refuse_too_few_points_and_a_single_speed():
    from modalid.errors import FitError
    with pytest.raises(FitError, match="at least 3"):
        fit_law_contact_times("exponential", [20.0, 25.0], [0.83, 0.83], [3.6e-3, 3.2e-3], M_B)
    with pytest.raises(FitError, match="one speed"):
        fit_e_bg([20.0, 20.0, 20.0], [0.82, 0.83, 0.84], "linear")
    with pytest.raises(FitError, match="at least 2"):
        fit_e_bg([20.0], [0.83], "constant")


def test_contact_time_domain_fit_beats_regressing_f_mean_on_k():
    """Why the law is fitted in the Tc domain: with 0.1 ms timing noise, an ordinary regression of
    F_mean on K (both from Tc) is biased and scatters more; the Tc-domain fit is unbiased."""
    naive, tcfit = [], []
    for seed in range(150):
        c = synthesize_cor_tests("exponential", EXP, 0.83, SPEEDS, M_B, seed=seed, contact_time_noise_s=1e-4)
        e, K, F = cor_quantities(SPEEDS, c["rebound_speed_m_per_s"], c["contact_time_s"], M_B)
        slope, icpt = np.polyfit(K, F, 1)
        naive.append([-icpt, 1 / slope])
        f = fit_law_contact_times("exponential", SPEEDS, e, c["contact_time_s"], M_B)
        tcfit.append([f.params["alpha_n"], f.params["beta_per_m"]])
    naive, tcfit = np.array(naive), np.array(tcfit)
    truth = np.array([EXP["alpha_n"], EXP["beta_per_m"]])
    sem_t = tcfit.std(axis=0) / np.sqrt(len(tcfit))
    sem_n = naive.std(axis=0) / np.sqrt(len(naive))
    assert np.all(np.abs(tcfit.mean(axis=0) - truth) < 3 * sem_t)           # unbiased
    assert naive.mean(axis=0)[1] - truth[1] > 4 * sem_n[1]                   # beta biased high
    assert np.all(tcfit.std(axis=0) < 0.85 * naive.std(axis=0))              # and tighter


def test_sigma_of_a_tail_beyond_the_smallest_double():
    """z of a normal tail probability, in log space: the exact quantile where it resolves, the asymptotic
    series beyond (30 sigma exact; 200 sigma from log q = log P(Z > 200) by the series to 1e-4)."""
    import math

    from scipy import stats

    from modalid.stringbed.core import _sigma_of_log_tail
    assert _sigma_of_log_tail(math.log(0.025)) == pytest.approx(1.959964, abs=1e-6)
    assert _sigma_of_log_tail(float(stats.norm.logsf(30.0))) == pytest.approx(30.0, rel=1e-9)
    log_q = -200.0 ** 2 / 2 - math.log(200.0 * math.sqrt(2 * math.pi))      # Mills' ratio, P(Z > 200)
    assert _sigma_of_log_tail(log_q) == pytest.approx(200.0, rel=1e-4)
    assert _sigma_of_log_tail(-math.inf) == math.inf
