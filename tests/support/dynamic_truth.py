"""Independent truths for the dynamic string-bed law: hysteresis laws integrated by scipy's solve_ivp.

Nothing here uses modalid's law family or integrator: each truth is its own
right-hand side (a ball on the clamped bed, and the same contact on a free
rigid racket with one or two modes), integrated by an adaptive Runge-Kutta
method (DOP853, or Radau for the ball/strings in series) with a terminal event
on the contact force returning to zero.
"""
from __future__ import annotations

import abc
import math

import numpy as np
from scipy.integrate import solve_ivp

M_BALL = 0.057


class Truth(abc.ABC):
    """A contact law F(x, x') [N] with ``state`` extra states (0, or 1 for a series element)."""

    extra = 0

    @abc.abstractmethod
    def force(self, x, xd, z=None):
        """F [N] at deformation x [m], rate xd [m/s] and extra states z."""

    def extra_rate(self, x, xd, z):
        return np.zeros(0)


class HuntCrossleyExp(Truth):
    """F = alpha (e^{beta x} - 1) (1 + c x')."""

    def __init__(self, alpha=250.0, beta=50.0, c=0.010):
        self.alpha, self.beta, self.c = alpha, beta, c

    def force(self, x, xd, z=None):
        return self.alpha * math.expm1(self.beta * x) * (1.0 + self.c * xd)


class HuntCrossleyPower(Truth):
    """F = k x^p (1 + c x')."""

    def __init__(self, k=2.5e5, p=1.6, c=0.012):
        self.k, self.p, self.c = k, p, c

    def force(self, x, xd, z=None):
        return self.k * max(x, 0.0) ** self.p * (1.0 + self.c * xd)


class ForcePowerExp(Truth):
    """F = F_el + c F_ref (F_el / F_ref)^n x', F_el = alpha (e^{beta x} - 1), F_ref = 1 kN."""

    def __init__(self, alpha=98.0, beta=64.0, c=0.0093, n=0.6):
        self.alpha, self.beta, self.c, self.n = alpha, beta, c, n

    def force(self, x, xd, z=None):
        fel = self.alpha * math.expm1(self.beta * max(x, 0.0))
        return fel + self.c * 1000.0 * (fel / 1000.0) ** self.n * xd


class KelvinVoigt(Truth):
    """F = k x + k3 x^3 + d x' (a stiffening spring with a linear dashpot)."""

    def __init__(self, k=2.6e4, k3=4.0e7, d=5.0):
        self.k, self.k3, self.d = k, k3, d

    def force(self, x, xd, z=None):
        return self.k * x + self.k3 * x ** 3 + self.d * xd


class Series(Truth):
    """Ball (k_b x_b^1.5 (1 + c_b x_b')) in series with the strings (k_s x_s + d_s x_s'), massless junction.

    The extra state is the ball's own deformation x_b; x_s = x - x_b and the
    force balance k_b x_b^1.5 (1 + c_b x_b') = k_s x_s + d_s x_s' gives x_b'.
    """

    extra = 1

    def __init__(self, k_b=1.5e6, c_b=0.02, k_s=3.0e4, d_s=2.0):
        self.k_b, self.c_b, self.k_s, self.d_s = k_b, c_b, k_s, d_s

    def _xb_rate(self, x, xd, xb):
        xb = max(xb, 0.0)
        fb = self.k_b * xb ** 1.5
        # fb (1 + c_b xb') = k_s (x - xb) + d_s (xd - xb')  ->  solve for xb'
        return (self.k_s * (x - xb) + self.d_s * xd - fb) / (fb * self.c_b + self.d_s)

    def force(self, x, xd, z=None):
        xb = float(z[0])
        xbd = self._xb_rate(x, xd, xb)
        return self.k_s * (x - xb) + self.d_s * (xd - xbd)

    def extra_rate(self, x, xd, z):
        return np.array([self._xb_rate(x, xd, float(z[0]))])


def clamped(truth: Truth, speed, m=M_BALL):
    """(COR, contact time [s]) of the ball on the clamped bed of ``truth``."""
    def rhs(t, y):
        x, xd, z = y[0], y[1], y[2:]
        F = truth.force(x, xd, z) if x > 0 or t == 0 else 0.0
        return np.concatenate([[xd, -F / m], truth.extra_rate(x, xd, z)])

    def sep(t, y):
        if t <= 0:
            return 1.0
        return min(y[0], truth.force(y[0], y[1], y[2:]))
    sep.terminal, sep.direction = True, -1
    y0 = np.concatenate([[0.0, speed], np.zeros(truth.extra)])
    method, rtol = ("Radau", 1e-8) if truth.extra else ("DOP853", 1e-10)
    sol = solve_ivp(rhs, (0.0, 0.05), y0, method=method, rtol=rtol, atol=1e-13, events=sep, max_step=1e-4)
    te, ye = sol.t_events[0][0], sol.y_events[0][0]
    return -ye[1] / speed, te


def cor_tests(truth: Truth, speeds, m=M_BALL, e_noise=0.0, tc_noise_relative=0.0, seed=0):
    """COR tests (inbound, rebound, contact time) of ``truth`` at ``speeds``, with seeded noise."""
    rng = np.random.default_rng(seed)
    v = np.asarray(speeds, dtype=float)
    res = np.array([clamped(truth, s, m) for s in v])
    e_true, tc_true = res[:, 0], res[:, 1]
    e = e_true + e_noise * rng.standard_normal(v.size)
    tc = tc_true * (1.0 + tc_noise_relative * rng.standard_normal(v.size))
    return {"inbound_speed_m_per_s": v, "rebound_speed_m_per_s": e * v, "contact_time_s": tc,
            "e_true": e_true, "tc_true": tc_true}


def free_racket_rebound(truth: Truth, speed, mass, inertia_y, inertia_x, arm_x, arm_y, freqs_hz, zetas, phis,
                        m=M_BALL):
    """Rebound power e = V_B / v of a ball at ``speed`` on a free racket at rest, and the contact time.

    Rigid body (mass, inertias about the CG; the impact point at (arm_x, arm_y)
    from the CG) plus mass-normalised modes with shapes ``phis`` at the point.
    """
    freqs = 2 * np.pi * np.asarray(freqs_hz, float)
    zetas = np.asarray(zetas, float)
    phis = np.asarray(phis, float)
    k = phis.size
    c = np.concatenate([[1.0, arm_x, arm_y], phis])
    minv = np.concatenate([[1.0 / mass, 1.0 / inertia_y, 1.0 / inertia_x], np.ones(k)])
    d = c.size

    def contact(y):
        r, rd, u, ud, z = y[:d], y[d:2 * d], y[2 * d], y[2 * d + 1], y[2 * d + 2:]
        x, xd = u - c @ r, ud - c @ rd
        return x, xd, z

    def rhs(t, y):
        x, xd, z = contact(y)
        F = truth.force(x, xd, z) if (x > 0 or t == 0) else 0.0
        rd = y[d:2 * d]
        acc = minv * c * F
        acc[3:] -= freqs ** 2 * y[3:d] + 2 * zetas * freqs * rd[3:]
        return np.concatenate([rd, acc, [y[2 * d + 1], -F / m], truth.extra_rate(x, xd, z)])

    def sep(t, y):
        if t <= 0:
            return 1.0
        x, xd, z = contact(y)
        return min(x, truth.force(x, xd, z))
    sep.terminal, sep.direction = True, -1
    y0 = np.zeros(2 * d + 2 + truth.extra)
    y0[2 * d + 1] = speed
    method, rtol = ("Radau", 1e-8) if truth.extra else ("DOP853", 1e-10)
    sol = solve_ivp(rhs, (0.0, 0.05), y0, method=method, rtol=rtol, atol=1e-13, events=sep, max_step=1e-4)
    ye = sol.y_events[0][0]
    return -ye[2 * d + 1] / speed, sol.t_events[0][0]


class LoadUnload(Truth):
    """Loading on alpha (e^{beta x} - 1), unloading on F_max (x / x_max)^n, n such that e^2 of the stored energy
    comes back: a restitution loop whose COR is e whatever the speed and the mass.

    The extra state is x_max (it follows x while the bed is loaded).
    """

    extra = 1

    def __init__(self, alpha=250.0, beta=50.0, e=0.82):
        self.alpha, self.beta, self.e = alpha, beta, e

    def _fel(self, x):
        return self.alpha * math.expm1(self.beta * max(x, 0.0))

    def force(self, x, xd, z=None):
        xm = float(z[0])
        if xd >= 0 or xm <= 0 or x >= xm:
            return self._fel(x)
        energy = self.alpha * (math.expm1(self.beta * xm) - self.beta * xm) / self.beta
        n = self._fel(xm) * xm / (self.e ** 2 * energy) - 1.0
        return self._fel(xm) * (max(x, 0.0) / xm) ** n

    def extra_rate(self, x, xd, z):
        return np.array([xd if (xd > 0 and x >= float(z[0]) - 1e-12) else 0.0])
