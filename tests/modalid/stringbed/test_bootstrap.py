"""Bootstrap of the string bed: resampled COR and static tests refitted through a pluggable fit."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from modalid.errors import FitError
from modalid.data.replicas import StringBedReplicas, fitted_numbers, with_numbers
from modalid.stringbed.bootstrap import bootstrap_stringbed, format_stringbed_replicas
from modalid.stringbed.core import synthesize_cor_tests, synthesize_static_tests
from modalid.stringbed.fit import CorTests, StaticTests, identify_stringbed

from tests.support.bootstrap_truth import SB_TRUTH

SPEEDS = np.linspace(20.0, 30.0, 12)


def lab_tests(seed=0, noise=True):
    c = synthesize_cor_tests("exponential", SB_TRUTH.params, 0.83, SPEEDS, e_bg_noise=0.01 if noise else 0.0,
                             contact_time_noise_s=4e-5 if noise else 0.0, peak_force_noise=0.0, seed=seed)
    n = SPEEDS.size
    cor = CorTests("cor.csv", np.arange(2, n + 2), c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"],
                   c["contact_time_s"], c["peak_force_n"])
    x = np.linspace(0.002, 0.03, 10)
    s = synthesize_static_tests("exponential", SB_TRUTH.params, x, force_noise_n=3.0 if noise else 0.0, seed=seed + 1)
    static = StaticTests("static.csv", np.arange(2, x.size + 2), s["force_n"], s["deflection_m"], s["specimen"])
    return cor, static


def test_noise_free_replicas_coincide():
    cor, static = lab_tests(noise=False)
    fit = identify_stringbed(cor, static)
    boot = bootstrap_stringbed(fit.stringbed, cor, static, n_replicas=8, settings=fit.settings)
    r = boot.replicas
    assert not r.failed.any()
    nominal = fitted_numbers(fit.stringbed)
    for k, name in enumerate(r.names):
        if not name.startswith("dynamic."):      # the dynamic law's are drawn from its fit's covariance
            np.testing.assert_allclose(r.values[:, k], nominal[name], rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(r.column("params.alpha_n"), 98.0, rtol=1e-5)


def test_dynamic_law_draws_follow_its_covariance():
    from modalid.data import DynamicLaw
    from modalid.stringbed.bootstrap import _dynamic_draws
    cov = np.array([[4.0, -1.0], [-1.0, 0.25]])             # alpha_n [N^2], beta_per_m [1/m^2]
    dyn = DynamicLaw("exponential", {"alpha_n": 100.0, "beta_per_m": 50.0}, "kelvin_voigt",
                     {"damping_n_s_per_m": 3.0}, covariance=cov, covariance_names=("alpha_n", "beta_per_m"))
    drawn = ("dynamic.elastic_params.alpha_n", "dynamic.elastic_params.beta_per_m")
    d, words = _dynamic_draws(dyn, drawn, 20000, np.random.default_rng(0))
    assert words.startswith("drawn from the covariance")
    logs = np.log(d)
    np.testing.assert_allclose(np.cov(logs.T), cov / np.outer([100.0, 50.0], [100.0, 50.0]), rtol=0.05)
    np.testing.assert_allclose(np.exp(np.median(logs, axis=0)), [100.0, 50.0], rtol=1e-3)
    assert np.all(d > 0)
    wild = DynamicLaw("exponential", {"alpha_n": 0.3, "beta_per_m": 290.0}, "kelvin_voigt", {"damping_n_s_per_m": 3.0},
                      covariance=np.diag([4.0, 100.0]), covariance_names=("alpha_n", "beta_per_m"))
    d, words = _dynamic_draws(wild, drawn, 400, np.random.default_rng(0))
    assert np.all(d[:, 0] == 0.3) and "held at the fit: alpha_n (6.67)" in words
    assert np.std(np.log(d[:, 1])) == pytest.approx(10.0 / 290.0, rel=0.15)


def test_the_spread_agrees_with_the_linearised_standard_errors():
    cor, static = lab_tests(seed=4)
    fit = identify_stringbed(cor, static, law_source="dynamic", timedomain_law=False)
    boot = bootstrap_stringbed(fit.stringbed, cor, None, n_replicas=120, settings=fit.settings)
    se = fit.stringbed.standard_errors
    for name in ("alpha_n", "beta_per_m"):
        ratio = np.std(boot.replicas.column(f"params.{name}")) / se[name]
        assert 0.6 < ratio < 1.6, (name, ratio)
    ratio = np.std(boot.replicas.column("e_bg_intercept")) / se["e_bg_intercept"]
    assert 0.6 < ratio < 1.4
    text = format_stringbed_replicas(fit.stringbed, boot)
    assert "12 COR with contact time" in text and "(e_bg_slope_s_per_m: 0 in the model)" in text


def test_the_fit_is_pluggable_and_the_strata_keep_their_sizes():
    cor, static = lab_tests(seed=2)
    seen = []

    def fit(c, s):
        seen.append((len(c), int(s.mask("ball_on_strings").sum())))
        import dataclasses
        return dataclasses.replace(SB_TRUTH, e_bg_intercept=float(np.mean(c.e_bg)))
    boot = bootstrap_stringbed(SB_TRUTH, cor, static, fit=fit, n_replicas=30, seed=5)
    assert set(seen) == {(12, 10)}
    e = boot.replicas.column("e_bg_intercept")
    assert np.std(e) > 0 and abs(np.mean(e) - np.mean(cor.e_bg)) < 0.003
    again = bootstrap_stringbed(SB_TRUTH, cor, static, fit=fit, n_replicas=30, seed=5)
    np.testing.assert_array_equal(again.replicas.values, boot.replicas.values)


def test_failed_refits_are_recorded_not_dropped():
    cor, static = lab_tests(seed=3)
    calls = {"n": 0}

    def fit(c, s):
        calls["n"] += 1
        if calls["n"] % 3 == 0:
            raise FitError("too few distinct speeds")
        return SB_TRUTH
    boot = bootstrap_stringbed(SB_TRUTH, cor, static, fit=fit, n_replicas=9)
    assert boot.replicas.failed.sum() == 3
    assert np.all(np.isnan(boot.replicas.values[boot.replicas.failed]))
    assert boot.replicas.settings["failed_reasons"] == {"too few distinct speeds": 3}

    def never(c, s):
        raise FitError("no")
    with pytest.raises(FitError, match="every one of the 4 refits failed"):
        bootstrap_stringbed(SB_TRUTH, cor, static, fit=never, n_replicas=4)


@dataclass(frozen=True)
class _Inner:
    elastic_params: dict
    ball_mass_kg: float = 0.057


@dataclass(frozen=True)
class _Outer:
    params: dict
    e_bg_intercept: float
    dynamic: _Inner = field(default_factory=lambda: _Inner({"alpha_n": 1.0}))
    law: str = "exponential"


def test_fitted_numbers_walk_nested_laws_and_round_trip():
    o = _Outer({"alpha_n": 98.0, "beta_per_m": 57.7}, 0.83, _Inner({"alpha_n": 120.0, "damping_s_per_m": 0.1}))
    nums = fitted_numbers(o)
    assert nums == {"params.alpha_n": 98.0, "params.beta_per_m": 57.7, "e_bg_intercept": 0.83,
                    "dynamic.elastic_params.alpha_n": 120.0, "dynamic.elastic_params.damping_s_per_m": 0.1}
    back = with_numbers(o, {"params.alpha_n": 90.0, "dynamic.elastic_params.alpha_n": 110.0})
    assert back.params == {"alpha_n": 90.0, "beta_per_m": 57.7} and back.dynamic.elastic_params["alpha_n"] == 110.0
    assert back.dynamic.ball_mass_kg == 0.057 and back.law == "exponential"
    reps = StringBedReplicas(names=("params.alpha_n",), values=np.array([[97.0], [np.nan]]), failed=[False, True])
    assert reps.stringbed(SB_TRUTH, 0).params["alpha_n"] == 97.0 and reps.stringbed(SB_TRUTH, 1) is SB_TRUTH
