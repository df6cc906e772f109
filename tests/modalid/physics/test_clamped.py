"""modalid.physics.clamped, the one clamped integrator, checked against the time domain's full integrator with
no frame modes (its layering, below every stage, is held by tests/test_layering.py)."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.physics import clamped

pytestmark = pytest.mark.numerics


@pytest.mark.parametrize("law,ep,damping,dp,steps,rtol", [
    # F_h ~ F_el^0.62 outweighs F_el near x = 0: the force vanishes before x does, inside the last step; both
    # integrators probe the force before the x root and find its root on partial steps (was 0.35 % off at 120 steps)
    ("exponential", {"alpha_n": 99.0, "beta_per_m": 57.4}, "hunt_crossley_force",
     {"damping_s_per_m": 0.0079, "damping_force_exponent": 0.62}, 120, 1e-6),
    # a dashpot lets go of the ball at x > 0: the force's root on partial steps (was linear over the step, 1e-4)
    ("exponential", {"alpha_n": 250.0, "beta_per_m": 50.0}, "kelvin_voigt", {"damping_n_s_per_m": 4.0}, 120, 1e-6),
    ("power", {"k_n_per_m_p": 2.5e5, "exponent": 1.6}, "hunt_crossley_rate",
     {"damping_coefficient": 0.1, "damping_rate_exponent": 0.5}, 120, 1e-6),
    ("exponential", {"alpha_n": 98.0, "beta_per_m": 57.7}, "hunt_crossley", {"damping_s_per_m": 0.01}, 120, 1e-6),
])
def test_clamped_integrator_matches_the_time_domains_full_integrator(law, ep, damping, dp, steps, rtol):
    """The same impact through impact.timedomain.integrate (zero modes, Hermite event location): Tc, e, peak force."""
    from impact.timedomain.integrate import ImpactBatch, integrate
    U = np.array([12.0, 20.0, 28.0, 36.0])
    m = 0.057
    r = clamped.integrate_clamped(law, ep, damping, dp, U, m, steps=steps)
    e0 = np.zeros((U.size, 0))
    h = clamped.contact_time_estimate(law, ep, m, U) / steps
    b = ImpactBatch(output_vec=e0, input_vec=e0, stiffness_diag=np.zeros(0), damping_diag=np.zeros(0), pos0=e0,
                    vel0=e0, ball_velocity0=U, damping_s_per_m=np.zeros(U.size), step_s=h, ball_mass_kg=m, law=law,
                    params=ep, damping_law=damping, damping_params=dp)
    full = integrate(b, max_steps=40 * steps)
    np.testing.assert_allclose(r["contact_time_s"], full["contact_time_s"], rtol=rtol)
    np.testing.assert_allclose(r["cor"], -full["ball_velocity_m_per_s"] / U, atol=1e-7)
    np.testing.assert_allclose(r["peak_force_n"], full["peak_force_n"], rtol=1e-4)
    np.testing.assert_allclose(r["max_deformation_m"], full["max_deformation_m"], rtol=1e-5)


def test_time_domain_clamped_impacts_are_the_physics_integrator():
    from impact.timedomain.contact import clamped_impacts
    U = np.array([15.0, 30.0])
    ep = {"alpha_n": 98.0, "beta_per_m": 57.7}
    a = clamped_impacts(U, [0.01, 0.005], "exponential", ep, 0.057)
    b = clamped.integrate_clamped("exponential", ep, "hunt_crossley", {"damping_s_per_m": np.array([0.01, 0.005])},
                                  U, 0.057, steps=120)
    for k in ("cor", "contact_time_s", "peak_force_n", "max_deformation_m"):
        np.testing.assert_array_equal(a[k], b[k])
