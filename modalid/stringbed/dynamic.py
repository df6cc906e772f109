"""The dynamic string-bed law: fitted by integrating the ball against the clamped bed.

The seed's law (:mod:`modalid.stringbed.core`) is fitted through the seed's
relations K = pi^2 m_B / Tc^2 and F_mean = C sqrt(K) (eqs. 1-2), which treat the
pulse as the half sine of a linear spring.  That is right for the approximate
method, which uses the same relations, but a stiffening law fitted that way and
then integrated lasts about 1.6 times the measured contact time.  The time
domain integrates the law, so it gets its own law, fitted so that the
integration reproduces the tests.

The law (docs/stringbed_dynamic.rst)
------------------------------------
The ball (mass m_B) on the clamped bed, x the deformation of ball + strings::

    m_B x'' = -F,   F = max(0, F_el(x) + F_h(x, x', F_el))   while in contact,

with F_el a restoring-force law of :data:`modalid.laws.LAWS` (``exponential``
alpha (e^{beta x} - 1) or ``power`` k x^p) and F_h a hysteresis term of
:data:`modalid.laws.DAMPINGS`:

* ``hunt_crossley``  F_h = c F_el(x) x'                 (Hunt & Crossley 1975)
* ``kelvin_voigt``   F_h = d x'                          (the spring-dashpot of
  Goodwill & Haake's and Cross's ball models)
* ``power``          F_h = d (x / x_ref)^n x', x_ref = 10 mm  (Hunt & Crossley's
  lambda x^n x'; n = 0 is Kelvin-Voigt, n = p with a power spring is
  ``hunt_crossley``)
* ``hunt_crossley_force``  F_h = c F_ref (F_el(x) / F_ref)^n x', F_ref = 1 kN
  (n = 1 is ``hunt_crossley``, n = 0 Kelvin-Voigt with d = c F_ref)
* ``hunt_crossley_rate``  F_h = c F_el(x) sign(x') |x' / v_ref|^q, v_ref = 1 m/s
  (q = 1 is ``hunt_crossley``; q = 0 a rate-independent loop, loading on
  (1 + c) F_el and unloading on (1 - c) F_el, e^2 = (1 - c) / (1 + c)); like
  Hunt-Crossley its clamped COR does not depend on the mass, whatever q

The ball leaves when x returns to 0 or when F_el + F_h does (the strings cannot
pull the ball); a strain energy left in the bed at that moment is lost to the
ball (it is counted with the bed's loss).

The fit
-------
Residuals, one pair a COR test i (speed v_i, rebound v'_i, contact time Tc_i):
(e_int(v_i) - v'_i / v_i) / s_e and (Tc_int(v_i) / Tc_i - 1) / s_T, where
e_int, Tc_int come from integrating the law (:func:`integrate_clamped`); static
ball-on-strings points add (F_el(x_j) - F_j) / s_F.  A test without a contact
time adds its e residual only.  The scales s_e, s_T, s_F start at 0.01,
1 % and 2 % of the largest static force; after a first fit of every candidate
family they are set to the residual standard deviations of the best candidate
(floored at 2e-4, 2e-4 and 0.1 % of the largest force), and the family
(elastic law x hysteresis law) with the lowest Bayesian information criterion
chi^2 + p ln(m) is refitted with them (families within 2 of it, which the COR
tests cannot tell apart, are told apart by the static tests when given: the one
whose F_el meets them best; Kass & Raftery 1995).  Parameters are fitted on a log scale
(p - 1 for a power exponent; the damping exponent n linearly in [0, 4]) by
trust-region least squares with a Jacobian from forward differences, all
perturbed parameter sets integrated in one vectorised batch.  Covariance
s^2 (J^T J)^-1 with s^2 the weighted residual variance (m - p degrees of
freedom), mapped to the stored parameters.

References
----------
K. H. Hunt, F. R. E. Crossley, "Coefficient of restitution interpreted as
damping in vibroimpact", J. Appl. Mech. 42 (1975) 440-445.
S. R. Goodwill, S. J. Haake, "Spring damper model of an impact between a
tennis ball and racket", Proc. IMechE C 215 (2001) 1331-1341.
R. Cross, "The bounce of a ball", Am. J. Phys. 67 (1999) 222-227.
Y. Kawazoe (seed), eqs. 1-2 (the relations the approximate method keeps).
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats

from modalid.data import DynamicLaw
from modalid.errors import FitError
from modalid.laws import DAMPINGS, F_REF_N, LAWS, X_REF_M, dynamic_force

#: RK4 steps per contact time of the clamped integration (Tc to ~1e-7, e to ~1e-8)
DEFAULT_STEPS = 60
from modalid.settings.names import DAMPING_LAWS, ELASTIC_LAWS  # noqa: E402,F401  (the keys of LAWS, DAMPINGS: tested)
#: starting residual scales: e_BG [-], contact time [relative], static force [fraction of the largest]
SIGMA_START = (0.01, 0.01, 0.02)
#: floors of the residual scales (noise-free tests)
SIGMA_FLOOR = (2e-4, 2e-4, 1e-3)
DAMPING_EXPONENT_MAX = 4.0
RATE_EXPONENT_MAX = 2.0
FORCE_EXPONENT_MAX = 3.0
#: parameters fitted linearly between 0 and these bounds
_LINEAR = {"damping_exponent": DAMPING_EXPONENT_MAX, "damping_rate_exponent": RATE_EXPONENT_MAX,
           "damping_force_exponent": FORCE_EXPONENT_MAX}
#: BIC differences up to this are "not worth more than a bare mention" (Kass & Raftery 1995): families within it of
#: the best are told apart by the static tests, when there are any
BIC_TIE = 2.0
#: static points join the fit unless they raise the COR tests' chi-square beyond this upper-tail probability
STATIC_AGREEMENT_P = 0.0027
_FD_STEP = 1e-5
#: where, as a fraction of the step before the deformation's return to zero, the force is probed for an earlier root
SEPARATION_PROBE = 1e-3


# --------------------------------------------------------------------------- clamped integration


def _rows(params, n):
    return {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).astype(float) for k, v in dict(params).items()}


def hunt_crossley_number(e):
    r"""a = c U of the Hunt-Crossley law giving COR e on the clamped bed, any elastic law and mass.

    Notes
    -----
    With m x'' = -F_el(x) (1 + c x') and v = x', v dv / (1 + c v) = -F_el dx / m
    separates; equal strain energy in and out gives
    :math:`g(a) = a - \ln(1 + a) + a e + \ln(1 - a e) = 0` (one root in
    0 < a < 1/e), solved by bisection and two Newton steps.  0 at e = 1.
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


def elastic_contact_time(elastic, params, mass_kg, speed_m_per_s):
    """Contact-time estimate [s] of mass m at speed U on the elastic law alone (vectorised over params).

    The deflection x_m whose strain energy is m U^2 / 2 (Newton from above on the
    convex energy), then Tc = pi sqrt(m x_m / F_el(x_m)), the half period of the
    secant stiffness (exact for a linear spring).  Chooses step sizes only.
    """
    law = LAWS[elastic]
    U = np.asarray(speed_m_per_s, dtype=float)
    m = np.broadcast_to(np.asarray(mass_kg, dtype=float), U.shape)
    target = 0.5 * m * U * U
    x = np.full(U.shape, 0.01)
    for _ in range(200):
        low = law.energy(x, **params) < target
        if not np.any(low):
            break
        x = np.where(low, 2.0 * x, x)
    for _ in range(80):
        g = law.energy(x, **params) - target
        dx = g / np.maximum(law.force(x, **params), 1e-300)
        x = x - dx
        if np.all(np.abs(dx) <= 1e-12 * np.abs(x)):
            break
    return math.pi * np.sqrt(m * x / law.force(x, **params))


def integrate_clamped(elastic, elastic_params, damping, damping_params, speed_m_per_s, ball_mass_kg, *,
                      steps=DEFAULT_STEPS, step_s=None, max_contact_factor=40.0) -> dict:
    """The ball on the clamped bed integrated to separation, for every row at once.

    Parameters
    ----------
    elastic, damping : str
        Names in :data:`modalid.laws.LAWS` and :data:`modalid.laws.DAMPINGS`.
    elastic_params, damping_params : dict
        Parameters: scalars, or arrays (n,) (one parameter set a row).
    speed_m_per_s : array_like (n,)
        Approach speeds U [m/s].
    ball_mass_kg : float
        m_B [kg].
    steps : int
        RK4 steps per estimated contact time.
    step_s : array_like (n,), optional
        Step sizes [s] (default: the elastic estimate over ``steps``).
    max_contact_factor : float
        Rows still in contact after this many times ``steps`` steps give NaN
        (``separated`` False).

    Returns
    -------
    dict of ndarray (n,)
        ``cor`` (rebound / approach speed), ``contact_time_s``, ``peak_force_n``,
        ``max_deformation_m``, ``separation_deformation_m`` (x when the force
        returned to zero), ``hysteresis_energy_j`` (int (F - F_el) dx), ``separated``.

    Notes
    -----
    Fixed-step RK4 on (x, x'), x(0) = 0, x'(0) = U.  Separation: the first
    step where x or F_el + F_h turns non-positive; the fraction of the step is
    found by the Illinois method on min(x / x_s, (F_el + F_h) / F_s) evaluated by
    partial RK4 steps from the step's start (so Tc is not quantised).
    """
    U = np.atleast_1d(np.asarray(speed_m_per_s, dtype=float))
    n = U.size
    ep, dp = _rows(elastic_params, n), _rows(damping_params, n)
    m = float(ball_mass_kg)
    if step_s is None:
        h = elastic_contact_time(elastic, ep, m, U) / steps
    else:
        h = np.broadcast_to(np.asarray(step_s, dtype=float), (n,)).astype(float)
    el, dm = LAWS[elastic], DAMPINGS[damping]
    out = {k: np.full(n, np.nan) for k in ("cor", "contact_time_s", "peak_force_n", "max_deformation_m",
                                           "separation_deformation_m", "hysteresis_energy_j")}
    out["separated"] = np.zeros(n, bool)
    act = np.arange(n)                                   # rows still in contact
    ea, da, ha, Ua = ep, dp, h, U

    def force(x, v, e_, d_):
        return dynamic_force(x, v, el, e_, dm, d_)

    def rk4(x, v, hh, e_, d_, a0):
        half = 0.5 * hh
        v2 = v + half * a0
        a2 = force(x + half * v, v2, e_, d_)[0] * (-1.0 / m)
        v3 = v + half * a2
        a3 = force(x + half * v2, v3, e_, d_)[0] * (-1.0 / m)
        v4 = v + hh * a3
        a4 = force(x + hh * v3, v4, e_, d_)[0] * (-1.0 / m)
        return (x + hh / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
                v + hh / 6.0 * (a0 + 2.0 * a2 + 2.0 * a3 + a4))

    x, v = np.zeros(n), U.copy()
    F0, _, fu0 = force(x, v, ea, da)
    t = np.zeros(n)
    fmax, xmax = F0.copy(), np.zeros(n)
    max_steps = int(math.ceil(max_contact_factor * steps))
    for _ in range(max_steps):
        x1, v1 = rk4(x, v, ha, ea, da, F0 * (-1.0 / m))
        F1, _, fu1 = force(x1, v1, ea, da)
        ev = (x > 0) & ((x1 <= 0) | ((fu0 > 0) & (fu1 <= 0)))
        if np.any(ev):
            i = np.flatnonzero(ev)
            ei = {k: a_[i] for k, a_ in ea.items()}
            di = {k: a_[i] for k, a_ in da.items()}
            xs, fs = np.maximum(xmax[i], 1e-12), np.maximum(fmax[i], 1e-12)
            x0, v0, a0, hi_h = x[i], v[i], F0[i] * (-1.0 / m), ha[i]

            def state(s_):
                return rk4(x0, v0, s_ * hi_h, ei, di, a0)

            # x returning to zero (a smooth crossing of x(s))
            sx = np.ones(i.size)
            xr = x1[i] <= 0
            if xr.any():
                sx = np.where(xr, _illinois(lambda s_: state(s_)[0] / xs, x0 / xs, np.where(xr, x1[i] / xs, -1.0)), 1.0)
            xe, ve = state(sx)
            fue = force(xe, ve, ei, di)[2]
            # ... unless the force F_el + F_h vanished first (a dashpot pulling: the ball leaves with x > 0).  At
            # x = 0 a hysteresis term that vanishes with F_el (hunt_crossley_force, n < 1) gives F = 0 exactly, so
            # the force is also probed just before the x root: it may have crossed zero inside the step
            s_probe = sx * (1.0 - SEPARATION_PROBE)
            fup = force(*state(s_probe), ei, di)[2]
            early = xr & (fup < -1e-9 * fs)
            s_end = np.where(early, s_probe, sx)
            f_end = np.where(early, fup, fue)
            fr = np.where(xr, (fue < -1e-9 * fs) | early, fue <= 0)
            if fr.any():
                sf = _illinois(lambda s_: force(*state(s_ * s_end), ei, di)[2] / fs, fu0[i] / fs,
                               np.where(fr, f_end / fs, -1.0))
                sx = np.where(fr, sf * s_end, sx)
                xe, ve = state(sx)
            hi = sx
            xe = np.maximum(xe, 0.0)
            gi = act[i]
            out["contact_time_s"][gi] = t[i] + hi * hi_h
            out["cor"][gi] = -ve / Ua[i]
            out["separation_deformation_m"][gi] = xe
            out["peak_force_n"][gi] = fmax[i]
            out["max_deformation_m"][gi] = xmax[i]
            # the loop's area: the energy the ball lost less the strain energy left in the bed
            out["hysteresis_energy_j"][gi] = 0.5 * m * (Ua[i] ** 2 - ve ** 2) - el.energy(xe, **ei)
            out["separated"][gi] = True
            keep = ~ev
            if not keep.any():
                break
            act = act[keep]
            ea = {k: a_[keep] for k, a_ in ea.items()}
            da = {k: a_[keep] for k, a_ in da.items()}
            ha, Ua = ha[keep], Ua[keep]
            x1, v1, F1, fu1, t, fmax, xmax = (a_[keep] for a_ in (x1, v1, F1, fu1, t, fmax, xmax))
        t = t + ha
        fmax, xmax = np.maximum(fmax, F1), np.maximum(xmax, x1)
        x, v, F0, fu0 = x1, v1, F1, fu1
    return out


def _illinois(g, g_lo, g_hi, iters=40, tol=1e-9):
    """Root s in [0, 1] of g (vectorised) with g(0) = g_lo > 0 >= g(1) = g_hi, by the Illinois method.

    Stops when every iterate moved less than ``tol`` (a fraction of the step) or hit g = 0.
    """
    lo, hi = np.zeros(np.shape(g_lo)), np.ones(np.shape(g_lo))
    glo, ghi = np.asarray(g_lo, float).copy(), np.asarray(g_hi, float).copy()
    side = np.zeros(lo.shape, np.int8)
    prev = np.full(lo.shape, np.inf)
    s_ = hi
    for _ in range(iters):
        s_ = lo + glo * (hi - lo) / np.where(glo - ghi > 0, glo - ghi, 1.0)
        s_ = np.where((s_ > lo) & (s_ < hi), s_, 0.5 * (lo + hi))
        gs = g(s_)
        up = gs <= 0
        hi, lo = np.where(up, s_, hi), np.where(up, lo, s_)
        ghi = np.where(up, gs, np.where(side == -1, 0.5 * ghi, ghi))
        glo = np.where(up, np.where(side == 1, 0.5 * glo, glo), gs)
        side = np.where(up, 1, -1).astype(np.int8)
        if np.all((np.abs(s_ - prev) <= tol) | (np.abs(gs) <= 1e-14) | (hi - lo <= tol)):
            return s_
        prev = s_
    return s_


# --------------------------------------------------------------------------- parameters


def _transform(name):
    """(to_theta, from_theta, d param / d theta) of a parameter."""
    if name in _LINEAR:
        return (lambda p: p), (lambda t: t), (lambda t: np.ones_like(t))
    if name == "exponent":
        return (lambda p: math.log(p - 1.0)), (lambda t: 1.0 + np.exp(t)), np.exp
    return math.log, np.exp, np.exp


def _bounds(names):
    # a power spring stays (just) stiffening: p - 1 >= 1e-6
    lo = [0.0 if n in _LINEAR else (math.log(1e-6) if n == "exponent" else -np.inf) for n in names]
    hi = [_LINEAR[n] if n in _LINEAR else np.inf for n in names]
    return lo, hi


@dataclass(frozen=True)
class _Family:
    elastic: str
    damping: str

    @property
    def names(self):
        return tuple(LAWS[self.elastic].params) + tuple(DAMPINGS[self.damping].params)

    def split(self, values: dict):
        ne = len(LAWS[self.elastic].params)
        names = self.names
        return ({k: values[k] for k in names[:ne]}, {k: values[k] for k in names[ne:]})

    def theta(self, values: dict) -> np.ndarray:
        """Internal coordinates: a restoring force by its log force at x_ref and its log shape, the rest
        by :func:`_transform` (decorrelates the elastic pair)."""
        out = []
        for k in self.names:
            val = float(values[k])
            if k == "alpha_n":
                val = math.log(val * math.expm1(float(values["beta_per_m"]) * X_REF_M))
            elif k == "k_n_per_m_p":
                val = math.log(val * X_REF_M ** float(values["exponent"]))
            else:
                val = _transform(k)[0](val)
            out.append(val)
        return np.array(out)

    def values(self, theta) -> dict:
        theta = np.asarray(theta, dtype=float)
        raw = {k: theta[..., j] for j, k in enumerate(self.names)}
        out = {}
        for k in self.names:
            if k == "alpha_n":
                out[k] = np.exp(raw[k]) / np.expm1(np.exp(raw["beta_per_m"]) * X_REF_M)
            elif k == "k_n_per_m_p":
                out[k] = np.exp(raw[k]) / X_REF_M ** (1.0 + np.exp(raw["exponent"]))
            else:
                out[k] = _transform(k)[1](raw[k])
        return out

    def dvalues(self, theta) -> np.ndarray:
        """d params / d theta (p, p) by central differences."""
        theta = np.asarray(theta, dtype=float)
        p = theta.size
        D = np.zeros((p, p))
        for j in range(p):
            d = 1e-6 * (1.0 + abs(theta[j]))
            tp, tm = theta.copy(), theta.copy()
            tp[j] += d
            tm[j] -= d
            vp, vm = self.values(tp), self.values(tm)
            D[:, j] = [(float(vp[k]) - float(vm[k])) / (2 * d) for k in self.names]
        return D

    def clip(self, theta):
        lo, hi = _bounds(self.names)
        return np.clip(theta, np.array(lo) + 1e-9, np.array(hi) - 1e-9)


# --------------------------------------------------------------------------- result


@dataclass(frozen=True, eq=False)
class DynamicFit:
    """A fitted dynamic law and how its integration reproduces the tests.

    Attributes
    ----------
    law : modalid.data.DynamicLaw
    speed_m_per_s, e_bg, contact_time_s : ndarray (n,)
        The tests [m/s], [-], [s] (NaN where no contact time was measured).
    integrated_e_bg, integrated_contact_time_s, integrated_peak_force_n : ndarray (n,)
        The law integrated at each test's speed.
    static_deflection_m, static_force_n, integrated_static_force_n : ndarray (k,)
        Static ball-on-strings points and F_el there (empty without them).
    sigma : dict
        Residual scales used: ``e_bg``, ``contact_time_relative``, ``static_force_n``.
    candidates : tuple of dict
        Every family tried: ``family``, ``n_params``, ``chi2``, ``bic``, ``chosen``.
    n_integrations : int
        Batched integrations the fit took.
    notes : tuple of str
        What the fit decided that a user should know (static points left out).
    seconds : float
        Wall time of the fit [s].
    """

    law: DynamicLaw
    speed_m_per_s: np.ndarray
    e_bg: np.ndarray
    contact_time_s: np.ndarray
    integrated_e_bg: np.ndarray
    integrated_contact_time_s: np.ndarray
    integrated_peak_force_n: np.ndarray
    static_deflection_m: np.ndarray
    static_force_n: np.ndarray
    integrated_static_force_n: np.ndarray
    sigma: dict
    candidates: tuple
    n_integrations: int
    seconds: float
    notes: tuple = ()

    @property
    def e_bg_residual(self) -> np.ndarray:
        """Integrated - measured e_BG [-]."""
        return self.integrated_e_bg - self.e_bg

    @property
    def contact_time_relative_residual(self) -> np.ndarray:
        """Integrated / measured contact time - 1 [-] (NaN without a contact time)."""
        return self.integrated_contact_time_s / self.contact_time_s - 1.0


def _quality(e_res, t_res, f_res, n_tests) -> dict:
    t_ok = t_res[np.isfinite(t_res)]
    q = {"n_tests": float(n_tests), "n_contact_times": float(t_ok.size),
         "e_bg_rms": float(np.sqrt(np.mean(e_res ** 2))), "e_bg_max_abs": float(np.max(np.abs(e_res)))}
    if t_ok.size:
        q["contact_time_rms_relative"] = float(np.sqrt(np.mean(t_ok ** 2)))
        q["contact_time_max_relative"] = float(np.max(np.abs(t_ok)))
    if f_res.size:
        q["static_force_rms_n"] = float(np.sqrt(np.mean(f_res ** 2)))
    return q


# --------------------------------------------------------------------------- the fit


class _Problem:
    """Residuals of one family for many parameter sets at once (one batched integration)."""

    def __init__(self, family, v, e, tc, m, xs, fs, step_s, sigma, steps):
        self.f, self.v, self.e, self.tc, self.m, self.steps = family, v, e, tc, m, steps
        self.xs, self.fs, self.h = xs, fs, step_s
        self.timed = np.isfinite(tc)
        self.sigma = sigma
        self.calls = 0

    def residuals(self, thetas) -> np.ndarray:
        """(k, m_res) weighted residuals of k parameter vectors (1e3 where a test did not separate)."""
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):   # trial parameters may be extreme
            return self._residuals(thetas)

    def _residuals(self, thetas) -> np.ndarray:
        thetas = np.atleast_2d(thetas)
        k, n = thetas.shape[0], self.v.size
        vals = self.f.values(np.repeat(thetas, n, axis=0))
        ep, dp = self.f.split(vals)
        r = integrate_clamped(self.f.elastic, ep, self.f.damping, dp, np.tile(self.v, k), self.m,
                              steps=self.steps, step_s=np.tile(self.h, k), max_contact_factor=4.0)
        self.calls += 1
        s_e, s_t, s_f = self.sigma
        cor = r["cor"].reshape(k, n)
        tci = r["contact_time_s"].reshape(k, n)
        parts = [(cor - self.e) / s_e, (tci[:, self.timed] / self.tc[self.timed] - 1.0) / s_t]
        if self.xs.size:
            evals = self.f.split(self.f.values(thetas))[0]
            Fi = LAWS[self.f.elastic].force(self.xs[None, :], **{a: np.asarray(b)[:, None] for a, b in evals.items()})
            parts.append((Fi - self.fs) / s_f)
        res = np.concatenate(parts, axis=1)
        return np.where(np.isfinite(res), res, 1e3)

    def fun(self, theta):
        return self.residuals(theta[None, :])[0]

    def jac(self, theta):
        p = theta.size
        d = _FD_STEP * (1.0 + np.abs(theta))
        lo, hi = _bounds(self.f.names)
        sign = np.where(theta + d > np.array(hi), -1.0, 1.0)
        pert = theta[None, :] + np.diag(sign * d)
        r = self.residuals(np.vstack([theta[None, :], pert]))
        return ((r[1:] - r[0][None, :]) / (sign * d)[:, None]).T

    def solve(self, starts):
        """Least squares from the best of ``starts`` (theta vectors, evaluated in one batch)."""
        S = np.array([self.f.clip(s) for s in starts])
        r = self.residuals(S)
        best = S[int(np.argmin(np.sum(r * r, axis=1)))]
        lo, hi = _bounds(self.f.names)
        sol = optimize.least_squares(self.fun, best, jac=self.jac, bounds=(lo, hi), method="trf", x_scale=1.0,
                                     xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=200)
        return sol


def _starts(family, v, e, tc, m, xs, fs, seed_law=None):
    """Starting theta vectors of a family: a small grid around values from the tests' relations."""
    timed = np.isfinite(tc)
    e_mean = float(np.clip(np.mean(e), 0.05, 0.99))
    v_mean = float(np.mean(v))
    tc_med = float(np.median(tc[timed])) if timed.any() else None
    elastic_starts = []
    if xs.size >= 2 and not timed.any():
        from modalid.stringbed.core import fit_law_static
        try:
            elastic_starts.append(dict(fit_law_static(family.elastic, xs, fs).params))
        except FitError:
            pass
    if timed.any():
        from modalid.stringbed.core import fit_law_contact_times
        try:   # only a start: a seed-relation fit that fails (a bed that barely stiffens) is no loss
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                seed = fit_law_contact_times(family.elastic, v[timed], e[timed], tc[timed], m).params
        except (FitError, ArithmeticError, ValueError, np.linalg.LinAlgError):
            seed = None
        if seed is not None:
            for scale in (1.0, 2.0, 3.0, 5.0):      # integrated, the seed-relation law lasts longer: stiffen it
                p = dict(seed)
                if family.elastic == "exponential":
                    for bs in (0.6, 1.0, 1.6):
                        elastic_starts.append({"alpha_n": p["alpha_n"] * scale / bs, "beta_per_m": p["beta_per_m"] * bs})
                else:
                    F_mean = m * (1 + e_mean) * v_mean / tc_med
                    x_m = F_mean * tc_med ** 2 / (math.pi ** 2 * m)   # the linear spring's deflection at F_mean
                    for ex in (1.2, 1.5, 2.0, 3.0):
                        elastic_starts.append({"k_n_per_m_p": scale * F_mean / x_m ** ex, "exponent": ex})
    if timed.any():
        # starts from the linear spring of the median contact time, whatever the seed fit gave (a bed that barely
        # stiffens has no seed-relation fit)
        k_lin = math.pi ** 2 * m / tc_med ** 2
        x_typ = v_mean * tc_med / math.pi
        if family.elastic == "exponential":
            for bx in (0.3, 1.0, 3.0):
                b_ = bx / x_typ
                elastic_starts.append({"alpha_n": k_lin / b_, "beta_per_m": b_})
        else:
            for ex in (1.1, 1.5, 2.5):
                elastic_starts.append({"k_n_per_m_p": k_lin / x_typ ** (ex - 1.0), "exponent": ex})
    if not elastic_starts:
        if seed_law is not None:
            elastic_starts.append(dict(seed_law))
        else:
            raise FitError("the dynamic law needs contact times or static ball_on_strings points")
    # a representative stiffness and deformation for the damping starts
    if tc_med is None:
        tc_med = float(np.median(elastic_contact_time(family.elastic, elastic_starts[0], m, v)))
    zeta = -math.log(e_mean) / math.sqrt(math.pi ** 2 + math.log(e_mean) ** 2)
    d_kv = 2.0 * zeta * math.pi * m / tc_med
    x_typ = v_mean * tc_med / math.pi
    damping_starts = []
    if family.damping == "hunt_crossley":
        a = float(hunt_crossley_number(e_mean))
        damping_starts = [{"damping_s_per_m": a / v_mean * s} for s in (0.7, 1.0, 1.4)]
    elif family.damping == "hunt_crossley_rate":
        a = float(hunt_crossley_number(e_mean))
        c0 = (1.0 - e_mean ** 2) / (1.0 + e_mean ** 2)     # q = 0: e^2 = (1 - c) / (1 + c)
        damping_starts = [{"damping_coefficient": c0, "damping_rate_exponent": 0.0},
                          {"damping_coefficient": math.sqrt(c0 * a / v_mean), "damping_rate_exponent": 0.5},
                          {"damping_coefficient": a / v_mean, "damping_rate_exponent": 1.0}]
    elif family.damping == "hunt_crossley_force":
        a = float(hunt_crossley_number(e_mean))
        f_typ = 0.5 * math.pi * m * (1.0 + e_mean) * v_mean / tc_med / F_REF_N   # half-sine peak / F_ref
        damping_starts = [{"damping_s_per_m": a / v_mean * f_typ ** (1.0 - n_), "damping_force_exponent": n_}
                          for n_ in (0.0, 0.5, 1.0, 1.5)]
    elif family.damping == "kelvin_voigt":
        damping_starts = [{"damping_n_s_per_m": d_kv * s} for s in (0.7, 1.0, 1.4)]
    else:
        for n_ in (0.0, 0.5, 1.0, 2.0):
            damping_starts.append({"damping_n_s_per_m": d_kv / (0.5 * x_typ / 0.01) ** n_, "damping_exponent": n_})
    starts = []
    for es in elastic_starts:
        for ds in damping_starts:
            starts.append(family.theta({**es, **ds}))
    return starts


def _covariance(prob, sol, n_res):
    J = sol.jac
    p = J.shape[1]
    dof = max(n_res - p, 1)
    s2 = float(sol.fun @ sol.fun) / dof
    cov_t = s2 * np.linalg.pinv(J.T @ J)
    D = prob.f.dvalues(sol.x)
    return D @ cov_t @ D.T


def fit_dynamic_law(speed_m_per_s, rebound_speed_m_per_s, contact_time_s, ball_mass_kg, *, static_deflection_m=None,
                    static_force_n=None, elastic="auto", damping="auto", steps=DEFAULT_STEPS, source="fit",
                    seed_law=None) -> DynamicFit:
    """Fit the dynamic string-bed law to COR tests (and static tests) by integrating them.

    A pure function of arrays (the bootstrap calls it on resampled tests).

    Parameters
    ----------
    speed_m_per_s, rebound_speed_m_per_s : array_like (n,)
        Inbound and rebound speeds of the head-clamped COR tests [m/s].
    contact_time_s : array_like (n,)
        Measured contact times [s]; NaN where not measured.
    ball_mass_kg : float
        m_B [kg].
    static_deflection_m, static_force_n : array_like (k,), optional
        Static ball-on-strings points [m], [N] (they constrain F_el).
    elastic : {"auto", "exponential", "power"}
        Restoring-force law; "auto" tries both.
    damping : {"auto", "hunt_crossley", "kelvin_voigt", "power", "hunt_crossley_rate", "hunt_crossley_force"}
        Hysteresis law; "auto" tries all five.
    steps : int
        RK4 steps per contact time.
    source : str
        Text stored in the law.
    seed_law : dict, optional
        Elastic parameters to start from when there are neither contact times nor
        static points (no fit of F_el is then possible: refused).

    Returns
    -------
    DynamicFit

    Raises
    ------
    FitError
        Fewer tests than parameters, no contact time and no static points, a
        family whose integration does not reproduce the tests at all.

    Notes
    -----
    See the module docstring: BIC selection over the families, residual scales
    from the best candidate, covariance from the Jacobian of the integrated
    residuals.
    """
    t0 = time.perf_counter()
    v = np.asarray(speed_m_per_s, dtype=float).ravel()
    vr = np.asarray(rebound_speed_m_per_s, dtype=float).ravel()
    tc = np.asarray(contact_time_s, dtype=float).ravel()
    if not (v.size == vr.size == tc.size) or v.size == 0:
        raise FitError("speeds, rebound speeds and contact times must be arrays of one length > 0")
    if not (np.all(v > 0) and np.all(vr > 0) and np.all(vr <= v)):
        raise FitError("COR tests need 0 < rebound speed <= inbound speed")
    e = vr / v
    xs = np.asarray(static_deflection_m if static_deflection_m is not None else [], dtype=float).ravel()
    fs = np.asarray(static_force_n if static_force_n is not None else [], dtype=float).ravel()
    if xs.size != fs.size:
        raise FitError("static deflections and forces differ in length")
    timed = np.isfinite(tc)
    if not timed.any() and xs.size < 2:
        raise FitError("the dynamic law needs contact times (contact_time_s) or static ball_on_strings points")
    m = float(ball_mass_kg)
    els = ELASTIC_LAWS if elastic == "auto" else (elastic,)
    dms = DAMPING_LAWS if damping == "auto" else (damping,)
    for name, known, what in ((els, LAWS, "restoring-force"), (dms, DAMPINGS, "hysteresis")):
        bad = [x for x in name if x not in known]
        if bad:
            raise FitError(f"unknown {what} law {bad[0]!r}; known: {', '.join(known)}")
    fmax = float(np.max(np.abs(fs))) if fs.size else 1.0
    calls = [0]
    notes = []
    none = np.zeros(0)

    def fit_all(families, xs_, fs_, sigma, starts_from=None):
        out = {}
        for fam in families:
            n_res = v.size + int(timed.sum()) + xs_.size
            if n_res <= len(fam.names):
                continue
            starts = _starts(fam, v, e, tc, m, xs_, fs_, seed_law)
            if starts_from is not None:
                starts = [starts_from] + starts
            h = _steps(fam, starts[0], v, tc, m, steps)
            prob = _Problem(fam, v, e, tc, m, xs_, fs_, h, sigma, steps)
            try:
                sol = prob.solve(starts)
            except (ValueError, np.linalg.LinAlgError, FitError):
                calls[0] += prob.calls
                continue
            calls[0] += prob.calls
            out[fam] = (prob, sol)
        return out

    def split(prob, sol):
        r = sol.fun
        k = int(timed.sum())
        return r[:v.size] * prob.sigma[0], r[v.size:v.size + k] * prob.sigma[1], r[v.size + k:] * prob.sigma[2]

    def scales(re, rt, rf):
        return (max(float(np.sqrt(np.mean(re ** 2))), SIGMA_FLOOR[0]),
                max(float(np.sqrt(np.mean(rt ** 2))) if rt.size else SIGMA_FLOOR[1], SIGMA_FLOOR[1]),
                max(float(np.sqrt(np.mean(rf ** 2))) if rf.size else SIGMA_FLOOR[2] * fmax, SIGMA_FLOOR[2] * fmax))

    families = [_Family(a_, b_) for a_ in els for b_ in dms]
    # 1. the families on the COR tests alone when they have contact times (the integration must reproduce
    #    them); the static points only when there are too few contact times to fix the restoring force
    cor_only = int(timed.sum()) >= 2
    sx, sf = (none, none) if cor_only else (xs, fs)
    fits = fit_all(families, sx, sf, (SIGMA_START[0], SIGMA_START[1], SIGMA_START[2] * fmax))
    if not fits:
        raise FitError(f"{v.size} COR test(s) cannot fit a dynamic law (need more tests than its parameters)")
    best = min(fits, key=lambda f_: float(fits[f_][1].fun @ fits[f_][1].fun))
    sig = scales(*split(*fits[best]))
    n_res = v.size + int(timed.sum()) + sx.size
    cands = []
    for fam, (prob, sol) in fits.items():
        re, rt, rf = split(prob, sol)
        chi2 = float(np.sum((re / sig[0]) ** 2) + np.sum((rt / sig[1]) ** 2) + np.sum((rf / sig[2]) ** 2))
        k = len(fam.names)
        cands.append({"family": f"{fam.elastic} + {fam.damping}", "n_params": k, "chi2": chi2,
                      "bic": chi2 + k * math.log(n_res), "_fam": fam})
    chosen = min(cands, key=lambda c: c["bic"])
    if cor_only and xs.size >= 2:
        # families the COR tests cannot tell apart (BIC within BIC_TIE of the best) differ in how the law carries
        # over to other masses; the static tests are independent evidence on the restoring force: the family
        # whose F_el meets them best is chosen among the tied ones
        tied = [c for c in cands if c["bic"] <= chosen["bic"] + BIC_TIE]
        if len(tied) > 1:
            def static_misfit(c):
                ep_, _ = c["_fam"].split(c["_fam"].values(fits[c["_fam"]][1].x))
                with np.errstate(all="ignore"):
                    r_ = LAWS[c["_fam"].elastic].force(xs, **ep_) - fs
                return float(r_ @ r_) if np.all(np.isfinite(r_)) else math.inf
            for c in tied:
                c["static_rms_n"] = math.sqrt(static_misfit(c) / xs.size)
            pick = min(tied, key=lambda c: (c["static_rms_n"], c["bic"]))
            if pick is not chosen and math.isfinite(pick["static_rms_n"]):
                notes.append(f"{pick['family']} chosen over {chosen['family']} (BIC {pick['bic'] - chosen['bic']:+.1f}, "
                             f"within {BIC_TIE:g}: the COR tests do not tell them apart): its restoring force meets "
                             f"the static tests at {pick['static_rms_n']:.1f} N rms, against "
                             f"{chosen['static_rms_n']:.1f} N")
                chosen = pick
    fam = chosen["_fam"]
    prob0, sol0 = fits[fam]

    def refit(xs_, fs_, sigma, theta):
        vals0 = fam.values(theta)
        ep0, dp0 = fam.split(vals0)
        r0 = integrate_clamped(fam.elastic, ep0, fam.damping, dp0, v, m, steps=steps)
        calls[0] += 1
        h = np.where(np.isfinite(r0["contact_time_s"]), r0["contact_time_s"], prob0.h * steps) / steps
        prob = _Problem(fam, v, e, tc, m, xs_, fs_, h, sigma, steps)
        sol = prob.solve([theta])
        calls[0] += prob.calls
        return prob, sol

    # 2. refit with the residual scales of the best candidate
    prob, sol = refit(sx, sf, sig, sol0.x)
    used_static = sx.size > 0
    # 3. static points join when they agree with the integrated tests
    if cor_only and xs.size >= 2:
        from modalid.stringbed.core import fit_law_static
        try:
            s_f = max(fit_law_static(fam.elastic, xs, fs).rms, SIGMA_FLOOR[2] * fmax)
        except FitError:
            s_f = SIGMA_START[2] * fmax
        chi_cor = float(sol.fun @ sol.fun)
        pj, sj = refit(xs, fs, (sig[0], sig[1], s_f), sol.x)
        re, rt, rf = split(pj, sj)
        chi_joint = float(np.sum((re / sig[0]) ** 2) + np.sum((rt / sig[1]) ** 2))
        limit = float(stats.chi2.isf(STATIC_AGREEMENT_P, len(fam.names)))
        if chi_joint - chi_cor <= limit:
            prob, sol, used_static = pj, sj, True
            n_res += xs.size
        else:
            notes.append(f"the {xs.size} static ball_on_strings point(s) disagree with the integrated COR tests "
                         f"(joining them raises the tests' chi-square by {chi_joint - chi_cor:.1f}, above "
                         f"{limit:.1f}): the time-domain law is fitted to the COR tests alone (a string bed is "
                         f"stiffer in an impact than under a static load)")
    xs_u, fs_u = (xs, fs) if used_static else (none, none)
    cov = _covariance(prob, sol, n_res)
    vals = {k: float(val) for k, val in fam.values(sol.x).items()}
    ep, dp = fam.split(vals)
    final = integrate_clamped(fam.elastic, ep, fam.damping, dp, v, m, steps=steps)
    calls[0] += 1
    e_int, tc_int = final["cor"], final["contact_time_s"]
    if not np.all(np.isfinite(e_int)) or not np.all(np.isfinite(tc_int)):
        raise FitError(f"the fitted {fam.elastic} + {fam.damping} law does not separate at every tested speed")
    f_int = LAWS[fam.elastic].force(xs, **ep) if xs.size else np.zeros(0)
    quality = _quality(e_int - e, tc_int / tc - 1.0, f_int - fs, v.size)
    quality.update({"sigma_e_bg": sig[0], "sigma_contact_time_relative": sig[1],
                    "static_points_used": float(xs_u.size)})
    names = fam.names
    se = {k: float(math.sqrt(max(cov[j, j], 0.0))) for j, k in enumerate(names)}
    law = DynamicLaw(elastic_law=fam.elastic, elastic_params=ep, damping_law=fam.damping, damping_params=dp,
                     ball_mass_kg=m, standard_errors=se, covariance=cov, covariance_names=names, source=source,
                     quality=quality)
    for c in cands:
        c["chosen"] = c["_fam"] == fam
        del c["_fam"]
    return DynamicFit(law=law, speed_m_per_s=v, e_bg=e, contact_time_s=tc, integrated_e_bg=e_int,
                      integrated_contact_time_s=tc_int, integrated_peak_force_n=final["peak_force_n"],
                      static_deflection_m=xs, static_force_n=fs, integrated_static_force_n=f_int,
                      sigma={"e_bg": sig[0], "contact_time_relative": sig[1],
                             "static_force_n": float(prob.sigma[2]) if used_static else math.nan},
                      candidates=tuple(sorted(cands, key=lambda c: c["bic"])), n_integrations=calls[0],
                      seconds=time.perf_counter() - t0, notes=tuple(notes))


def _steps(fam, theta0, v, tc, m, steps):
    """Step sizes [s] of the fit: the measured contact time (or the start's estimate) over ``steps``."""
    ep, _ = fam.split(fam.values(theta0))
    est = elastic_contact_time(fam.elastic, ep, m, v)
    ref = np.where(np.isfinite(tc), np.fmin(tc, est), est)
    return ref / steps


def clamped_law_check(law: DynamicLaw, speed_m_per_s, ball_mass_kg=None, steps=DEFAULT_STEPS) -> dict:
    """The dynamic law integrated on the clamped bed at the given speeds (see :func:`integrate_clamped`)."""
    m = law.ball_mass_kg if ball_mass_kg is None else float(ball_mass_kg)
    return integrate_clamped(law.elastic_law, law.elastic_params, law.damping_law, law.damping_params,
                             speed_m_per_s, m, steps=steps)
