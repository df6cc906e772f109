"""Reference integration of single impacts with ``scipy.integrate.solve_ivp``.

The same model as :mod:`impact.timedomain.integrate` (one :class:`ImpactBatch` row),
integrated by an adaptive Runge-Kutta method (DOP853) with a terminal event on
the force returning to zero.  It is the independent check of the batched
integrator in the tests and the baseline of ``benchmarks/bench_timedomain.py``
(one ``solve_ivp`` call per impact); the toolkit's predictions never use it.
"""
from __future__ import annotations

import numpy as np

from modalid.physics.laws import DAMPINGS, LAWS


def solve_one(batch, i, rtol=1e-11, atol=1e-13):
    """Integrate row ``i`` of ``batch`` to separation with ``solve_ivp``.

    Returns
    -------
    dict
        ``contact_time_s``, ``ball_velocity_m_per_s``, ``pos``, ``vel`` (d,),
        ``hysteresis_energy_j``, ``modal_damping_energy_j``.
    """
    from scipy.integrate import solve_ivp

    c, g = batch.output_vec[i], batch.input_vec[i]
    k, d = batch.stiffness_diag, batch.damping_diag
    mB = batch.ball_mass_kg
    force, params = LAWS[batch.law].force, batch.params
    damping = DAMPINGS[batch.damping_law].force
    dp = dict(batch.damping_params)
    if batch.damping_law == "hunt_crossley" and not dp:
        dp = {"damping_s_per_m": float(batch.damping_s_per_m[i])}
    n = c.size

    def parts(y):
        p, v, u, ud = y[:n], y[n:2 * n], y[2 * n], y[2 * n + 1]
        x, xd = u - c @ p, ud - c @ v
        xp = max(x, 0.0)
        fel = float(force(xp, **params))
        fu = fel + float(damping(xp, xd, fel, **dp))
        F = max(fu, 0.0) if (x > 0 or (x >= 0 and xd > 0)) else 0.0
        return p, v, ud, x, xd, F, fel, fu

    def rhs(t, y):
        p, v, ud, x, xd, F, fel, fu = parts(y)
        a = g * F - k * p - d * v
        return np.concatenate([v, a, [ud, -F / mB, (F - fel) * xd, float(d @ (v * v))]])

    def sep_x(t, y):
        return parts(y)[3] if t > 0 else 1.0
    sep_x.terminal, sep_x.direction = True, -1

    def sep_f(t, y):
        return parts(y)[7] if t > 0 else 1.0
    sep_f.terminal, sep_f.direction = True, -1

    y0 = np.concatenate([batch.pos0[i], batch.vel0[i], [0.0, batch.ball_velocity0[i], 0.0, 0.0]])
    h = float(batch.step_s[i])
    sol = solve_ivp(rhs, (0.0, 1e4 * h), y0, method="DOP853", rtol=rtol, atol=atol, events=(sep_x, sep_f),
                    first_step=h / 10, max_step=10 * h)
    hits = [(te[0], ye[0]) for te, ye in zip(sol.t_events, sol.y_events) if len(te)]
    t_end, y = min(hits, key=lambda e: e[0]) if hits else (np.nan, np.full(y0.shape, np.nan))
    return {"contact_time_s": t_end, "pos": y[:n], "vel": y[n:2 * n], "ball_velocity_m_per_s": y[2 * n + 1],
            "hysteresis_energy_j": y[2 * n + 2], "modal_damping_energy_j": y[2 * n + 3]}
