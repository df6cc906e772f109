"""Restoring-force laws of ball and strings, by name (a registry).

A law gives the quasi-static force F(x) [N] of a deflection x [m] and the
stiffness K(x) = dF/dx [N/m].  Seed eq. 2 needs F as a function of K, the
inverse the contact solve uses.

Laws
----
``exponential``  F = alpha (exp(beta x) - 1); K = beta (F + alpha), so
                 F(K) = K / beta - alpha is linear (the toolkit's default).
                 Parameters ``alpha_n`` [N], ``beta_per_m`` [1/m].
``power``        F = k x^p (p > 1); K = p k x^(p-1), so
                 F(K) = k (K / (p k))^(p / (p - 1)).
                 Parameters ``k_n_per_m_p`` [N/m^p], ``exponent`` [-].

References
----------
Y. Kawazoe, "Computer aided performance prediction and estimation system for a
tennis racket in terms of power and stability", eqs. 1-2; Kawazoe fits the
restoring forces to static load-deflection tests by least squares.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np


@dataclass(frozen=True)
class Law:
    """A restoring-force law: names and units of its parameters and its functions."""

    name: str
    params: tuple[str, ...]
    units: tuple[str, ...]
    force: Callable          # force(x, **p) -> F [N]
    stiffness: Callable      # stiffness(x, **p) -> K [N/m]
    deflection: Callable     # deflection(F, **p) -> x [m]
    force_of_stiffness: Callable  # force_of_stiffness(K, **p) -> F [N]
    energy: Callable | None = None  # energy(x, **p) -> strain energy int_0^x F ds [J]


def _exp_force(x, alpha_n, beta_per_m):
    return alpha_n * np.expm1(beta_per_m * np.asarray(x, dtype=float))


def _exp_stiffness(x, alpha_n, beta_per_m):
    return alpha_n * beta_per_m * np.exp(beta_per_m * np.asarray(x, dtype=float))


def _exp_deflection(F, alpha_n, beta_per_m):
    return np.log1p(np.asarray(F, dtype=float) / alpha_n) / beta_per_m


def _exp_force_of_stiffness(K, alpha_n, beta_per_m):
    return np.asarray(K, dtype=float) / beta_per_m - alpha_n


def _exp_energy(x, alpha_n, beta_per_m):
    x = np.maximum(np.asarray(x, dtype=float), 0.0)
    bx = beta_per_m * x
    return alpha_n * (np.expm1(bx) - bx) / beta_per_m


def _pow_force(x, k_n_per_m_p, exponent):
    return k_n_per_m_p * np.power(np.maximum(np.asarray(x, dtype=float), 0.0), exponent)


def _pow_stiffness(x, k_n_per_m_p, exponent):
    return exponent * k_n_per_m_p * np.power(np.maximum(np.asarray(x, dtype=float), 0.0), exponent - 1.0)


def _pow_deflection(F, k_n_per_m_p, exponent):
    return np.power(np.maximum(np.asarray(F, dtype=float), 0.0) / k_n_per_m_p, 1.0 / exponent)


def _pow_energy(x, k_n_per_m_p, exponent):
    x = np.maximum(np.asarray(x, dtype=float), 0.0)
    return k_n_per_m_p * np.power(x, exponent + 1.0) / (exponent + 1.0)


def _pow_force_of_stiffness(K, k_n_per_m_p, exponent):
    x = np.power(np.asarray(K, dtype=float) / (exponent * k_n_per_m_p), 1.0 / (exponent - 1.0))
    return k_n_per_m_p * np.power(x, exponent)


LAWS: dict[str, Law] = {
    "exponential": Law("exponential", ("alpha_n", "beta_per_m"), ("N", "1/m"),
                       _exp_force, _exp_stiffness, _exp_deflection, _exp_force_of_stiffness, _exp_energy),
    "power": Law("power", ("k_n_per_m_p", "exponent"), ("N/m^p", "1"),
                 _pow_force, _pow_stiffness, _pow_deflection, _pow_force_of_stiffness, _pow_energy),
}


def get_law(name: str) -> Law:
    """The law registered under ``name``; ``KeyError``-free refusal as ValueError."""
    try:
        return LAWS[name]
    except KeyError:
        raise ValueError(f"unknown restoring-force law {name!r}; known: {', '.join(LAWS)}") from None


# --------------------------------------------------------------------------- hysteresis (damping) laws

#: reference deflection of the ``power`` damping law [m] (keeps its coefficient in N s/m)
X_REF_M = 0.01
#: reference rate of the ``hunt_crossley_rate`` law [m/s] (keeps its coefficient dimensionless)
V_REF_M_PER_S = 1.0
#: reference force of the ``hunt_crossley_force`` law [N] (keeps its coefficient in s/m)
F_REF_N = 1000.0


def hunt_crossley_number(e):
    r"""a = c U of the Hunt-Crossley law giving COR e on the clamped bed, any elastic law and mass.

    Parameters
    ----------
    e : array_like
        COR on the clamped bed [-], 0 < e <= 1.

    Returns
    -------
    ndarray
        a [-] (0 at e = 1); the Hunt-Crossley coefficient is c = a / U [s/m].

    Notes
    -----
    With m x'' = -F_el(x) (1 + c x') and v = x', v dv / (1 + c v) = -F_el dx / m
    separates; equal strain energy in and out gives
    :math:`g(a) = a - \ln(1 + a) + a e + \ln(1 - a e) = 0` (one root in
    0 < a < 1/e), solved by bisection and two Newton steps.

    References
    ----------
    K. H. Hunt, F. R. E. Crossley, J. Appl. Mech. 42 (1975) 440-445.
    """
    e = np.asarray(e, dtype=float)
    ee = np.where(e < 1.0, e, 0.5)

    def g(a):
        return a - np.log1p(a) + a * ee + np.log1p(-a * ee)

    lo, hi = np.zeros_like(ee), 1.0 / ee
    for _ in range(70):          # g > 0 below the root, g -> -inf at a -> 1/e
        mid = 0.5 * (lo + hi)
        pos = g(mid) > 0
        lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
    a = 0.5 * (lo + hi)
    for _ in range(2):
        d = a / (1.0 + a) - a * ee * ee / (1.0 - a * ee)
        a = a - np.where(d != 0, g(a) / np.where(d != 0, d, 1.0), 0.0)
    return np.where(e < 1.0, a, 0.0)


@dataclass(frozen=True)
class Damping:
    """A hysteresis term of the dynamic string-bed law: F_h(x, x', F_el) [N].

    The contact force of ball on strings is F = max(0, F_el(x) + F_h) while in
    contact (docs/stringbed_dynamic.rst).  ``starts(e_mean, v_mean, tc_med, m)``
    gives the fit's starting parameter sets (a list of dicts) from the COR tests'
    mean e [-], mean speed [m/s], median contact time [s] and the ball's mass [kg].
    """

    name: str
    params: tuple[str, ...]
    units: tuple[str, ...]
    force: Callable          # force(x, xd, f_el, **p) -> F_h [N]
    starts: Callable | None = None   # starts(e_mean, v_mean, tc_med, m) -> [dict, ...]


def _kelvin_voigt_d(e_mean, tc_med, m):
    """The dashpot [N s/m] of a linear spring giving COR e in contact time Tc (zeta from the log decrement)."""
    zeta = -math.log(e_mean) / math.sqrt(math.pi ** 2 + math.log(e_mean) ** 2)
    return 2.0 * zeta * math.pi * m / tc_med


def _hc_starts(e_mean, v_mean, tc_med, m):
    a = float(hunt_crossley_number(e_mean))
    return [{"damping_s_per_m": a / v_mean * s} for s in (0.7, 1.0, 1.4)]


def _kv_starts(e_mean, v_mean, tc_med, m):
    return [{"damping_n_s_per_m": _kelvin_voigt_d(e_mean, tc_med, m) * s} for s in (0.7, 1.0, 1.4)]


def _pd_starts(e_mean, v_mean, tc_med, m):
    d_kv, x_typ = _kelvin_voigt_d(e_mean, tc_med, m), v_mean * tc_med / math.pi
    return [{"damping_n_s_per_m": d_kv / (0.5 * x_typ / X_REF_M) ** n_, "damping_exponent": n_}
            for n_ in (0.0, 0.5, 1.0, 2.0)]


def _hcp_starts(e_mean, v_mean, tc_med, m):
    a = float(hunt_crossley_number(e_mean))
    c0 = (1.0 - e_mean ** 2) / (1.0 + e_mean ** 2)     # q = 0: e^2 = (1 - c) / (1 + c)
    return [{"damping_coefficient": c0, "damping_rate_exponent": 0.0},
            {"damping_coefficient": math.sqrt(c0 * a / v_mean), "damping_rate_exponent": 0.5},
            {"damping_coefficient": a / v_mean, "damping_rate_exponent": 1.0}]


def _hcf_starts(e_mean, v_mean, tc_med, m):
    a = float(hunt_crossley_number(e_mean))
    f_typ = 0.5 * math.pi * m * (1.0 + e_mean) * v_mean / tc_med / F_REF_N   # half-sine peak / F_ref
    return [{"damping_s_per_m": a / v_mean * f_typ ** (1.0 - n_), "damping_force_exponent": n_}
            for n_ in (0.0, 0.5, 1.0, 1.5)]


def _hc_force(x, xd, f_el, damping_s_per_m):
    return damping_s_per_m * f_el * xd


def _kv_force(x, xd, f_el, damping_n_s_per_m):
    return damping_n_s_per_m * xd


def _pd_force(x, xd, f_el, damping_n_s_per_m, damping_exponent):
    return damping_n_s_per_m * np.power(np.maximum(x, 0.0) * (1.0 / X_REF_M), damping_exponent) * xd


def _hcp_force(x, xd, f_el, damping_coefficient, damping_rate_exponent):
    return damping_coefficient * f_el * np.sign(xd) * np.power(np.abs(xd) * (1.0 / V_REF_M_PER_S), damping_rate_exponent)


def _hcf_force(x, xd, f_el, damping_s_per_m, damping_force_exponent):
    return damping_s_per_m * F_REF_N * np.power(np.maximum(f_el, 0.0) * (1.0 / F_REF_N), damping_force_exponent) * xd


DAMPINGS: dict[str, Damping] = {
    # Hunt & Crossley (1975): F_h = c F_el(x) x'
    "hunt_crossley": Damping("hunt_crossley", ("damping_s_per_m",), ("s/m",), _hc_force, _hc_starts),
    # Kelvin-Voigt: a linear dashpot in parallel, F_h = d x'
    "kelvin_voigt": Damping("kelvin_voigt", ("damping_n_s_per_m",), ("N s/m",), _kv_force, _kv_starts),
    # Hunt & Crossley's original form lambda x^n x' with lambda = d / x_ref^n
    "power": Damping("power", ("damping_n_s_per_m", "damping_exponent"), ("N s/m", "1"), _pd_force, _pd_starts),
    # F_h = c F_el(x) sign(x') |x' / v_ref|^q: q = 1 is Hunt-Crossley, q = 0 a loop of loading on (1 + c) F_el and
    # unloading on (1 - c) F_el; the clamped COR is independent of the mass for every q
    "hunt_crossley_rate": Damping("hunt_crossley_rate", ("damping_coefficient", "damping_rate_exponent"), ("1", "1"),
                                  _hcp_force, _hcp_starts),
    # F_h = c F_ref (F_el / F_ref)^n x', F_ref = 1 kN: n = 1 is Hunt-Crossley, n = 0 Kelvin-Voigt (d = c F_ref);
    # a dissipation that grows with a power of the restoring force, whatever the elastic law
    "hunt_crossley_force": Damping("hunt_crossley_force", ("damping_s_per_m", "damping_force_exponent"),
                                   ("s/m", "1"), _hcf_force, _hcf_starts),
}


def get_damping(name: str) -> Damping:
    """The hysteresis law registered under ``name`` (ValueError naming the known ones)."""
    try:
        return DAMPINGS[name]
    except KeyError:
        raise ValueError(f"unknown hysteresis law {name!r}; known: {', '.join(DAMPINGS)}") from None


def dynamic_force(x, xd, elastic, elastic_params, damping, damping_params):
    """Contact force of the dynamic law: (F, F_el, F_el + F_h) [N] at deformation x [m], rate x' [m/s].

    Parameters
    ----------
    x, xd : array_like
        Deformation of ball + strings [m] and its rate [m/s].
    elastic : str or Law
        Restoring-force law (:data:`LAWS`).
    elastic_params, damping_params : dict
        Parameters (scalars, or arrays broadcasting with x).
    damping : str or Damping
        Hysteresis law (:data:`DAMPINGS`).

    Notes
    -----
    In contact (x > 0, or x = 0 while closing) F = max(0, F_el(x) + F_h(x, x', F_el));
    out of contact F = 0.  The third value, unclamped, is what the separation
    event watches: the ball leaves when it returns to zero (strings cannot pull).
    """
    el = LAWS[elastic] if isinstance(elastic, str) else elastic
    dm = DAMPINGS[damping] if isinstance(damping, str) else damping
    x = np.asarray(x, dtype=float)
    xp = np.maximum(x, 0.0)
    fel = el.force(xp, **elastic_params)
    fu = fel + dm.force(xp, xd, fel, **damping_params)
    touching = (x > 0) | ((x >= 0) & (np.asarray(xd) > 0))
    return np.where(touching, np.maximum(fu, 0.0), 0.0), fel, fu
