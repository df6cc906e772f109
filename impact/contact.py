"""Ball-string contact: approach speed, e_BG, stiffness, contact time, forces,
impulse and deformation (docs/equations.rst §2-4, seed eqs. 1-3).

The ball + string bed is a nonlinear spring of restoring-force law F_GB(x)
(:mod:`modalid.physics.laws`).  Kawazoe replaces the impact by an equivalent linear
spring of stiffness K_GB acting for half a period on the two-mass system
(m_B, M_r); eq. 1 relates the mean force to K_GB, eq. 2 (the fitted law,
written as F_GB = f(K_GB) with K = dF/dx) closes the system.
Those equations are written once, in :mod:`modalid.physics.contact` (shared with the
string-bed fit), and re-exported here.

All functions are pure and vectorised: arrays broadcast, units SI.

References
----------
Y. Kawazoe, "Computer aided performance prediction and estimation system for a
tennis racket in terms of power and stability" (the seed), eqs. 1-3.
Y. Kawazoe, "Impact phenomena between racket and ball during tennis stroke",
Theoretical and Applied Mechanics 41 (1992) / JSME (1993): the approximate
nonlinear impact analysis and its contact-time check against measurements.
"""
from __future__ import annotations

import numpy as np

from modalid.physics.contact import (  # noqa: F401  (re-exported: the approximate method's equations)
    contact_constant, contact_stiffness_exponential, contact_stiffness_root, contact_time, effective_mass, impulse,
    impulse_of_pulse, mean_force, peak_force)
from modalid.physics.contact import contact_stiffness as _contact_stiffness
from modalid.physics.laws import LAWS


def approach_speed(ball_speed_m_per_s, racket_speed_m_per_s):
    """Approach (pre-impact relative) speed U = v + V_R [m/s].

    Parameters
    ----------
    ball_speed_m_per_s : array_like
        Incoming ball speed v toward the strings (> 0) [m/s].
    racket_speed_m_per_s : array_like
        Racket speed V_R at the impact point toward the ball (>= 0) [m/s].

    Notes
    -----
    docs/equations.rst §2.  In the seed's signed notation U = V_Ro - V_Bo with
    V_Bo = -v (eq. 1 writes V_Bo - V_Ro; only its magnitude enters).

    References
    ----------
    Kawazoe (seed), eq. 1: "the pre-impact velocity (V_Bo - V_Ro) between a ball
    and a racket".
    """
    return np.asarray(ball_speed_m_per_s, dtype=float) + np.asarray(racket_speed_m_per_s, dtype=float)


def string_bed_cor(stringbed, approach_speed_m_per_s):
    """e_BG(U): COR of the ball on the clamped string bed at approach speed U [-].

    Parameters
    ----------
    stringbed : modalid.data.StringBed
    approach_speed_m_per_s : array_like
        U [m/s].

    Notes
    -----
    docs/equations.rst §2: e_BG = intercept + slope U (slope 0 for the "constant" model).
    The seed (after eq. 1): "e_BG is the measured coefficient of restitution when
    a ball strikes the clamped string bed"; about 0.83, almost independent of
    speed and tension (Kawazoe).

    References
    ----------
    Kawazoe (seed), after eq. 1; Kawazoe, ACMD'02 (docs/defaults.rst).
    """
    return stringbed.e_bg(approach_speed_m_per_s)


#: Kawazoe's eqs. 1-3 and the masses, one definition each (:mod:`modalid.physics.contact`)
stiffness_exponential = contact_stiffness_exponential
stiffness_root = contact_stiffness_root


def contact_stiffness(C, stringbed):
    """K_GB [N/m] for a string bed: closed form for the registered laws, else a root solve.

    Parameters
    ----------
    C : array_like
        The constant of seed eq. 1 [N / sqrt(N/m)].
    stringbed : modalid.data.StringBed

    Notes
    -----
    :func:`modalid.physics.contact.contact_stiffness`, the solver the string-bed fit uses too.
    """
    return _contact_stiffness(C, stringbed.law, stringbed.params)


def deformation(peak_force_n, stringbed):
    """Deformations at peak force: ball + strings, ball, strings [m].

    Parameters
    ----------
    peak_force_n : array_like
        F_max [N].
    stringbed : modalid.data.StringBed
        Its law gives the combined ball + strings deflection; its ``ball_law``
        (when known) the ball's own.

    Returns
    -------
    (total, ball, strings) : tuple of ndarray [m]
        ``ball`` and ``strings`` are NaN when the ball's own law is unknown.

    Notes
    -----
    docs/equations.rst §4.  Ball and strings are springs in series and carry the same
    force, so x_total = x_GB(F_max), x_ball = x_B(F_max),
    x_strings = x_total - x_ball.

    References
    ----------
    Kawazoe (seed): "deformation of ball and strings", Fig. 4 (the calculated
    shock shape); Kawazoe fits the restoring forces of ball, strings and
    ball-on-strings to static load-deflection tests (docs/defaults.rst).
    """
    F = np.asarray(peak_force_n, dtype=float)
    total = stringbed.law_obj.deflection(F, **stringbed.params)
    if stringbed.ball_law is None:
        nan = np.full(np.shape(total), np.nan)
        return total, nan, nan.copy()
    ball = LAWS[stringbed.ball_law].deflection(F, **stringbed.ball_params)
    return total, ball, total - ball
