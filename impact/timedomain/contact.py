"""Ball + string-bed contact of the time-domain simulation: the string bed's
dynamic law, or (a model without one) the seed's law with damping calibrated to e_BG.

The dynamic law (schema version 2)
----------------------------------
A model whose /stringbed holds a dynamic law (:class:`modalid.data.DynamicLaw`,
fitted by ``modalid stringbed`` so that integrating the ball against the
clamped bed reproduces the COR tests' rebound speeds and contact times;
docs/stringbed_dynamic.rst) is simulated with it as it is: F = max(0, F_el(x) +
F_h(x, x')), one law for every impact, whatever its speed or reduced mass.

The fallback: the seed's law with calibrated damping
----------------------------------------------------
A model without one (schema version 1 files, ``modalid stringbed --default``)
runs on the seed's elastic law with a Hunt-Crossley term calibrated per impact,
with a :class:`modalid.errors.PhysicsWarning`: that law was fitted through the
seed's relations and, integrated, lasts about 1.6 times the measured contact
times.

Contact force (Hunt & Crossley type)
------------------------------------
The elastic part is the string bed's fitted law F_el(x) (:mod:`modalid.physics.laws`;
the default exponential spring F_el = alpha (exp(beta x) - 1)).  Energy is lost
through a damping term proportional to the elastic force,

    F = F_el(x) max(0, 1 + c_h x'),   x > 0,

with x the deformation of ball + strings and x' its rate.  The force starts and
ends at zero with the deformation (no jump at first touch, unlike a linear
dashpot) and the loop it draws in the F-x plane is a hysteresis loop whose area
is the energy E2 dissipated in ball and strings.

Calibration
-----------
The seed characterises that loss by e_BG(U), the COR of the ball on the
head-clamped string bed.  For each approach speed U the coefficient c_h(U) is
the root of

    COR_clamped(c_h; U) = e_BG(U),

where COR_clamped is the rebound/inbound speed of the ball (mass m_B) on the
same law with an immovable frame.  For this damping form the COR depends on
the product c_h U only, whatever the elastic law and the mass (derivation in
:func:`calibrate_damping`), so c_h(U) = a(e_BG(U)) / U with a the root of one
scalar equation, solved for all speeds at once.  A consequence: a rigid free
racket (the relative motion is that of the mass mu = m_B M_r / (m_B + M_r) on
the same law) has e_r = e_BG(U) exactly, as the approximate method assumes.
:func:`clamped_cor` integrates the clamped impact itself, to check this.

References
----------
K. H. Hunt, F. R. E. Crossley, "Coefficient of restitution interpreted as
damping in vibroimpact", J. Appl. Mech. 42 (1975) 440-445.
Y. Kawazoe (seed), eq. 1: e_BG, "the measured coefficient of restitution when a
ball strikes the clamped string bed".
"""
from __future__ import annotations

import numpy as np

from dataclasses import dataclass, field

from modalid.physics.clamped import contact_time_estimate, integrate_clamped, strain_energy  # noqa: F401 (re-exported)
from modalid.physics.laws import hunt_crossley_number

from impact.timedomain.integrate import DEFAULT_STEPS_PER_CONTACT, ImpactBatch



@dataclass(frozen=True)
class ContactLaw:
    """The contact law a time-domain run uses.

    Attributes
    ----------
    law, params : the restoring force F_el (:data:`modalid.physics.laws.LAWS`)
    damping_law, damping_params : the hysteresis term (:data:`modalid.physics.laws.DAMPINGS`); for the
        fallback "hunt_crossley" with the coefficient calibrated per impact (empty params)
    dynamic : bool  True: the string bed's dynamic law; False: the fallback
    """

    law: str
    params: dict
    damping_law: str = "hunt_crossley"
    damping_params: dict = field(default_factory=dict)
    dynamic: bool = False


def contact_law(model, warn: bool = True) -> ContactLaw:
    """The contact law of ``model``'s string bed for the time domain (see the module docstring).

    Warns
    -----
    PhysicsWarning
        When the model has no dynamic law (the time domain then runs on the seed's law).
    """
    sb = model.stringbed
    d = sb.dynamic
    if d is not None:
        return ContactLaw(law=d.elastic_law, params=dict(d.elastic_params), damping_law=d.damping_law,
                          damping_params=dict(d.damping_params), dynamic=True)
    if warn:
        import warnings

        from modalid.errors import PhysicsWarning
        warnings.warn(f"{model.name}: the string bed has no dynamic law, so the time domain runs on its elastic "
                      f"(Kawazoe) law with damping calibrated to e_BG, whose integrated contact times are not the "
                      f"measured ones; fit one with 'modalid stringbed COR.csv' (contact times needed) and rebuild "
                      f"the model", PhysicsWarning, stacklevel=3)
    return ContactLaw(law=sb.law, params=dict(sb.params))


#: strain energy [J] of a law at a deflection, and the a-priori contact time [s] that chooses the step size: the
#: clamped integrator's own (one definition each, :mod:`modalid.physics.clamped`)
elastic_energy = strain_energy


def clamped_batch(approach_speed_m_per_s, damping_s_per_m, law, params, ball_mass_kg,
                  steps_per_contact=DEFAULT_STEPS_PER_CONTACT, damping_law="hunt_crossley",
                  damping_params=None) -> ImpactBatch:
    """The ball on the head-clamped string bed (immovable frame) as an :class:`ImpactBatch`.

    ``damping_s_per_m`` is the per-impact Hunt-Crossley coefficient of the fallback;
    ``damping_law`` / ``damping_params`` a dynamic law's hysteresis term (then
    ``damping_s_per_m`` is ignored unless the law is "hunt_crossley" without params).
    """
    U = np.atleast_1d(np.asarray(approach_speed_m_per_s, dtype=float))
    c = np.broadcast_to(np.asarray(damping_s_per_m, dtype=float), U.shape).copy()
    n = U.size
    tc = contact_time_estimate(law, params, ball_mass_kg, U)
    e0 = np.zeros((n, 0))
    return ImpactBatch(output_vec=e0, input_vec=e0, stiffness_diag=np.zeros(0), damping_diag=np.zeros(0),
                       pos0=e0, vel0=e0, ball_velocity0=U, damping_s_per_m=c, step_s=tc / steps_per_contact,
                       ball_mass_kg=float(ball_mass_kg), law=law, params=dict(params), damping_law=damping_law,
                       damping_params=dict(damping_params or {}))


def clamped_impacts(approach_speed_m_per_s, damping_s_per_m, law, params, ball_mass_kg,
                    steps_per_contact=DEFAULT_STEPS_PER_CONTACT, damping_law="hunt_crossley",
                    damping_params=None) -> dict:
    """The ball on the clamped string bed, integrated: ``cor``, ``contact_time_s``,
    ``peak_force_n``, ``max_deformation_m`` (arrays over the speeds).

    The string-bed fit's own integrator (:func:`modalid.physics.clamped.integrate_clamped`),
    so that the law fitted to the COR tests and the time domain's clamped check are one
    computation; ``damping_s_per_m`` is the per-impact Hunt-Crossley coefficient of the
    fallback (used when ``damping_params`` is not given).
    """
    U = np.atleast_1d(np.asarray(approach_speed_m_per_s, dtype=float))
    if damping_params:
        dp = dict(damping_params)
    else:
        dp = {"damping_s_per_m": np.broadcast_to(np.asarray(damping_s_per_m, dtype=float), U.shape)}
    r = integrate_clamped(law, params, damping_law, dp, U, ball_mass_kg, steps=steps_per_contact,
                          max_contact_factor=40.0)
    return {k: r[k] for k in ("cor", "contact_time_s", "peak_force_n", "max_deformation_m")}


def clamped_impacts_of(model, approach_speed_m_per_s, steps_per_contact=DEFAULT_STEPS_PER_CONTACT) -> dict:
    """The ball on ``model``'s clamped string bed with the time domain's contact law (:func:`contact_law`)."""
    cl = contact_law(model, warn=False)
    U = np.atleast_1d(np.asarray(approach_speed_m_per_s, dtype=float))
    m_b = float(model.ball.mass_kg)
    if cl.dynamic:
        ch = np.full(U.shape, cl.damping_params.get("damping_s_per_m", 0.0))
    else:
        ch = calibrate_damping(U, np.clip(model.stringbed.e_bg(U), 1e-6, 1.0))
    return clamped_impacts(U, ch, cl.law, cl.params, m_b, steps_per_contact, cl.damping_law,
                           cl.damping_params if cl.dynamic else None)


def clamped_cor(approach_speed_m_per_s, damping_s_per_m, law, params, ball_mass_kg,
                steps_per_contact=DEFAULT_STEPS_PER_CONTACT):
    """COR (rebound / inbound speed) and contact time [s] of the ball on the clamped string bed."""
    r = clamped_impacts(approach_speed_m_per_s, damping_s_per_m, law, params, ball_mass_kg, steps_per_contact)
    return r["cor"], r["contact_time_s"]


def calibrate_damping(approach_speed_m_per_s, e_bg, law=None, params=None, ball_mass_kg=None):
    r"""Damping coefficients c_h [s/m] that give COR_clamped(U) = e_BG(U).

    Parameters
    ----------
    approach_speed_m_per_s : array_like (n,)
        U [m/s].
    e_bg : array_like (n,)
        Target COR on the clamped string bed, 0 < e_BG <= 1.
    law, params, ball_mass_kg : optional
        Accepted for symmetry with :func:`clamped_cor`; the result does not
        depend on them (see Notes).

    Returns
    -------
    ndarray (n,)
        c_h [s/m]; 0 where e_BG = 1.

    Notes
    -----
    On the clamped bed, m x'' = -F_el(x) (1 + c_h x').  With v = x' and
    x'' = v dv/dx this separates, m v dv / (1 + c_h v) = -F_el(x) dx, so the
    strain energy stored on the way in equals the one returned on the way out:

    .. math:: \int_0^U \frac{v\,dv}{1 + c_h v} = \int_0^{eU} \frac{w\,dw}{1 - c_h w}

    whatever the law F_el and the mass.  With a = c_h U,

    .. math:: g(a) = a - \ln(1 + a) + a e + \ln(1 - a e) = 0,

    one root in 0 < a < 1/e for 0 < e < 1 (so 1 + c_h x' stays positive
    and the force returns to zero with the deformation).  It is solved for all
    speeds at once by bisection on (0, 1/e) polished by Newton steps; c_h = a/U.
    The COR therefore depends on c_h U only, and a rigid free racket (mass mu
    on the same law) has e_r = e_BG exactly, as in the approximate method.
    The integrator reproduces this (tests/impact/timedomain/test_engine.py, against
    an independent ``solve_ivp`` integration).
    """
    U = np.atleast_1d(np.asarray(approach_speed_m_per_s, dtype=float))
    e = np.broadcast_to(np.asarray(e_bg, dtype=float), U.shape).copy()
    if np.any(~np.isfinite(e) | (e <= 0) | (e > 1)):
        raise ValueError("e_BG must lie in (0, 1]")
    a = damping_number(e)
    return np.where(e < 1.0, a / U, 0.0)


def damping_number(e):
    """a = c_h U solving g(a) = 0 of :func:`calibrate_damping` for COR e in (0, 1] (0 at e = 1)."""
    return hunt_crossley_number(e)
