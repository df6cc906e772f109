"""modalid.physics.contact: Kawazoe's eqs. 1-3 and the masses, once for both halves."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.physics import contact

pytestmark = pytest.mark.numerics


def test_contact_equations_on_a_linear_spring():
    """A nearly linear exponential spring through Kawazoe's eqs. 1-2 (K = beta (F + alpha) with F = C sqrt(K)),
    then Tc = pi sqrt(mu / K) and P = F_mean Tc = (1 + e) U mu."""
    alpha, beta = 3.0e6, 1e-2          # alpha beta = 3e4 N/m; F = alpha (e^{beta x} - 1) ~ 3e4 x
    U, e, mB, Mr = 20.0, 0.83, 0.057, 0.2
    C = contact.contact_constant(U, e, mB, Mr)
    K = contact.contact_stiffness(C, "exponential", {"alpha_n": alpha, "beta_per_m": beta})
    assert float(K) == pytest.approx(beta * (float(C) * np.sqrt(float(K)) + alpha), rel=1e-12)
    assert float(K) == pytest.approx(alpha * beta, rel=2e-4)
    tc = contact.contact_time(K, mB, Mr)
    mu = contact.effective_mass(mB, Mr)
    assert float(tc) == pytest.approx(np.pi * np.sqrt(mu / K), rel=1e-12)
    assert float(contact.impulse_of_pulse(contact.mean_force(C, K), tc)) == pytest.approx(
        float(contact.impulse(U, e, mB, Mr)), rel=1e-12)
    assert float(contact.contact_time_of_law("exponential", {"alpha_n": alpha, "beta_per_m": beta}, U, e, mB, Mr)) \
        == pytest.approx(float(tc), rel=1e-12)
    # the reduced mass of a free rigid racket at its CG is its mass
    assert float(contact.reduced_mass(0.3, 0.0, 0.3, 0.3, 0.015, 0.0015)) == pytest.approx(0.3, rel=1e-15)
