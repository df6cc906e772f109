"""Batched fixed-step RK4 integration of ball-on-racket impacts with a
separation event per impact.

Every impact of a batch is one row of the arrays; all rows step together
(vectorised NumPy), each with its own step size, and each stops at its own
separation event.  The model of one row (see :mod:`impact.timedomain.model` and
:mod:`impact.timedomain.contact`):

    r'' = -k * r - d * r' + g F,         (racket: rigid body + modes)
    u'' = -F / m_B,                      (ball, u along z toward the racket)
    x = u - c . r,   x' = u' - c . r'    (deformation of ball + strings)
    F = max(0, F_el(x) + F_h(x, x'))  in contact, else 0   (modalid.physics.laws.dynamic_force)

with F_h the hysteresis term of the string bed's dynamic law (Hunt-Crossley
c F_el x', Kelvin-Voigt d x', or d (x/x_ref)^n x'; docs/stringbed_dynamic.rst),
or, for a model without one, c_h F_el x' with c_h calibrated per impact to e_BG
(:mod:`impact.timedomain.contact`),

plus two energy integrals, W_h' = (F - F_el(x)) x' (dissipated in ball and
strings) and W_m' = sum_k 2 zeta_k w_k q_k'^2 (dissipated by the modal damping).

Separation event: after the start, the first time the force returns to zero,
either because x crosses 0 (located on the cubic Hermite interpolant of x over
the step, from x and x' at both ends, refined by one Newton step) or because the
unclamped force F_el + F_h crosses 0 while x > 0 (linear interpolation; the
strings cannot pull the ball, which leaves with strain energy in the bed).  The state at the
event is then computed by a partial RK4 step of the located length from the
start of that step, so the contact time is not quantised by the step.

Peak force and maximum deformation are the largest local maxima of the
step-end samples, refined by a parabola through the three samples around each.

Accuracy: RK4's global error is O((h/T_c)^4); with the default 120 steps per
estimated contact time, energy balances to about 1e-8 relative (1e-10 on an
elastic law; tests/impact/timedomain/test_engine.py, benchmarks/bench_timedomain.py).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from modalid.physics.laws import DAMPINGS, LAWS

DEFAULT_STEPS_PER_CONTACT = 120
MAX_CONTACT_FACTOR = 40      # give up after 40 estimated contact times
STABILITY_OMEGA_H = 0.25     # h <= 0.25 / w_max for the fastest mode (accuracy, not only stability)


@dataclass(frozen=True)
class ImpactBatch:
    """Inputs of a batch of n impacts with d generalised coordinates.

    Attributes
    ----------
    output_vec : ndarray (n, d)     c: impact-point displacement per coordinate
    input_vec : ndarray (n, d)      g = M_g^-1 c
    stiffness_diag : ndarray (d,)   diag(M_g^-1 K_g) [1/s^2]
    damping_diag : ndarray (d,)     diag(M_g^-1 D_g) [1/s]
    pos0, vel0 : ndarray (n, d)     initial coordinates and rates
    ball_velocity0 : ndarray (n,)   ball velocity along +z (toward the racket) [m/s]
    damping_s_per_m : ndarray (n,)  Hunt-Crossley coefficient c_h [s/m] (``damping_law`` "hunt_crossley")
    step_s : ndarray (n,)           step size h [s]
    ball_mass_kg : float
    law : str                       name in :data:`modalid.physics.laws.LAWS`
    params : dict                   the law's parameters
    damping_law : str               name in :data:`modalid.physics.laws.DAMPINGS`
    damping_params : dict           its parameters (scalars), except "hunt_crossley", whose
                                    coefficient is the per-impact ``damping_s_per_m``
    """

    output_vec: np.ndarray
    input_vec: np.ndarray
    stiffness_diag: np.ndarray
    damping_diag: np.ndarray
    pos0: np.ndarray
    vel0: np.ndarray
    ball_velocity0: np.ndarray
    damping_s_per_m: np.ndarray
    step_s: np.ndarray
    ball_mass_kg: float
    law: str
    params: dict
    damping_law: str = "hunt_crossley"
    damping_params: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.ball_velocity0.shape[0]


def contact_force(x, xd, law_force, params, damping_force, damping_params):
    """Contact force, its elastic part and the unclamped force [N] at deformation x [m], rate x' [m/s].

    F = max(0, F_el(x) + F_h(x, x', F_el)) in contact (x > 0), else 0; the
    unclamped F_el + F_h is what the separation event watches.  Every law of
    :mod:`modalid.physics.laws` has F_el(0) = 0, so F_el(max(x, 0)) is 0 out of contact.
    """
    xp = np.maximum(x, 0.0)
    fel = law_force(xp, **params)
    fu = fel + damping_force(xp, xd, fel, **damping_params)
    return np.where((x > 0) | ((x >= 0) & (xd > 0)), np.maximum(fu, 0.0), 0.0), fel, fu


class _Cols:
    """Per-impact constants of the active impacts, coordinate-major (d, n) for contiguous row operations."""

    def __init__(self, c, g, dp, h, per_row):
        self.c, self.g, self.dp, self.h, self.per_row = c, g, dp, h, per_row

    @classmethod
    def of(cls, b: ImpactBatch):
        if b.damping_law == "hunt_crossley" and "damping_s_per_m" not in b.damping_params:
            dp, per_row = {"damping_s_per_m": np.asarray(b.damping_s_per_m, dtype=float).copy()}, True
        else:
            dp, per_row = {k: float(v) for k, v in b.damping_params.items()}, False
        return cls(np.ascontiguousarray(b.output_vec.T, dtype=float), np.ascontiguousarray(b.input_vec.T, dtype=float),
                   dp, np.asarray(b.step_s, dtype=float).copy(), per_row)

    def sub(self, i):
        dp = {k: v[i] for k, v in self.dp.items()} if self.per_row else self.dp
        return _Cols(self.c[:, i], self.g[:, i], dp, self.h[i], self.per_row)


class _Model:
    """The right-hand side of a batch: state Z (2d + 4, n) = (r, r', u, u', W_h, W_m)."""

    def __init__(self, b: ImpactBatch):
        d = b.output_vec.shape[1]
        self.d = d
        self.k = np.asarray(b.stiffness_diag, dtype=float)[:, None]
        self.dd = np.asarray(b.damping_diag, dtype=float)[:, None]
        self.flex = np.flatnonzero((self.k[:, 0] > 0) | (self.dd[:, 0] > 0))
        self.kf, self.df = self.k[self.flex], self.dd[self.flex]
        self.force, self.params, self.mB = LAWS[b.law].force, dict(b.params), float(b.ball_mass_kg)
        self.damping = DAMPINGS[b.damping_law].force

    def gaps(self, cols, Z):
        d = self.d
        x = Z[2 * d] - (cols.c * Z[:d]).sum(axis=0)
        xd = Z[2 * d + 1] - (cols.c * Z[d:2 * d]).sum(axis=0)
        return x, xd

    def deriv(self, cols, Z):
        """dZ/dt and (F, x, x', F_el + F_h) at Z."""
        d = self.d
        x, xd = self.gaps(cols, Z)
        F, fel, fu = contact_force(x, xd, self.force, self.params, self.damping, cols.dp)
        dZ = np.empty_like(Z)
        dZ[:d] = Z[d:2 * d]
        acc = dZ[d:2 * d]
        np.multiply(cols.g, F, out=acc)
        if len(self.flex):
            f = self.flex
            P, V = Z[f], Z[d + f]
            acc[f] -= self.kf * P + self.df * V
            dZ[2 * d + 3] = (self.df * V * V).sum(axis=0)
        else:
            dZ[2 * d + 3] = 0.0
        dZ[2 * d] = Z[2 * d + 1]
        dZ[2 * d + 1] = F * (-1.0 / self.mB)
        dZ[2 * d + 2] = (F - fel) * xd
        return dZ, F, x, xd, fu

    def rk4(self, cols, Z, h, k1=None):
        """One RK4 step of length h (n,) from Z; k1 = dZ/dt at Z when known."""
        if k1 is None:
            k1 = self.deriv(cols, Z)[0]
        hh = 0.5 * h
        k2 = self.deriv(cols, Z + hh * k1)[0]
        k3 = self.deriv(cols, Z + hh * k2)[0]
        k4 = self.deriv(cols, Z + h * k3)[0]
        k2 += k3
        k2 *= 2.0
        k2 += k1
        k2 += k4
        k2 *= h / 6.0
        return Z + k2


def _parabola_peak(fm, f0, fp):
    """Vertex value of the parabola through equally spaced samples (fm, f0, fp)."""
    den = fm - 2.0 * f0 + fp
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.where(den < 0, 0.5 * (fm - fp) / den, 0.0)
    return f0 - 0.25 * (fm - fp) * delta


def integrate(batch: ImpactBatch, record: bool = False, max_steps: int = 40 * DEFAULT_STEPS_PER_CONTACT):
    """Integrate every impact of ``batch`` to its separation event.

    Parameters
    ----------
    batch : ImpactBatch
    record : bool
        Keep the step-by-step history of every row (for a few impacts only).
    max_steps : int
        Rows not separated after this many steps keep NaN results and
        ``separated = False``.

    Returns
    -------
    dict of ndarray, axis 0 = impacts
        ``contact_time_s``, ``peak_force_n``, ``max_deformation_m``, ``pos``,
        ``vel`` (n, d) at separation, ``ball_velocity_m_per_s``,
        ``hysteresis_energy_j``, ``modal_damping_energy_j``,
        ``separation_deformation_m`` (x when the force returned to zero: > 0
        when the strings let go first), ``separated``
        (bool), ``n_steps``; with ``record``, ``history``: one dict per impact of
        arrays ``time_s``, ``force_n``, ``deformation_m``, ``ball_velocity_m_per_s``,
        ``point_velocity_m_per_s`` (impact point, rigid + modes) and
        ``modal_point_velocity_m_per_s`` (the modes' part), sampled at the step
        starts up to separation.
    """
    n, dof = batch.output_vec.shape
    out = _empty_outputs(n, dof)
    if n == 0:
        return out
    model = _Model(batch)
    cols = _Cols.of(batch)
    d = dof
    Z = np.zeros((2 * d + 4, n))
    Z[:d] = batch.pos0.T
    Z[d:2 * d] = batch.vel0.T
    Z[2 * d + 1] = batch.ball_velocity0
    idx = np.arange(n)
    t = np.zeros(n)
    fmax, xmax = np.zeros(n), np.zeros(n)
    f_m2 = f_m1 = x_m2 = x_m1 = np.zeros(n)
    done = np.zeros(n, bool)
    hist = dict(F=[], x=[], ud=[], w=[], wm=[]) if record else None
    k1, F0, x0, xd0, fu0 = model.deriv(cols, Z)
    step = 0
    while len(idx) and step < max_steps:
        if record:
            V = Z[d:2 * d]
            for key, val in (("F", F0), ("x", x0), ("ud", Z[2 * d + 1]), ("w", (cols.c * V).sum(axis=0)),
                             ("wm", (cols.c[3:] * V[3:]).sum(axis=0))):
                hist[key].append(np.array(val))
        if step >= 2:   # local maxima at the previous sample, refined by a parabola
            fmax, xmax = _refined_peak(fmax, f_m2, f_m1, F0), _refined_peak(xmax, x_m2, x_m1, x0)
        fmax, xmax = np.maximum(fmax, F0), np.maximum(xmax, x0)
        Zn = model.rk4(cols, Z, cols.h, k1)
        k1n, F1, x1, xd1, fu1 = model.deriv(cols, Zn)
        step += 1
        t = t + cols.h
        ev_x = (x0 > 0) & (x1 <= 0)
        ev_f = (x0 > 0) & (x1 > 0) & (fu0 > 0) & (fu1 <= 0)
        ev = (ev_x | ev_f) & ~done
        if np.any(ev):
            i = np.flatnonzero(ev)
            h = cols.h[i]
            sub = cols.sub(i)
            s, Ze = _separation(model, sub, Z[:, i], h, x0[i], xd0[i], x1[i], xd1[i], fu0[i], fu1[i], ev_x[i], ev_f[i])
            xe, _ = model.gaps(sub, Ze)
            gi = idx[i]
            out["contact_time_s"][gi] = t[i] - h + s * h
            out["pos"][gi], out["vel"][gi] = Ze[:d].T, Ze[d:2 * d].T
            out["ball_velocity_m_per_s"][gi] = Ze[2 * d + 1]
            out["hysteresis_energy_j"][gi] = Ze[2 * d + 2]
            out["modal_damping_energy_j"][gi] = Ze[2 * d + 3]
            out["separation_deformation_m"][gi] = np.maximum(xe, 0.0)
            out["peak_force_n"][gi], out["max_deformation_m"][gi] = fmax[i], xmax[i]
            out["separated"][gi] = True
            out["n_steps"][gi] = step
            done = done | ev
        f_m2, f_m1, x_m2, x_m1 = f_m1, F0, x_m1, x0
        Z, k1, F0, x0, xd0, fu0 = Zn, k1n, F1, x1, xd1, fu1
        if record:
            if np.all(done):
                break
        elif done.sum() >= max(1, len(done) // 4):
            keep = ~done
            idx = idx[keep]
            cols = cols.sub(keep)
            Z, k1 = Z[:, keep], k1[:, keep]
            t, fmax, xmax, f_m2, f_m1, x_m2, x_m1, F0, x0, xd0, fu0, done = (
                a[keep] for a in (t, fmax, xmax, f_m2, f_m1, x_m2, x_m1, F0, x0, xd0, fu0, done))
    if record:
        out["history"] = _histories(hist, out, batch.step_s)
    return out


def _empty_outputs(n, dof) -> dict:
    """The outputs of :func:`integrate` before any impact separates (NaN, not separated)."""
    return {"contact_time_s": np.full(n, np.nan), "peak_force_n": np.full(n, np.nan),
            "max_deformation_m": np.full(n, np.nan), "pos": np.full((n, dof), np.nan),
            "vel": np.full((n, dof), np.nan), "ball_velocity_m_per_s": np.full(n, np.nan),
            "hysteresis_energy_j": np.full(n, np.nan), "modal_damping_energy_j": np.full(n, np.nan),
            "separation_deformation_m": np.full(n, np.nan), "separated": np.zeros(n, bool),
            "n_steps": np.zeros(n, int)}


def _refined_peak(best, y_m2, y_m1, y0):
    """The running maximum with a local maximum at the previous sample refined by the parabola through three."""
    pk = (y_m1 >= y_m2) & (y_m1 > y0)
    return np.where(pk, np.maximum(best, _parabola_peak(y_m2, y_m1, y0)), best) if np.any(pk) else best


#: where, as a fraction of the step before the deformation's return to zero, the force is probed for an earlier root
SEPARATION_PROBE = 1e-3


def _separation(model, sub, Z0, h, x0, xd0, x1, xd1, fu0, fu1, ev_x, ev_f):
    """The fraction s of the step where the ball leaves, and the state there, for the rows of a step's event.

    The earlier of: x returning to 0 (the Hermite root, one Newton correction on the partial RK4
    step), and F_el + F_h returning to 0 with x > 0 (the strings let go first: a dashpot, or a
    hysteresis term larger than the restoring force near x = 0, as F_h ~ F_el^n with n < 1). The
    force is probed just before the x root on the partial step, as in
    :func:`modalid.physics.clamped.integrate_clamped`, and its root is found by the Illinois
    method on partial RK4 steps (not interpolated over the step).
    """
    s = _crossing(x0, xd0 * h, x1, xd1 * h, fu0, fu1, ev_x, ev_f | ((fu0 > 0) & (fu1 < 0)))
    Ze = model.rk4(sub, Z0, s * h)
    xe, xde = model.gaps(sub, Ze)
    xcross = ev_x & ~((fu0 > 0) & (fu1 < 0))
    corr = np.where(xcross & (xde < 0), -xe / np.where(xde < 0, xde * h, -1.0), 0.0)   # one Newton correction
    if np.any(corr != 0):
        s = np.clip(s + corr, 1e-12, 1.0)
        Ze = model.rk4(sub, Z0, s * h)
    # a force root before the x root (or a force crossing inside the step): refine it on partial steps
    probe = np.where(xcross, s * (1.0 - SEPARATION_PROBE), 1.0)
    g_probe = np.where(xcross, fu_at_rows(model, sub, Z0, h, slice(None), probe), fu1)
    need = (fu0 > 0) & (g_probe <= 0)
    if np.any(need):
        j = np.flatnonzero(need)
        sj = _illinois(lambda frac: fu_at_rows(model, sub, Z0, h, j, frac), np.zeros(j.size), probe[j], fu0[j],
                       g_probe[j])
        s = s.copy()
        s[j] = np.clip(sj, 1e-12, 1.0)
        Ze = model.rk4(sub, Z0, s * h)
    return s, Ze


def fu_at_rows(model, sub, Z0, h, rows, frac):
    """F_el + F_h of ``rows`` after a partial RK4 step of ``frac`` of their step from Z0."""
    part = sub if isinstance(rows, slice) else sub.sub(rows)
    return model.deriv(part, model.rk4(part, Z0[:, rows], frac * h[rows]))[4]


def _illinois(g, lo, hi, g_lo, g_hi, iters=40, tol=1e-10):
    """First roots in [lo, hi] of g (vectorised over rows), g(lo) > 0 >= g(hi): where g stops being positive.

    The Illinois method (Dowell, Jarratt 1971), with a bisection step wherever the secant would not
    shrink the bracket (g(hi) = 0 exactly, as a force clipped at zero gives: the first zero is wanted).
    """
    lo, hi, g_lo, g_hi = (np.array(a, dtype=float) for a in (lo, hi, g_lo, g_hi))
    side, same = np.zeros(lo.size), np.zeros(lo.size, int)
    for _ in range(iters):
        den = np.where(g_hi - g_lo != 0, g_hi - g_lo, -1.0)
        m = hi - g_hi * (hi - lo) / den
        secant = (g_hi < 0) & (m > lo) & (m < hi) & (same < 3)   # else bisect: g(hi) = 0, or a slow side
        m = np.where(secant, m, 0.5 * (lo + hi))
        gm = g(m)
        pos = gm > 0
        lo, g_lo = np.where(pos, m, lo), np.where(pos, gm, g_lo)
        hi, g_hi = np.where(pos, hi, m), np.where(pos, g_hi, gm)
        g_hi = np.where(pos & (side > 0), 0.5 * g_hi, g_hi)          # the end kept twice is halved (Illinois)
        g_lo = np.where(~pos & (side < 0), 0.5 * g_lo, g_lo)
        new_side = np.where(pos, 1.0, -1.0)
        same = np.where(new_side == side, same + 1, 0)
        side = new_side
        if np.all(hi - lo <= tol):
            break
    return 0.5 * (lo + hi)

def _crossing(x0, dx0, x1, dx1, f0, f1, ev_x, ev_f):
    """Fraction s in (0, 1] of the step where the force returns to zero.

    x-crossing: root of the cubic Hermite interpolant of x (values x0, x1 and
    step-scaled derivatives dx0, dx1), Newton from the linear guess; crossing of
    the unclamped force (f0, f1): linear interpolation.  The earlier of the two.
    """
    s = np.clip(x0 / np.where(x0 - x1 > 0, x0 - x1, 1.0), 0.0, 1.0)
    for _ in range(6):
        s2, s3 = s * s, s * s * s
        h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        val = h00 * x0 + h10 * dx0 + h01 * x1 + h11 * dx1
        der = (6 * s2 - 6 * s) * x0 + (3 * s2 - 4 * s + 1) * dx0 + (-6 * s2 + 6 * s) * x1 + (3 * s2 - 2 * s) * dx1
        s = np.clip(s - np.where(der < 0, val / np.where(der < 0, der, -1.0), 0.0), 0.0, 1.0)
    sx = np.where(ev_x, s, np.inf)
    sf = np.where(ev_f, np.clip(f0 / np.where(f0 - f1 > 0, f0 - f1, 1.0), 0.0, 1.0), np.inf)
    return np.clip(np.minimum(sx, sf), 1e-12, 1.0)


def _histories(hist, out, step_s):
    """Per-impact histories from the step samples, cut at separation (the event sample appended)."""
    arr = {k: np.asarray(v) for k, v in hist.items()}     # (n_samples, n)
    res = []
    for g in range(arr["F"].shape[1]):
        t = np.arange(arr["F"].shape[0]) * step_s[g]
        tsep = out["contact_time_s"][g]
        keep = t < tsep if np.isfinite(tsep) else np.ones_like(t, bool)
        h = {"time_s": t[keep], "force_n": arr["F"][keep, g], "deformation_m": arr["x"][keep, g],
             "ball_velocity_m_per_s": arr["ud"][keep, g], "point_velocity_m_per_s": arr["w"][keep, g],
             "modal_point_velocity_m_per_s": arr["wm"][keep, g]}
        res.append(h)
    return res
