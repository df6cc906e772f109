"""Ball-string contact: approach speed, e_BG, stiffness, contact time, forces,
impulse and deformation (docs/equations.rst §2-4, seed eqs. 1-3).

The ball + string bed is a nonlinear spring of restoring-force law F_GB(x)
(:mod:`modalid.physics.laws`).  Kawazoe replaces the impact by an equivalent linear
spring of stiffness K_GB acting for half a period on the two-mass system
(m_B, M_r); eq. 1 relates the mean force to K_GB, eq. 2 (the fitted law,
written as F_GB = f(K_GB) with K = dF/dx) closes the system.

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

from modalid.physics.laws import LAWS, contact_stiffness_exponential, contact_stiffness_root
from modalid.physics.laws import contact_stiffness as laws_contact_stiffness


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


def contact_constant(approach_speed_m_per_s, e_bg, ball_mass_kg, reduced_mass_kg):
    """C of seed eq. 1 written as F_mean = C sqrt(K_GB) [sqrt(kg) m/s = N / sqrt(N/m)].

    Parameters
    ----------
    approach_speed_m_per_s : array_like   U [m/s]
    e_bg : array_like                     e_BG [-]
    ball_mass_kg : array_like             m_B [kg]
    reduced_mass_kg : array_like          M_r [kg]

    Notes
    -----
    Seed eq. 1:

    .. math:: F_{mean} = U (1 + e_{BG}) m_B^{1/2} K_{GB}^{1/2} / (\\pi (1 + m_B/M_r)^{1/2})

    so C = U (1 + e_BG) sqrt(m_B) / (pi sqrt(1 + m_B / M_r)).

    References
    ----------
    Kawazoe (seed), eq. 1.
    """
    U = np.asarray(approach_speed_m_per_s, dtype=float)
    mb = np.asarray(ball_mass_kg, dtype=float)
    return U * (1.0 + np.asarray(e_bg, dtype=float)) * np.sqrt(mb) / (np.pi * np.sqrt(1.0 + mb / reduced_mass_kg))


#: K_GB [N/m] of the exponential spring, closed form (seed eqs. 1-2; see
#: :func:`modalid.physics.laws.contact_stiffness_exponential`).
stiffness_exponential = contact_stiffness_exponential


#: K_GB [N/m] solving seed eqs. 1-2 for any restoring-force law (vectorised Illinois
#: root solve; see :func:`modalid.physics.laws.contact_stiffness_root`, shared with the
#: string-bed fit of :mod:`modalid.stringbed.fit`).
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
    :func:`modalid.physics.laws.contact_stiffness`, the solver the string-bed fit uses too.
    """
    return laws_contact_stiffness(stringbed.law, stringbed.params, C)


def mean_force(C, stiffness_n_per_m):
    """F_mean = C sqrt(K_GB) [N], the equivalent (mean) contact force.

    C [N / sqrt(N/m)] from :func:`contact_constant`, K_GB [N/m].  Seed eq. 1
    (Kawazoe, seed).
    """
    return np.asarray(C, dtype=float) * np.sqrt(np.asarray(stiffness_n_per_m, dtype=float))


def contact_time(stiffness_n_per_m, ball_mass_kg, reduced_mass_kg):
    """Contact time Tc [s]: half a period of the spring K_GB on the two masses.

    Notes
    -----
    docs/equations.rst §3 (seed, text after eq. 1):

    .. math:: T_c = \\pi \\sqrt{m_B / (K_{GB} (1 + m_B / M_r))}

    Parameters: K_GB [N/m], m_B [kg], M_r [kg]; returns Tc [s].

    References
    ----------
    Kawazoe (seed): "The contact time T_C could be obtained using m_B, K_GB of the
    stiffness of ball/strings system and M_r".
    """
    mb = np.asarray(ball_mass_kg, dtype=float)
    return np.pi * np.sqrt(mb / (np.asarray(stiffness_n_per_m, dtype=float) * (1.0 + mb / reduced_mass_kg)))


def peak_force(mean_force_n):
    """F_max = pi F_mean / 2 [N] of the half-sine pulse, from F_mean [N].

    Seed eq. 3 and the line after it, "where F_max = pi F_mean / 2" (Kawazoe, seed).
    """
    return 0.5 * np.pi * np.asarray(mean_force_n, dtype=float)


def effective_mass(ball_mass_kg, reduced_mass_kg):
    """mu = m_B M_r / (m_B + M_r) [kg], the two-body effective mass (m_B, M_r [kg]).

    docs/equations.rst §3, §7; the (1 + m_B/M_r) factor of seed eq. 1 (Kawazoe, seed).
    """
    mb = np.asarray(ball_mass_kg, dtype=float)
    mr = np.asarray(reduced_mass_kg, dtype=float)
    return mb * mr / (mb + mr)


def impulse(approach_speed_m_per_s, e_bg, ball_mass_kg, reduced_mass_kg):
    """Impulse P = (1 + e_BG) U m_B M_r / (m_B + M_r) [N s].

    Notes
    -----
    docs/equations.rst §3; equal to F_mean Tc (eq. 1 times the contact time), which
    :func:`impulse_of_pulse` computes: both are tested equal.  U [m/s],
    e_BG [-], m_B and M_r [kg].

    References
    ----------
    Kawazoe (seed): "The approximate impulse could be obtained using the mass m_B
    of a ball, the reduced mass M_r ... and the pre-impact velocity".
    """
    return (1.0 + np.asarray(e_bg, dtype=float)) * np.asarray(approach_speed_m_per_s, dtype=float) \
        * effective_mass(ball_mass_kg, reduced_mass_kg)


def impulse_of_pulse(mean_force_n, contact_time_s):
    """P = F_mean Tc [N s], the area of the half-sine pulse, F_mean [N], Tc [s].

    Seed eq. 3: the integral of F_max sin(pi t/Tc) over [0, Tc] is
    2 F_max Tc / pi = F_mean Tc (Kawazoe, seed).
    """
    return np.asarray(mean_force_n, dtype=float) * np.asarray(contact_time_s, dtype=float)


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
