"""Contact solve of seed eqs. 1-3 (docs/equations.rst §2-4): hand calculations, closed form vs root
solve, Kawazoe's contact times, impulse identity, deformation split."""
from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.support.impact_models import default_stringbed  # noqa: E402

from impact import contact  # noqa: E402
from modalid.physics.laws import LAWS  # noqa: E402

M_B = 0.057


def test_approach_speed_and_e_bg():
    assert contact.approach_speed(10.0, 20.0) == 30.0
    sb = default_stringbed(e_bg_model="linear", e_bg_intercept=0.9, e_bg_slope_s_per_m=-0.002)
    assert contact.string_bed_cor(sb, 25.0) == pytest.approx(0.85)


def test_contact_constant_hand_calculation():
    # U=20, e_BG=0.83, m_B=0.057, M_r=0.2: C = 20*1.83*sqrt(0.057)/(pi*sqrt(1.285))
    c = contact.contact_constant(20.0, 0.83, M_B, 0.2)
    assert c == pytest.approx(20 * 1.83 * np.sqrt(0.057) / (np.pi * np.sqrt(1 + 0.057 / 0.2)), rel=1e-15)


def test_exponential_closed_form_solves_eqs_1_and_2():
    C = np.linspace(0.5, 6.0, 23)
    K = contact.stiffness_exponential(C, 98.0, 57.7)
    f_eq1 = C * np.sqrt(K)              # eq. 1
    f_eq2 = K / 57.7 - 98.0             # eq. 2 for the exponential law
    assert np.allclose(f_eq1, f_eq2, rtol=1e-13)


def test_root_solve_agrees_with_closed_form_exponential():
    C = np.geomspace(0.1, 20.0, 50)
    k_closed = contact.stiffness_exponential(C, 98.0, 57.7)
    k_root = contact.stiffness_root(C, "exponential", {"alpha_n": 98.0, "beta_per_m": 57.7})
    assert np.allclose(k_root, k_closed, rtol=1e-11)


def test_root_solve_power_law_against_its_closed_form():
    # F = k x^p, K = p k x^(p-1): F = C sqrt(K) -> x^((p+1)/2) = C sqrt(p / k)
    k, p = 2.0e6, 1.6
    C = np.array([0.7, 2.4, 5.0])
    x = (C * np.sqrt(p / k)) ** (2 / (p + 1))
    K_expected = p * k * x ** (p - 1)
    K = contact.stiffness_root(C, LAWS["power"], {"k_n_per_m_p": k, "exponent": p})
    assert np.allclose(K, K_expected, rtol=1e-11)
    sb = default_stringbed(law="power", params={"k_n_per_m_p": k, "exponent": p})
    assert np.allclose(contact.contact_stiffness(C, sb), K_expected, rtol=1e-11)


@pytest.mark.parametrize("k, p", [(2.0e6, 1.6), (1.0e5, 1.05), (1.0e9, 3.0), (50.0, 1.01)])
def test_root_solve_over_six_decades_of_c(k, p):
    C = np.geomspace(1e-3, 1e2, 400)
    x = (C * np.sqrt(p / k)) ** (2 / (p + 1))
    K = contact.stiffness_root(C, "power", {"k_n_per_m_p": k, "exponent": p})
    assert np.allclose(K, p * k * x ** (p - 1), rtol=1e-11)
    for alpha, beta in ((98.0, 57.7), (1.0, 200.0), (1000.0, 10.0)):
        K = contact.stiffness_root(C, "exponential", {"alpha_n": alpha, "beta_per_m": beta})
        assert np.allclose(K, contact.stiffness_exponential(C, alpha, beta), rtol=1e-11)


@pytest.mark.parametrize("speed, expected_ms", [(20.0, 3.8), (30.0, 2.8)])
def test_kawazoe_contact_times(speed, expected_ms):
    """Kawazoe's predicted centre-impact contact times, 55 lb, M_r = 0.2 kg (docs/defaults.rst)."""
    sb = default_stringbed()
    e = contact.string_bed_cor(sb, speed)
    C = contact.contact_constant(speed, e, M_B, 0.2)
    tc = contact.contact_time(contact.contact_stiffness(C, sb), M_B, 0.2)
    assert tc * 1e3 == pytest.approx(expected_ms, abs=0.05)


def test_contact_time_hand_calculation():
    # K = 30000, m_B = 0.057, M_r = 0.057 (equal masses): Tc = pi sqrt(0.057 / (2 * 30000))
    assert contact.contact_time(30000.0, 0.057, 0.057) == pytest.approx(np.pi * np.sqrt(0.057 / 60000), rel=1e-15)


def test_peak_force_and_impulse_identity():
    sb = default_stringbed()
    U = np.linspace(5, 60, 12)
    M_r = np.linspace(0.08, 0.4, 12)
    C = contact.contact_constant(U, 0.83, M_B, M_r)
    K = contact.contact_stiffness(C, sb)
    fm = contact.mean_force(C, K)
    tc = contact.contact_time(K, M_B, M_r)
    assert np.allclose(contact.peak_force(fm), np.pi * fm / 2, rtol=1e-15)
    # P = F_mean Tc = (1 + e_BG) U mu: eq. 1 is exactly the momentum balance
    assert np.allclose(contact.impulse_of_pulse(fm, tc), contact.impulse(U, 0.83, M_B, M_r), rtol=1e-12)
    assert contact.effective_mass(0.057, 0.057) == pytest.approx(0.0285)


def test_deformation_total_and_split():
    sb = default_stringbed()
    tot, ball, strings = contact.deformation(1334.49, sb)
    assert tot == pytest.approx(np.log1p(1334.49 / 98) / 57.7, rel=1e-14)
    assert np.isnan(ball) and np.isnan(strings)
    sb2 = default_stringbed(ball_law="power", ball_params={"k_n_per_m_p": 5.0e6, "exponent": 1.5})
    tot2, ball2, str2 = contact.deformation(np.array([500.0, 1334.49]), sb2)
    assert np.allclose(ball2, (np.array([500.0, 1334.49]) / 5.0e6) ** (1 / 1.5))
    assert np.allclose(ball2 + str2, tot2)
    assert np.all(str2 > 0)


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(10.0, 500.0), beta=st.floats(10.0, 150.0), k=st.floats(1e4, 1e8), p=st.floats(1.05, 3.0),
       m_r=st.floats(0.05, 2.0), e=st.floats(0.5, 1.0))
def test_contact_equations_hold_and_tc_falls_with_speed(alpha, beta, k, p, m_r, e):
    U = np.linspace(2.0, 60.0, 30)
    for sb in (default_stringbed(params={"alpha_n": alpha, "beta_per_m": beta}),
               default_stringbed(law="power", params={"k_n_per_m_p": k, "exponent": p})):
        C = contact.contact_constant(U, e, M_B, m_r)
        K = contact.contact_stiffness(C, sb)
        fm = contact.mean_force(C, K)
        assert np.allclose(fm, sb.law_obj.force_of_stiffness(K, **sb.params), rtol=1e-9)   # eq. 2
        tc = contact.contact_time(K, M_B, m_r)
        assert np.all(np.diff(tc) < 0)            # a stiffening spring: shorter contact at higher speed
        assert np.allclose(fm * tc, contact.impulse(U, e, M_B, m_r), rtol=1e-9)
