"""A string bed restrung at another tension: the strings' stiffness scaled with the tension.

Rule.  The string bed is a tensioned membrane: for small deflections its transverse
stiffness is proportional to its tension (a membrane of tension N per unit length obeys
N nabla^2 w = -p, so the deflection under a given load scales as 1/N; for a circular
membrane under a disc load k = 2 pi N / ln(R / r)).  The string plane's vibration
frequency, f proportional to sqrt(T / (sigma A)) (Cross & Bower 2001), says the same.  Ball
and strings act in series and carry the same force (docs/equations.rst §4), so with the
ball's own law x_B(F) known, the strings' deflection x_S(F) = x_GB(F) - x_B(F) is scaled
and the ball's kept:

.. math:: x_{GB}'(F) = x_B(F) + \\frac{T}{T'} \\left( x_{GB}(F) - x_B(F) \\right)

The result is refitted to the string bed's own law (least squares on the deflection over
forces from 0 to the peak force of an impact at 1.5 times the top tested speed on the
clamped bed); the fit's largest relative deflection error is reported.  e_BG is kept:
Kawazoe found it almost independent of the tension (25-65 lb) and Cross (2000) found the
changes of power negligible over 50-60 lb, the ball's own loss dominating.

Limits.  The rule is the small-deflection (linear membrane) limit: at large deflections the
strings' stretching adds stiffness that does not depend on the tension, so the rule
overstates the change.  It needs the model's tension (``string_tension_n`` in
/properties) and the ball's own law (``ball_law``, from static tests of the ball alone);
without either it is refused, and a new tension more than a factor of 2 away is refused.
A tension outside 25-65 lb (111-289 N), where e_BG was measured tension-independent, is
warned about.  The COR and static test tables of the old stringing are not carried over, nor
its dynamic (time-domain) law, fitted at the old tension: the time domain then uses the
restrung law with its calibrated damping.

References
----------
R. Cross, R. Bower, "Measurements of string tension in a tennis racket", Sports Engineering
4 (2001) 165-175 (the string plane as an elliptical membrane).
R. Cross, "Flexible beam analysis of the effects of string tension and frame stiffness on
racket performance", Sports Engineering 3 (2000) 111-122 (ball and strings as springs in
series; power nearly independent of tension at 50-60 lb).
Y. Kawazoe (seed): e_BG 0.80-0.85, almost independent of speed and tension (docs/defaults.rst).
"""
from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
from scipy import optimize

from modalid.errors import InputError, PhysicsWarning
from modalid.physics.contact import contact_stiffness
from modalid.physics.laws import LAWS

MAX_TENSION_RATIO = 2.0
#: tension range over which Kawazoe measured e_BG tension-independent (25-65 lb) [N]
TESTED_TENSION_N = (25 * 4.4482216152605, 65 * 4.4482216152605)
N_FIT_FORCES = 200
SPEED_FACTOR = 1.5


def _force_range(sb) -> float:
    """Peak force [N] of an impact at SPEED_FACTOR x the top tested speed on the clamped bed."""
    U = SPEED_FACTOR * sb.speed_max_m_per_s
    e = float(np.clip(sb.e_bg(U), 0.0, 1.0))
    m_b = sb.ball_mass_kg
    C = U * (1 + e) * math.sqrt(m_b) / math.pi          # seed eq. 1 with M_r -> infinity
    K = float(contact_stiffness(np.array([C]), sb.law, sb.params)[0])
    return 0.5 * math.pi * C * math.sqrt(K)             # F_max = (pi / 2) F_mean


def check_retension(stringbed, tension_n, new_tension_n) -> float:
    """Check that a string bed can be restrung from ``tension_n`` to ``new_tension_n`` [N].

    Returns
    -------
    float
        The new tension [N].

    Raises
    ------
    InputError
        No tension or no ball law in the model, a tension that is not positive, or a change
        of more than a factor of 2.
    """
    if tension_n is None:
        raise InputError("the model has no string_tension_n in /properties, so the string bed cannot be "
                         "rescaled; add string_tension_n (or catalogue.string_tension_lb) to properties.toml "
                         "and rebuild", place="--string-tension-n")
    try:
        t_new = float(new_tension_n)
    except (TypeError, ValueError):
        raise InputError(f"must be a number, got {new_tension_n!r}", place="--string-tension-n") from None
    if not (math.isfinite(t_new) and t_new > 0):
        raise InputError(f"must be > 0, got {new_tension_n!r}", place="--string-tension-n")
    ratio = t_new / tension_n
    if not (1 / MAX_TENSION_RATIO <= ratio <= MAX_TENSION_RATIO):
        raise InputError(f"{t_new:g} N is more than a factor of {MAX_TENSION_RATIO:g} from the model's "
                         f"{tension_n:g} N, beyond the linear-membrane rule (lb given as N? 1 lb = 4.448 N)",
                         place="--string-tension-n")
    if stringbed.ball_law is None:
        raise InputError("the string bed has no ball law (static tests of the ball alone), so the strings' "
                         "deflection cannot be separated from the ball's; fit the string bed with 'ball' "
                         "static tests", place="group /stringbed")
    return t_new


def retension(stringbed, tension_n: float, new_tension_n: float, *, warn=True):
    """The string bed restrung from ``tension_n`` to ``new_tension_n`` [N] (module doc).

    Returns
    -------
    (StringBed, float)
        The new string bed and the refit's largest relative deflection error [-].

    Raises
    ------
    InputError
        As :func:`check_retension`.
    """
    sb = stringbed
    t_new = check_retension(sb, tension_n, new_tension_n)
    ratio = t_new / tension_n
    lo, hi = TESTED_TENSION_N
    if warn and not lo <= t_new <= hi:
        warnings.warn(f"string tension {t_new:g} N is outside 25-65 lb ({lo:.0f}-{hi:.0f} N), where e_BG was "
                      f"measured independent of tension: e_BG {sb.e_bg_intercept:g} kept", PhysicsWarning,
                      stacklevel=2)
    if t_new == tension_n:
        return sb, 0.0
    law, ball = LAWS[sb.law], LAWS[sb.ball_law]
    F = np.linspace(0.0, _force_range(sb), N_FIT_FORCES + 1)[1:]
    x_total = law.deflection(F, **sb.params)
    x_ball = ball.deflection(F, **sb.ball_params)
    target = x_ball + (x_total - x_ball) / ratio
    names = list(law.params)
    p0 = np.log([sb.params[n] for n in names])

    def resid(logp):
        return law.deflection(F, **dict(zip(names, np.exp(logp)))) / target - 1.0

    fit = optimize.least_squares(resid, p0, method="lm", xtol=1e-14, ftol=1e-14)
    params = dict(zip(names, np.exp(fit.x).tolist()))
    err = float(np.max(np.abs(resid(fit.x))))
    source = (f"{sb.source}; restrung from {tension_n:g} N to {t_new:g} N: strings' deflection scaled by "
              f"{1 / ratio:.4g} (stiffness proportional to tension), refitted (max deflection error {err:.1%})")
    kept_se = {k: v for k, v in sb.standard_errors.items() if k not in law.params}   # e_BG's are unchanged
    extra = {}
    if getattr(sb, "dynamic", None) is not None:
        # the time domain's dynamic law was fitted at the old tension: dropped, so that the time
        # domain falls back to the restrung law (with its calibrated damping)
        extra["dynamic"] = None
        source += "; the dynamic (time-domain) law of the old stringing dropped"
    new = dataclasses.replace(sb, params=params, standard_errors=kept_se, covariance=None, covariance_names=(),
                              tests={}, source=source, **extra)
    return new, err
