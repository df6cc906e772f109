"""The dynamic string-bed law: integration against an independent solver, recovery of several
hysteresis laws from their integrated COR tests, the pure fit function, the CLI."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from modalid.errors import FitError
from modalid.model.file import read_model
from modalid.physics.clamped import integrate_clamped
from modalid.physics.laws import hunt_crossley_number
from modalid.stringbed.dynamic import fit_dynamic_law

from tests.support import dynamic_truth as dt  # noqa: E402

SPEEDS = np.linspace(12.0, 36.0, 12)


@pytest.mark.parametrize("elastic,ep,damping,dp,truth,steps", [
    ("exponential", {"alpha_n": 250.0, "beta_per_m": 50.0}, "hunt_crossley", {"damping_s_per_m": 0.01},
     dt.HuntCrossleyExp(250.0, 50.0, 0.01), None),
    ("power", {"k_n_per_m_p": 2.5e5, "exponent": 1.6}, "hunt_crossley", {"damping_s_per_m": 0.012},
     dt.HuntCrossleyPower(2.5e5, 1.6, 0.012), None),
    # F_h ~ x^0.6 at first contact is not smooth there and RK4 loses order (e off by 1.3e-5 at the default
    # 60 steps, 1.8e-6 at 200, 2e-7 at 800): compared at 800 steps
    ("exponential", {"alpha_n": 98.0, "beta_per_m": 64.0}, "hunt_crossley_force",
     {"damping_s_per_m": 0.0093, "damping_force_exponent": 0.6}, dt.ForcePowerExp(98.0, 64.0, 0.0093, 0.6), 800),
])
def test_clamped_integration_matches_solve_ivp(elastic, ep, damping, dp, truth, steps):
    kw = {} if steps is None else {"steps": steps}
    r = integrate_clamped(elastic, ep, damping, dp, SPEEDS, dt.M_BALL, **kw)
    ref = np.array([dt.clamped(truth, s) for s in SPEEDS])
    np.testing.assert_allclose(r["cor"], ref[:, 0], atol=2e-6)
    np.testing.assert_allclose(r["contact_time_s"], ref[:, 1], rtol=2e-6)


def test_hunt_crossley_cor_depends_on_c_times_speed_only():
    e = np.array([0.6, 0.8, 0.9])
    a = hunt_crossley_number(e)
    for U in (10.0, 30.0):
        r = integrate_clamped("exponential", {"alpha_n": 250.0, "beta_per_m": 50.0}, "hunt_crossley",
                              {"damping_s_per_m": a / U}, np.full(3, U), dt.M_BALL, steps=200)
        np.testing.assert_allclose(r["cor"], e, atol=1e-7)


def test_rate_independent_loop_returns_its_energy_fraction_at_any_speed_and_mass():
    """hunt_crossley_rate with q = 0 loads on (1 + c) F_el and unloads on (1 - c) F_el: e^2 = (1 - c) / (1 + c)."""
    c = 0.2
    for m in (0.057, 0.02):
        r = integrate_clamped("power", {"k_n_per_m_p": 2.5e5, "exponent": 1.6}, "hunt_crossley_rate",
                              {"damping_coefficient": c, "damping_rate_exponent": 0.0}, np.array([8.0, 20.0, 40.0]),
                              m, steps=400)
        np.testing.assert_allclose(r["cor"], np.sqrt((1 - c) / (1 + c)), atol=2e-5)
    # q = 1 is Hunt-Crossley
    a = integrate_clamped("exponential", {"alpha_n": 250.0, "beta_per_m": 50.0}, "hunt_crossley_rate",
                          {"damping_coefficient": 0.01, "damping_rate_exponent": 1.0}, SPEEDS, dt.M_BALL)
    b = integrate_clamped("exponential", {"alpha_n": 250.0, "beta_per_m": 50.0}, "hunt_crossley",
                          {"damping_s_per_m": 0.01}, SPEEDS, dt.M_BALL)
    np.testing.assert_allclose(a["cor"], b["cor"], rtol=1e-12)


def test_kelvin_voigt_linear_spring_cor_is_the_damped_oscillator_s():
    """Linear spring + dashpot, ball leaving when the force vanishes: the textbook COR of the damped oscillator."""
    k, d, m = 3.0e4, 6.0, dt.M_BALL
    wn, zeta = np.sqrt(k / m), d / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - zeta ** 2)
    r = integrate_clamped("power", {"k_n_per_m_p": k, "exponent": 1.0 + 1e-12}, "kelvin_voigt",
                          {"damping_n_s_per_m": d}, np.array([20.0]), m, steps=400)
    # x = (U/wd) e^{-zeta wn t} sin(wd t); F = k x + d x' = 0 at tan(wd t) = 2 zeta sqrt(1-zeta^2) / (2 zeta^2 - 1)
    t_sep = (np.pi - np.arctan2(2 * zeta * np.sqrt(1 - zeta ** 2), 1 - 2 * zeta ** 2)) / wd
    xdot = 20.0 * np.exp(-zeta * wn * t_sep) * (np.cos(wd * t_sep) - zeta * wn / wd * np.sin(wd * t_sep))
    np.testing.assert_allclose(r["contact_time_s"], t_sep, rtol=1e-6)
    np.testing.assert_allclose(r["cor"], -xdot / 20.0, rtol=1e-6)
    assert r["separation_deformation_m"][0] > 0


@pytest.mark.parametrize("name,truth", [("hc_exp", dt.HuntCrossleyExp()), ("hc_power", dt.HuntCrossleyPower()),
                                        ("kelvin_voigt", dt.KelvinVoigt()), ("series", dt.Series(c_b=0.05)),
                                        ("linear_kelvin_voigt", dt.KelvinVoigt(k=2.8e4, k3=0.0, d=5.0)),
                                        ("load_unload", dt.LoadUnload()), ("force_power", dt.ForcePowerExp())])
def test_fit_reproduces_tests_of_several_hysteresis_laws(name, truth):
    """Tests made by integrating laws of other forms (incl. ball and strings in series): every test's
    contact time within 3 % and e_BG within 0.01 of the truth when the fitted law is integrated."""
    c = dt.cor_tests(truth, SPEEDS, e_noise=0.003, tc_noise_relative=0.005, seed=11)
    f = fit_dynamic_law(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"], c["contact_time_s"], dt.M_BALL)
    assert np.max(np.abs(f.integrated_contact_time_s / c["tc_true"] - 1)) < 0.03
    assert np.max(np.abs(f.integrated_e_bg - c["e_true"])) < 0.01
    # the stored quality is that of the integrated law against the (noisy) tests
    np.testing.assert_allclose(f.law.quality["contact_time_max_relative"],
                               np.max(np.abs(f.integrated_contact_time_s / c["contact_time_s"] - 1)))
    assert f.law.covariance.shape == (len(f.law.names),) * 2
    assert all(np.isfinite(v) and v >= 0 for v in f.law.standard_errors.values())


def test_fit_recovers_the_parameters_of_its_own_family_within_their_uncertainty():
    truth = dt.HuntCrossleyPower(2.5e5, 1.6, 0.012)
    c = dt.cor_tests(truth, SPEEDS, e_noise=0.002, tc_noise_relative=0.003, seed=7)
    f = fit_dynamic_law(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"], c["contact_time_s"], dt.M_BALL,
                        elastic="power", damping="hunt_crossley")
    p, se = f.law.params, f.law.standard_errors
    for k, true in (("exponent", 1.6), ("damping_s_per_m", 0.012)):
        assert abs(p[k] - true) < 4 * se[k] + 1e-9, (k, p[k], se[k])
    assert se["exponent"] < 0.2


def test_force_power_hysteresis_recovers_its_exponent_and_holds_its_limits():
    """hunt_crossley_force: n = 1 is Hunt-Crossley; fitted to its own tests it gives back c and n."""
    ep = {"alpha_n": 98.0, "beta_per_m": 64.0}
    a = integrate_clamped("exponential", ep, "hunt_crossley_force",
                          {"damping_s_per_m": 0.01, "damping_force_exponent": 1.0}, SPEEDS, dt.M_BALL)
    b = integrate_clamped("exponential", ep, "hunt_crossley", {"damping_s_per_m": 0.01}, SPEEDS, dt.M_BALL)
    np.testing.assert_allclose(a["cor"], b["cor"], rtol=1e-12)
    truth = dt.ForcePowerExp(98.0, 64.0, 0.0093, 0.6)
    c = dt.cor_tests(truth, SPEEDS, e_noise=0.002, tc_noise_relative=0.003, seed=5)
    f = fit_dynamic_law(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"], c["contact_time_s"], dt.M_BALL,
                        elastic="exponential", damping="hunt_crossley_force")
    p, se = f.law.params, f.law.standard_errors
    for k, true in (("damping_force_exponent", 0.6), ("damping_s_per_m", 0.0093), ("beta_per_m", 64.0)):
        assert abs(p[k] - true) < 4 * se[k] + 1e-9, (k, p[k], se[k])
    assert se["damping_force_exponent"] < 0.2


def test_static_points_that_disagree_are_left_out_with_a_note():
    truth = dt.HuntCrossleyExp()
    c = dt.cor_tests(truth, SPEEDS, e_noise=0.002, tc_noise_relative=0.004, seed=2)
    x = np.linspace(0.002, 0.03, 10)
    soft = 0.4 * 250.0 * np.expm1(50.0 * x)            # a static bed much softer than in the impact
    f = fit_dynamic_law(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"], c["contact_time_s"], dt.M_BALL,
                        static_deflection_m=x, static_force_n=soft)
    assert f.law.quality["static_points_used"] == 0 and "disagree" in f.notes[0]
    same = 250.0 * np.expm1(50.0 * x) * (1 + 0.01 * np.random.default_rng(0).standard_normal(x.size))
    g = fit_dynamic_law(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"], c["contact_time_s"], dt.M_BALL,
                        static_deflection_m=x, static_force_n=same, elastic="exponential", damping="hunt_crossley")
    assert g.law.quality["static_points_used"] == x.size and not g.notes


def test_fit_refuses_without_contact_times_or_static_points():
    with pytest.raises(FitError, match="needs contact times"):
        fit_dynamic_law([20.0, 25.0, 30.0], [16.0, 20.0, 24.0], [np.nan] * 3, dt.M_BALL)


def test_cli_fits_prints_plots_and_stores_the_dynamic_law(tmp_path):
    c = dt.cor_tests(dt.HuntCrossleyExp(), SPEEDS, e_noise=0.002, tc_noise_relative=0.004, seed=1)
    csv = tmp_path / "cor.csv"
    rows = ["inbound_speed_m_per_s,rebound_speed_m_per_s,contact_time_s"]
    rows += [f"{a:.4f},{b:.4f},{t:.7f}" for a, b, t in zip(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"],
                                                          c["contact_time_s"])]
    csv.write_text("\n".join(rows) + "\n")
    out = tmp_path / "sb.h5"
    r = subprocess.run([sys.executable, "-m", "modalid.cli", "stringbed", str(csv), "--timedomain-damping",
                        "hunt_crossley", "--plots", str(tmp_path / "plots"), "-o", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "time-domain law (fitted by integrating the tests)" in r.stdout
    assert "Tc measured [ms]" in r.stdout
    assert (tmp_path / "plots" / "stringbed_timedomain_law.png").stat().st_size > 1000
    d = read_model(out, require=("stringbed",)).stringbed.dynamic
    assert d.damping_law == "hunt_crossley"
    assert d.quality["contact_time_max_relative"] < 0.03


def test_a_force_that_vanishes_inside_the_last_step_ends_the_contact_there():
    """hunt_crossley_force with n < 1: F_el + F_h returns to zero about 1 mm before x does, inside one of the
    default 60 steps, while at x = 0 the force is exactly 0.  The contact ends at the force's root: the default
    integration matches an 800-step one to 1e-4 in Tc at every n, and Tc moves smoothly with n."""
    ep = {"alpha_n": 98.0, "beta_per_m": 57.7}
    speeds = np.array([15.7, 16.5, 17.2])
    tcs = []
    for n in (0.570, 0.571, 0.572):
        dp = {"damping_s_per_m": 0.0083, "damping_force_exponent": n}
        a = integrate_clamped("exponential", ep, "hunt_crossley_force", dp, speeds, dt.M_BALL)
        b = integrate_clamped("exponential", ep, "hunt_crossley_force", dp, speeds, dt.M_BALL, steps=800)
        np.testing.assert_allclose(a["contact_time_s"], b["contact_time_s"], rtol=1e-4)
        assert np.all(a["separation_deformation_m"] > 5e-4)
        tcs.append(a["contact_time_s"])
    d1, d2 = tcs[1] - tcs[0], tcs[2] - tcs[1]
    np.testing.assert_allclose(d1, d2, rtol=0.05)                # smooth: equal steps in n, equal steps in Tc
