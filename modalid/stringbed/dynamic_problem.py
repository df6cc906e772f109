"""The parameterisation and the residuals of the dynamic string-bed fit (:mod:`modalid.stringbed.dynamic`).

A family is one restoring-force law of :data:`modalid.physics.laws.LAWS` with one hysteresis
law of :data:`modalid.physics.laws.DAMPINGS`.  Its parameters are fitted in internal
coordinates theta (:class:`Family`: log scale, p - 1 of a power exponent on a log scale, the
damping exponents linearly between bounds); :class:`Problem` gives the weighted residuals of
many theta at once by one batched clamped integration
(:func:`modalid.physics.clamped.integrate_clamped`), and its Jacobian by forward differences
with every perturbed parameter set in the same batch.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from modalid.errors import FitError
from modalid.physics.clamped import contact_time_estimate, integrate_clamped
from modalid.physics.laws import DAMPINGS, LAWS, X_REF_M
from modalid.stringbed.core import fit_law_contact_times, fit_law_static

DAMPING_EXPONENT_MAX = 4.0
RATE_EXPONENT_MAX = 2.0
FORCE_EXPONENT_MAX = 3.0
#: parameters fitted linearly between 0 and these bounds
_LINEAR = {"damping_exponent": DAMPING_EXPONENT_MAX, "damping_rate_exponent": RATE_EXPONENT_MAX,
           "damping_force_exponent": FORCE_EXPONENT_MAX}
#: forward-difference step of the Jacobian, relative to 1 + |theta|
_FD_STEP = 1e-5
#: the starts of a family are ranked on at most this many of the tests (evenly by speed)
START_TESTS = 48

def transform(name):
    """(to_theta, from_theta, d param / d theta) of a parameter."""
    if name in _LINEAR:
        return (lambda p: p), (lambda t: t), (lambda t: np.ones_like(t))
    if name == "exponent":
        return (lambda p: math.log(p - 1.0)), (lambda t: 1.0 + np.exp(t)), np.exp
    return math.log, np.exp, np.exp


def bounds(names):
    # a power spring stays (just) stiffening: p - 1 >= 1e-6
    lo = [0.0 if n in _LINEAR else (math.log(1e-6) if n == "exponent" else -np.inf) for n in names]
    hi = [_LINEAR[n] if n in _LINEAR else np.inf for n in names]
    return lo, hi


@dataclass(frozen=True)
class Family:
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
                val = transform(k)[0](val)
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
                out[k] = transform(k)[1](raw[k])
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
        lo, hi = bounds(self.names)
        return np.clip(theta, np.array(lo) + 1e-9, np.array(hi) - 1e-9)


class Problem:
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
        """Residuals at theta; the forward-difference Jacobian there comes from the same batch (kept for
        :meth:`jac`: the integration's cost hardly grows with the rows, so the Jacobian is nearly free)."""
        d = _FD_STEP * (1.0 + np.abs(theta))
        hi = np.array(bounds(self.f.names)[1])
        step = np.where(theta + d > hi, -d, d)
        r = self.residuals(np.vstack([theta[None, :], theta[None, :] + np.diag(step)]))
        self._jac = (np.array(theta, dtype=float), ((r[1:] - r[0][None, :]) / step[:, None]).T)
        return r[0]

    def jac(self, theta):
        kept = getattr(self, "_jac", None)
        if kept is None or not np.array_equal(kept[0], theta):
            self.fun(theta)
        return self._jac[1]

    def _for_starts(self):
        """The problem on at most START_TESTS of the tests (evenly by speed): it ranks the starts."""
        if self.v.size <= START_TESTS:
            return self
        i = evenly_by_speed(self.v, START_TESTS)
        return Problem(self.f, self.v[i], self.e[i], self.tc[i], self.m, self.xs, self.fs, self.h[i], self.sigma,
                       self.steps)

    def solve(self, starts, tol=1e-10):
        """Least squares from the best of ``starts`` (theta vectors, evaluated in one batch) to ``tol``
        (scipy's xtol, ftol and gtol)."""
        S = np.array([self.f.clip(s) for s in starts])
        ranking = self._for_starts() if len(S) > 1 else self
        r = ranking.residuals(S)
        if ranking is not self:
            self.calls += ranking.calls
        best = S[int(np.argmin(np.sum(r * r, axis=1)))]
        lo, hi = bounds(self.f.names)
        sol = optimize.least_squares(self.fun, best, jac=self.jac, bounds=(lo, hi), method="trf", x_scale=1.0,
                                     xtol=tol, ftol=tol, gtol=tol, max_nfev=200)
        return sol


def evenly_by_speed(v, k) -> np.ndarray:
    """Indices (sorted) of k of the tests at speeds v, evenly spread over them in speed order (all when k >= n)."""
    v = np.asarray(v, dtype=float)
    if k >= v.size:
        return np.arange(v.size)
    order = np.argsort(v, kind="stable")
    return np.sort(order[np.unique(np.round(np.linspace(0, v.size - 1, k)).astype(int))])


def starts(family, v, e, tc, m, xs, fs, seed_law=None):
    """Starting theta vectors of a family: a small grid around values from the tests' relations."""
    timed = np.isfinite(tc)
    e_mean = float(np.clip(np.mean(e), 0.05, 0.99))
    v_mean = float(np.mean(v))
    tc_med = float(np.median(tc[timed])) if timed.any() else None
    elastic_starts = []
    if xs.size >= 2 and not timed.any():
        try:
            elastic_starts.append(dict(fit_law_static(family.elastic, xs, fs).params))
        except FitError:
            pass
    if timed.any():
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
    if tc_med is None:   # the start's own estimate of the contact time (no measured one)
        tc_med = float(np.median(contact_time_estimate(family.elastic, elastic_starts[0], m, v)))
    damping_starts = DAMPINGS[family.damping].starts(e_mean, v_mean, tc_med, m)
    return [family.theta({**es, **ds}) for es in elastic_starts for ds in damping_starts]


def covariance(prob, sol, n_res):
    J = sol.jac
    p = J.shape[1]
    dof = max(n_res - p, 1)
    s2 = float(sol.fun @ sol.fun) / dof
    cov_t = s2 * np.linalg.pinv(J.T @ J)
    D = prob.f.dvalues(sol.x)
    return D @ cov_t @ D.T


def step_sizes(fam, theta0, v, tc, m, steps):
    """Step sizes [s] of the fit: the measured contact time (or the start's estimate) over ``steps``."""
    ep, _ = fam.split(fam.values(theta0))
    est = contact_time_estimate(fam.elastic, ep, m, v)
    ref = np.where(np.isfinite(tc), np.fmin(tc, est), est)
    return ref / steps
