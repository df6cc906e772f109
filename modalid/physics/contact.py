"""Kawazoe's contact equations, once: the constant C, the stiffness K, the contact time Tc, the
forces F, the impulse P and the masses (docs/equations.rst §1-3).

The ball + string bed is a nonlinear spring of restoring-force law F_GB(x)
(:mod:`modalid.physics.laws`).  Kawazoe replaces the impact by an equivalent linear spring
of stiffness K_GB acting for half a period on the two masses (m_B and the racket's reduced
mass M_r at the impact point); eq. 1 relates the mean force to K_GB, eq. 2 (the fitted law
written as F_GB = f(K_GB), K = dF/dx) closes the system, eq. 3 is the half-sine pulse.

One argument order throughout: the quantities of the impact first (C, K, F, U, e_BG), then
the law (name, parameters), then the masses (m_B, M_r), M_r = infinity for the head-clamped
string bed of the COR tests.  Used by the string-bed fit (:mod:`modalid.stringbed.core`),
the approximate method (:mod:`impact.contact`, :mod:`impact.chain`) and the model summary.
All functions are pure and vectorised (arrays broadcast), units SI.

References
----------
Y. Kawazoe, "Computer aided performance prediction and estimation system for a tennis
racket in terms of power and stability", eqs. 1-3 and "Prediction of impacts" (the reduced
mass).
M. Dowell, P. Jarratt, BIT 11 (1971) 168-174 (the Illinois method of the root solve).
"""
from __future__ import annotations

import numpy as np

from modalid.physics.laws import LAWS


def reduced_mass(x_m, y_m, mass_kg, cg_from_butt_m, inertia_cg_kg_m2, inertia_long_axis_kg_m2):
    """Reduced mass of a free rigid racket at impact points (x, y).

    Parameters
    ----------
    x_m, y_m : array_like
        Impact point along the long axis from the butt, and across the face [m].
    mass_kg : float or array_like
        Rigid-body mass M [kg].
    cg_from_butt_m : float or array_like
        Centre of gravity x_G [m].
    inertia_cg_kg_m2 : float or array_like
        I_GY about the cross axis through the CG [kg m^2].
    inertia_long_axis_kg_m2 : float or array_like
        I_GX about the long axis [kg m^2].

    Returns
    -------
    ndarray
        M_r [kg], broadcast shape of the inputs.

    Notes
    -----
    docs/equations.rst §1 (Kawazoe's reduced mass, unnumbered):

    .. math:: 1/M_r = 1/M + (x - x_G)^2 / I_{GY} + y^2 / I_{GX}

    References
    ----------
    Kawazoe, "Prediction of impacts"; Table 1 (IS-10: 179 g at the centre).
    """
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    inv = 1.0 / np.asarray(mass_kg, dtype=float) + (x - cg_from_butt_m) ** 2 / inertia_cg_kg_m2 \
        + y ** 2 / inertia_long_axis_kg_m2
    return 1.0 / inv


def contact_constant(approach_speed_m_per_s, e_bg, ball_mass_kg, reduced_mass_kg=np.inf):
    """C of Kawazoe eq. 1 written as F_mean = C sqrt(K_GB) [sqrt(kg) m/s = N / sqrt(N/m)].

    Parameters
    ----------
    approach_speed_m_per_s : array_like   U [m/s]
    e_bg : array_like                     e_BG [-]
    ball_mass_kg : array_like             m_B [kg]
    reduced_mass_kg : array_like          M_r [kg]; infinity (default) for the head-clamped bed

    Notes
    -----
    Kawazoe eq. 1:

    .. math:: F_{mean} = U (1 + e_{BG}) m_B^{1/2} K_{GB}^{1/2} / (\\pi (1 + m_B/M_r)^{1/2})

    so C = U (1 + e_BG) sqrt(m_B) / (pi sqrt(1 + m_B / M_r)).

    References
    ----------
    Kawazoe, eq. 1.
    """
    U = np.asarray(approach_speed_m_per_s, dtype=float)
    mb = np.asarray(ball_mass_kg, dtype=float)
    return U * (1.0 + np.asarray(e_bg, dtype=float)) * np.sqrt(mb) / (np.pi * np.sqrt(1.0 + mb / np.asarray(reduced_mass_kg, dtype=float)))


def contact_stiffness_root(C, law, params, *, rtol=1e-13, max_iter=200):
    """K_GB [N/m] solving Kawazoe eqs. 1-2 for any restoring-force law (vectorised).

    Parameters
    ----------
    C : array_like
        The constant of eq. 1 [N / sqrt(N/m)], > 0.
    law : str or modalid.physics.laws.Law
        The restoring-force law (registry name or object).
    params : dict
        The law's parameters.
    rtol : float
        Relative tolerance on the deflection of the root.
    max_iter : int
        Iteration cap.

    Returns
    -------
    ndarray
        K_GB [N/m].

    Notes
    -----
    Parametrised by the deflection x of the law, eqs. 1-2 read
    h(x) = F(x) - C sqrt(K(x)) = 0 with K = dF/dx.  h(0) = -C sqrt(K(0)) <= 0 and
    F / sqrt(K) grows monotonically with x for a stiffening law (exponential:
    alpha (e^{bx} - 1) / sqrt(alpha b e^{bx}); power: sqrt(k/p) x^{(p+1)/2}), so
    there is one root.  It is bracketed by doubling an upper bound, then found
    for every point at once by the Illinois variant of regula falsi (a bracketing
    method: it never leaves the bracket, and converges superlinearly); K_GB = K(x*).

    References
    ----------
    Kawazoe, eqs. 1-2 ("From Eq.(1) and Eq.(2), K_GB and F_mean against
    the pre-impact velocity can be obtained").
    Dowell & Jarratt (1971), BIT 11, the Illinois method.
    """
    lw = LAWS[law] if isinstance(law, str) else law
    shape = np.shape(C)
    C = np.atleast_1d(np.asarray(C, dtype=float)).ravel()

    def h(x, c):
        return lw.force(x, **params) - c * np.sqrt(lw.stiffness(x, **params))

    lo = np.zeros_like(C)
    f_lo = h(lo, C)
    hi = np.full_like(C, 1e-3)
    f_hi = h(hi, C)
    for _ in range(80):
        low = f_hi <= 0
        if not low.any():
            break
        lo = np.where(low, hi, lo)
        f_lo = np.where(low, f_hi, f_lo)
        hi = np.where(low, 2.0 * hi, hi)
        f_hi = np.where(low, h(hi, C), f_hi)
    else:  # pragma: no cover - a non-stiffening law
        raise ValueError(f"contact equations have no root for law {lw.name!r} (not stiffening?)")
    side = np.zeros(C.shape, dtype=np.int8)      # which end moved last: -1 lo, +1 hi
    x = np.full(C.shape, np.nan)                 # the previous iterate
    active = np.ones(C.shape, dtype=bool)
    for _ in range(max_iter):
        i = np.flatnonzero(active)
        if i.size == 0:
            break
        a, b, fa, fb = lo[i], hi[i], f_lo[i], f_hi[i]
        denom = fb - fa
        c = np.where(denom > 0, b - fb * (b - a) / np.where(denom > 0, denom, 1.0), 0.5 * (a + b))
        c = np.where((c > a) & (c < b), c, 0.5 * (a + b))
        fc = h(c, C[i])
        up = fc > 0                               # root in [a, c]: c is the new hi
        s = side[i]
        lo[i] = np.where(up, a, c)
        f_lo[i] = np.where(up, np.where(s == 1, 0.5 * fa, fa), fc)
        hi[i] = np.where(up, c, b)
        f_hi[i] = np.where(up, fc, np.where(s == -1, 0.5 * fb, fb))
        side[i] = np.where(up, 1, -1)
        done = (np.abs(c - x[i]) <= rtol * c) | (fc == 0) | (hi[i] - lo[i] <= rtol * hi[i])
        x[i] = c
        active[i[done]] = False
    else:  # pragma: no cover - the Illinois method converges in ~10-40 steps
        raise ValueError(f"contact root solve did not converge in {max_iter} iterations (law {lw.name!r})")
    return lw.stiffness(x, **params).reshape(shape)


def contact_stiffness_exponential(C, alpha_n, beta_per_m):
    """K_GB [N/m] solving Kawazoe eqs. 1-2 for the exponential spring, closed form.

    Parameters
    ----------
    C : array_like
        The constant of Kawazoe eq. 1, F_mean = C sqrt(K) [N / sqrt(N/m)].
    alpha_n : float
        alpha of F = alpha (exp(beta x) - 1) [N].
    beta_per_m : float
        beta [1/m].

    Notes
    -----
    For F = alpha (exp(beta x) - 1), K = dF/dx = beta (F + alpha), so eq. 2 is
    F = K / beta - alpha.  With eq. 1, F = C sqrt(K):

    .. math:: \\sqrt{K} = (\\beta/2) (C + \\sqrt{C^2 + 4 \\alpha / \\beta})

    (the positive root of K/beta - C sqrt(K) - alpha = 0).

    References
    ----------
    Kawazoe, eqs. 1-2; docs/equations.rst §3 and docs/identification.rst §6 (the exponential spring).
    """
    C = np.asarray(C, dtype=float)
    s = 0.5 * beta_per_m * (C + np.sqrt(C * C + 4.0 * alpha_n / beta_per_m))
    return s * s


def contact_stiffness_power(C, k_n_per_m_p, exponent):
    """K_GB [N/m] solving Kawazoe eqs. 1-2 for the power law F = k x^p, closed form.

    Notes
    -----
    f(K) = k (K / (p k))^s with s = p / (p - 1); with F = C sqrt(K),
    K = (C (p k)^s / k)^(1 / (s - 1/2)).
    """
    C = np.asarray(C, dtype=float)
    s = exponent / (exponent - 1.0)
    return (C * (exponent * k_n_per_m_p) ** s / k_n_per_m_p) ** (1.0 / (s - 0.5))


CLOSED_FORMS = {"exponential": contact_stiffness_exponential, "power": contact_stiffness_power}


def contact_stiffness(C, law: str, params):
    """K_GB [N/m] solving F_mean = C sqrt(K) = f(K) (Kawazoe eqs. 1-2) for a law by name.

    The registered laws have closed forms (:func:`contact_stiffness_exponential`,
    :func:`contact_stiffness_power`); any other law goes through the vectorised
    bracketed root solve :func:`contact_stiffness_root`.  One solver for the
    string-bed fit (:mod:`modalid.stringbed.core`) and the approximate method (:mod:`impact.contact`).
    """
    closed = CLOSED_FORMS.get(law)
    if closed is not None:
        return closed(C, **params)
    return contact_stiffness_root(C, law, params)


def contact_time_of_law(law, params, speed_m_per_s, e_bg, ball_mass_kg, reduced_mass_kg=np.inf):
    """Contact time Tc [s] of an impact at approach speed U [m/s] on a law (eqs. 1-2, then Tc).

    Notes
    -----
    Tc = pi sqrt(m_B / (K (1 + m_B / M_r))) with C of :func:`contact_constant` and K of
    :func:`contact_stiffness`; M_r = infinity (default) is the head-clamped string bed of
    the COR tests.
    """
    C = contact_constant(speed_m_per_s, e_bg, ball_mass_kg, reduced_mass_kg)
    return contact_time(contact_stiffness(C, law, params), ball_mass_kg, reduced_mass_kg)


def mean_force(C, stiffness_n_per_m):
    """F_mean = C sqrt(K_GB) [N], the equivalent (mean) contact force.

    C [N / sqrt(N/m)] from :func:`contact_constant`, K_GB [N/m].  Kawazoe eq. 1
    (Kawazoe).
    """
    return np.asarray(C, dtype=float) * np.sqrt(np.asarray(stiffness_n_per_m, dtype=float))


def contact_time(stiffness_n_per_m, ball_mass_kg, reduced_mass_kg=np.inf):
    """Contact time Tc [s]: half a period of the spring K_GB on the two masses.

    Notes
    -----
    docs/equations.rst §3 (Kawazoe, the text after eq. 1):

    .. math:: T_c = \\pi \\sqrt{m_B / (K_{GB} (1 + m_B / M_r))}

    Parameters: K_GB [N/m], m_B [kg], M_r [kg]; returns Tc [s].

    References
    ----------
    Kawazoe: "The contact time T_C could be obtained using m_B, K_GB of the
    stiffness of ball/strings system and M_r".
    """
    mb = np.asarray(ball_mass_kg, dtype=float)
    return np.pi * np.sqrt(mb / (np.asarray(stiffness_n_per_m, dtype=float) * (1.0 + mb / np.asarray(reduced_mass_kg, dtype=float))))


def peak_force(mean_force_n):
    """F_max = pi F_mean / 2 [N] of the half-sine pulse, from F_mean [N].

    Kawazoe eq. 3 and the line after it, "where F_max = pi F_mean / 2" (Kawazoe).
    """
    return 0.5 * np.pi * np.asarray(mean_force_n, dtype=float)


def effective_mass(ball_mass_kg, reduced_mass_kg):
    """mu = m_B M_r / (m_B + M_r) [kg], the two-body effective mass (m_B, M_r [kg]).

    docs/equations.rst §3, §7; the (1 + m_B/M_r) factor of Kawazoe eq. 1 (Kawazoe).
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
    Kawazoe: "The approximate impulse could be obtained using the mass m_B
    of a ball, the reduced mass M_r ... and the pre-impact velocity".
    """
    return (1.0 + np.asarray(e_bg, dtype=float)) * np.asarray(approach_speed_m_per_s, dtype=float) \
        * effective_mass(ball_mass_kg, reduced_mass_kg)


def impulse_of_pulse(mean_force_n, contact_time_s):
    """P = F_mean Tc [N s], the area of the half-sine pulse, F_mean [N], Tc [s].

    Kawazoe eq. 3: the integral of F_max sin(pi t/Tc) over [0, Tc] is
    2 F_max Tc / pi = F_mean Tc (Kawazoe).
    """
    return np.asarray(mean_force_n, dtype=float) * np.asarray(contact_time_s, dtype=float)
