"""The ball on the head-clamped string bed: one batched integrator and one contact-time estimate.

Used by the string-bed fit (:mod:`modalid.stringbed.dynamic_fit`, which integrates the COR
tests to fit the dynamic law), by ``modalid stringbed``'s plots and by the time domain
(:mod:`impact.timedomain.contact`, the clamped check of a model's contact law), so that the
law the fit chooses is the law the time domain integrates, by the same code.

The model (docs/stringbed_dynamic.rst)
--------------------------------------
The ball (mass m) on the immovable bed, x the deformation of ball + strings::

    m x'' = -F,   F = max(0, F_el(x) + F_h(x, x', F_el))   while in contact,

x(0) = 0, x'(0) = U, with F_el a restoring-force law of :data:`modalid.physics.laws.LAWS`
and F_h a hysteresis term of :data:`modalid.physics.laws.DAMPINGS`
(:func:`modalid.physics.laws.dynamic_force`).  The ball leaves when x returns to 0 or when
F_el + F_h does (the strings cannot pull); strain energy left in the bed then is lost to
the ball.

The numerics
------------
Fixed-step RK4 on (x, x') with every row (one speed and one parameter set) stepping
together, each with its own step h = T_est / steps.  Separation is the first step where
x or F_el + F_h turns non-positive; its fraction of the step is found afterwards for all
rows in one batch, by the Illinois method on min(x / x_s, (F_el + F_h) / F_s) evaluated
by partial RK4 steps from the step's start (so the contact time is not quantised by the
step).  Peak force and largest deformation are the largest step samples, refined by the
parabola through the three samples around them.  RK4's global error is O((h / Tc)^4):
with 60 steps a contact time, Tc to about 1e-7 and e to about 1e-8 relative
(tests/modalid/stringbed/test_dynamic.py against scipy's solve_ivp).

References
----------
K. H. Hunt, F. R. E. Crossley, "Coefficient of restitution interpreted as damping in
vibroimpact", J. Appl. Mech. 42 (1975) 440-445.
M. Dowell, P. Jarratt, "A modified regula falsi method for computing the root of an
equation", BIT 11 (1971) 168-174 (the Illinois method).
"""
from __future__ import annotations

import math

import numpy as np

from modalid.physics.laws import DAMPINGS, LAWS

#: RK4 steps per estimated contact time of the clamped integration (Tc to ~1e-7, e to ~1e-8)
DEFAULT_STEPS = 60
#: where, as a fraction of the step before the deformation's return to zero, the force is probed for an earlier root
SEPARATION_PROBE = 1e-3
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
OUTPUTS = ("cor", "contact_time_s", "peak_force_n", "max_deformation_m", "separation_deformation_m",
           "hysteresis_energy_j")


def strain_energy(elastic, params, x_m):
    """Strain energy int_0^x F_el(s) ds [J] of a restoring-force law at deflection x [m].

    The law's closed form (:attr:`modalid.physics.laws.Law.energy`); Gauss-Legendre with 16
    points for a law without one.
    """
    law = LAWS[elastic] if isinstance(elastic, str) else elastic
    if law.energy is not None:
        return law.energy(x_m, **params)
    x = np.asarray(x_m, dtype=float)
    s = 0.5 * x[..., None] * (_GL_X + 1.0)
    p = {k: np.asarray(v, dtype=float)[..., None] for k, v in params.items()}
    return 0.5 * x * np.sum(_GL_W * law.force(s, **p), axis=-1)


def contact_time_estimate(elastic, params, mass_kg, speed_m_per_s):
    """A-priori contact time [s] of mass m at speed U on the elastic law alone (vectorised).

    Parameters
    ----------
    elastic : str or Law
        Restoring-force law.
    params : dict
        Its parameters: scalars or arrays broadcasting with the speeds.
    mass_kg : float or array_like
        The mass m [kg] (the ball on the clamped bed, or the two-body effective mass).
    speed_m_per_s : array_like
        Approach speeds U [m/s].

    Notes
    -----
    The deflection x_m whose strain energy is m U^2 / 2 (Newton from above on the convex
    energy), then Tc = pi sqrt(m x_m / F_el(x_m)), the half period of the secant stiffness:
    exact for a linear spring, within ~20 % for the fitted laws.  Chooses step sizes only.
    """
    law = LAWS[elastic] if isinstance(elastic, str) else elastic
    U = np.asarray(speed_m_per_s, dtype=float)
    m = np.asarray(mass_kg, dtype=float)
    m, U = np.broadcast_arrays(m, U)
    target = 0.5 * m * U * U
    x = np.full(U.shape, 0.01)
    for _ in range(200):
        low = strain_energy(law, params, x) < target
        if not np.any(low):
            break
        x = np.where(low, 2.0 * x, x)
    for _ in range(80):
        g = strain_energy(law, params, x) - target
        dx = g / np.maximum(law.force(x, **params), 1e-300)
        x = x - dx
        if np.all(np.abs(dx) <= 1e-12 * np.abs(x)):
            break
    return math.pi * np.sqrt(m * x / law.force(x, **params))


def _rows(params, n):
    return {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).astype(float) for k, v in dict(params).items()}


class _Force:
    """F, F_el + F_h of one law pair (:func:`modalid.physics.laws.dynamic_force` without its dispatch)."""

    def __init__(self, elastic, damping):
        self.el, self.dm = LAWS[elastic], DAMPINGS[damping]
        self.fel, self.fh = self.el.force, self.dm.force

    def __call__(self, x, v, ep, dp):
        # dynamic_force's contact test (x > 0, or x = 0 while closing) is left out: a row is integrated from
        # x = 0 closing to its separation only, so x <= 0 comes with x' <= 0, where F_el(0) = 0 leaves
        # F_h(0, x' <= 0) <= 0 for every law of DAMPINGS, and max(0, F_el + F_h) is 0 as out of contact
        xp = np.maximum(x, 0.0)
        fel = self.fel(xp, **ep)
        fu = fel + self.fh(xp, v, fel, **dp)
        return np.maximum(fu, 0.0), fu


def _rk4(force, x, v, h, ep, dp, a0, minv):
    """One RK4 step of length h (per row) of m x'' = -F from (x, v) with x''(0) = a0."""
    half = 0.5 * h
    v2 = v + half * a0
    a2 = force(x + half * v, v2, ep, dp)[0] * minv
    v3 = v + half * a2
    a3 = force(x + half * v2, v3, ep, dp)[0] * minv
    v4 = v + h * a3
    a4 = force(x + h * v3, v4, ep, dp)[0] * minv
    h6 = h * (1.0 / 6.0)
    return x + h6 * (v + 2.0 * (v2 + v3) + v4), v + h6 * (a0 + 2.0 * (a2 + a3) + a4)


def _parabola_peak(fm, f0, fp):
    """Vertex value of the parabola through equally spaced samples (fm, f0, fp)."""
    den = fm - 2.0 * f0 + fp
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.where(den < 0, 0.5 * (fm - fp) / np.where(den < 0, den, -1.0), 0.0)
    return f0 - 0.25 * (fm - fp) * delta


def integrate_clamped(elastic, elastic_params, damping, damping_params, speed_m_per_s, ball_mass_kg, *,
                      steps=DEFAULT_STEPS, step_s=None, max_contact_factor=40.0) -> dict:
    """The ball on the clamped bed integrated to separation, for every row at once.

    Parameters
    ----------
    elastic, damping : str
        Names in :data:`modalid.physics.laws.LAWS` and :data:`modalid.physics.laws.DAMPINGS`.
    elastic_params, damping_params : dict
        Parameters: scalars, or arrays (n,) (one parameter set a row).
    speed_m_per_s : array_like (n,)
        Approach speeds U [m/s].
    ball_mass_kg : float
        m [kg].
    steps : int
        RK4 steps per estimated contact time.
    step_s : array_like (n,), optional
        Step sizes [s] (default: :func:`contact_time_estimate` over ``steps``).
    max_contact_factor : float
        Rows still in contact after this many times ``steps`` steps give NaN
        (``separated`` False).

    Returns
    -------
    dict of ndarray (n,)
        ``cor`` (rebound / approach speed), ``contact_time_s``, ``peak_force_n``,
        ``max_deformation_m``, ``separation_deformation_m`` (x when the force
        returned to zero), ``hysteresis_energy_j`` (the energy the ball lost less the
        strain energy left in the bed [J]), ``separated``.

    Notes
    -----
    See the module docstring: fixed-step RK4 on (x, x'); the step of separation is
    recorded per row and located for all rows at once at the end.
    """
    U = np.atleast_1d(np.asarray(speed_m_per_s, dtype=float))
    n = U.size
    ep, dp = _rows(elastic_params, n), _rows(damping_params, n)
    m = float(ball_mass_kg)
    if step_s is None:
        h = contact_time_estimate(elastic, ep, m, U) / steps
    else:
        h = np.broadcast_to(np.asarray(step_s, dtype=float), (n,)).astype(float)
    force = _Force(elastic, damping)
    ev_state = _step_to_separation(force, ep, dp, U, h, m, int(math.ceil(max_contact_factor * steps)))
    return _separate(force, ep, dp, U, h, m, ev_state, n)


def _step_to_separation(force, ep, dp, U, h, m, max_steps):
    """March every row to the step in which it separates; the rows' states at the start of that step."""
    n = U.size
    minv = -1.0 / m
    act = np.arange(n)
    ea, da, ha = ep, dp, h
    x, v = np.zeros(n), U.copy()
    F0, fu0 = force(x, v, ea, da)
    fm1 = np.full(n, -np.inf)            # the sample before (for the peak refinement)
    xm1 = np.full(n, -np.inf)
    t = np.zeros(n)
    fmax, xmax = F0.copy(), np.zeros(n)
    rec = {k: [] for k in ("row", "x0", "v0", "F0", "fu0", "x1", "fu1", "t", "fmax", "xmax")}
    for _ in range(max_steps):
        x1, v1 = _rk4(force, x, v, ha, ea, da, F0 * minv, minv)
        F1, fu1 = force(x1, v1, ea, da)
        # local maxima at the current sample, refined by a parabola through its neighbours
        pk = (F0 >= fm1) & (F0 > F1)
        if pk.any():
            fmax = np.where(pk, np.maximum(fmax, _parabola_peak(fm1, F0, F1)), fmax)
        pk = (x >= xm1) & (x > x1)
        if pk.any():
            xmax = np.where(pk, np.maximum(xmax, _parabola_peak(xm1, x, x1)), xmax)
        ev = (x > 0) & ((x1 <= 0) | ((fu0 > 0) & (fu1 <= 0)))
        if ev.any():
            for k, a_ in (("row", act), ("x0", x), ("v0", v), ("F0", F0), ("fu0", fu0), ("x1", x1), ("fu1", fu1),
                          ("t", t), ("fmax", fmax), ("xmax", xmax)):
                rec[k].append(a_[ev])
            keep = ~ev
            if not keep.any():
                break
            act = act[keep]
            ea = {k: a_[keep] for k, a_ in ea.items()}
            da = {k: a_[keep] for k, a_ in da.items()}
            ha = ha[keep]
            x1, v1, F1, fu1, F0, x, t, fmax, xmax = (a_[keep] for a_ in (x1, v1, F1, fu1, F0, x, t, fmax, xmax))
        t = t + ha
        fmax, xmax = np.maximum(fmax, F1), np.maximum(xmax, x1)
        fm1, xm1 = F0, x
        x, v, F0, fu0 = x1, v1, F1, fu1
    return {k: (np.concatenate(a_) if a_ else np.zeros(0, int if k == "row" else float)) for k, a_ in rec.items()}


def _separate(force, ep, dp, U, h, m, s, n):
    """Locate the separation inside the recorded step of every row (one batch) and fill the outputs."""
    out = {k: np.full(n, np.nan) for k in OUTPUTS}
    out["separated"] = np.zeros(n, bool)
    i = s["row"]
    if i.size == 0:
        return out
    minv = -1.0 / m
    ei = {k: a_[i] for k, a_ in ep.items()}
    di = {k: a_[i] for k, a_ in dp.items()}
    xs, fs = np.maximum(s["xmax"], 1e-12), np.maximum(s["fmax"], 1e-12)
    x0, v0, a0, hi_h, fu0 = s["x0"], s["v0"], s["F0"] * minv, h[i], s["fu0"]

    def state(s_, j=slice(None)):
        return _rk4(force, x0[j], v0[j], s_ * hi_h[j], _at(ei, j), _at(di, j), a0[j], minv)

    # x returning to zero (a smooth crossing of x(s)): Newton on the partial step, dx/ds = h x'
    sx = np.ones(i.size)
    xr = s["x1"] <= 0
    if xr.any():
        j = np.flatnonzero(xr)
        sx[j] = _x_root(lambda s_, k=slice(None): state(s_, j[k]), x0[j], s["x1"][j], hi_h[j], xs[j])
    xe, ve = state(sx)
    fue = force(xe, ve, ei, di)[1]
    # ... unless the force F_el + F_h vanished first (a dashpot pulling: the ball leaves with x > 0).  At x = 0 a
    # hysteresis term that vanishes with F_el (hunt_crossley_force, n < 1) gives F = 0 exactly, so the force is
    # also probed just before the x root: it may have crossed zero inside the step
    s_probe = sx * (1.0 - SEPARATION_PROBE)
    fup = force(*state(s_probe), ei, di)[1]
    early = xr & (fup < -1e-9 * fs)
    s_end = np.where(early, s_probe, sx)
    f_end = np.where(early, fup, fue)
    fr = np.where(xr, (fue < -1e-9 * fs) | early, fue <= 0)
    if fr.any():
        j = np.flatnonzero(fr)
        ej, dj, fj = _at(ei, j), _at(di, j), fs[j]
        sx[j] = s_end[j] * _illinois(lambda s_: force(*state(s_ * s_end[j], j), ej, dj)[1] / fj, fu0[j] / fj,
                                     f_end[j] / fj)
        xe, ve = state(sx)
    xe = np.maximum(xe, 0.0)
    out["contact_time_s"][i] = s["t"] + sx * hi_h
    out["cor"][i] = -ve / U[i]
    out["separation_deformation_m"][i] = xe
    out["peak_force_n"][i] = s["fmax"]
    out["max_deformation_m"][i] = s["xmax"]
    # the loop's area: the energy the ball lost less the strain energy left in the bed
    out["hysteresis_energy_j"][i] = 0.5 * m * (U[i] ** 2 - ve ** 2) - strain_energy(force.el, ei, xe)
    out["separated"][i] = True
    return out


def _at(params, j):
    return {k: a_[j] for k, a_ in params.items()}


def _x_root(state, x0, x1, h, scale, iters=12, tol=1e-13):
    """Fraction s in (0, 1] of the step where x(s) of the partial RK4 step returns to zero (x0 > 0 >= x1).

    ``state(s, k)`` is the partial step's (x, x') at fractions s of rows k.  Newton with dx/ds = h x'(s)
    from the linear guess (the partial step's own derivative differs from h x' at O(h^4), so it converges to
    ``tol`` in 3-5 steps); a row where it does not (x' >= 0 at an iterate) is left to the Illinois method.
    """
    s_ = np.clip(x0 / (x0 - x1), 0.0, 1.0)
    for _ in range(iters):
        x, v = state(s_)
        ok = v < 0
        step = np.where(ok, x / np.where(ok, h * v, -1.0), 0.0)
        s_ = np.clip(s_ - step, 0.0, 1.0)
        if np.all(ok & (np.abs(step) <= tol)):
            return s_
    bad = np.flatnonzero(~ok | (np.abs(step) > tol))
    if bad.size:   # pragma: no cover - Newton converges on every law of DAMPINGS
        s_[bad] = _illinois(lambda q: state(q, bad)[0] / scale[bad], x0[bad] / scale[bad], x1[bad] / scale[bad])
    return s_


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
