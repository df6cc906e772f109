"""The residual flexibility of a modal model at added masses: the modes above the identified ones.

A modal model holds the N identified modes of a racket; the modes above the highest one are
left out, and with them their flexibility at the points where masses are added,

.. math::

    R(x, x') = \\sum_{r > N} \\frac{\\phi_r(x) \\phi_r(x')}{\\omega_r^2}  \\quad [m/N].

A structural modification on the N modes alone is their Rayleigh-Ritz approximation: too
stiff, every new frequency too high.  Lead tape at 3 and 9 o'clock adds a point inertia
m y^2 to a twisting frame, and the torsion modes of a racket (a rod: frequencies growing as
n) converge slowly to the twist at a point -- the left-out ones hold a fifth of it with
modes to 2 kHz, and 15 g of tape come out 1.3-1.6 % too high (docs/whatif.rst).
:func:`impact.whatif.sdm.modify` adds R at the masses to the modification as static
pseudo-coordinates [MacNeal1971]_; this module estimates R from the identified modes.

Method
------
The identified modes are sorted into the two families of an out-of-plane racket mode
(:func:`twist_family`): TWIST (the shape odd across the long axis, w = y theta(x), a rod's
modes) and BEND (even, w = v(x), a beam's).  Each family is continued above its highest
identified mode by the asymptotic law of its kind, counting the identified modes of the
family as its first N_f:

* twist (a free rod): omega_n = n Delta, Delta = omega_{N_f} / N_f;
  tail T = sum_{n > N_f} 1 / omega_n^2 = psi_1(N_f + 1) / Delta^2;
* bend (a free Euler-Bernoulli beam, beta_n L ~ (n + 1/2) pi): omega_n = c (n + 1/2)^2,
  c = omega_{N_f} / (N_f + 1/2)^2; tail T = psi_3(N_f + 3/2) / (6 c^2);

(psi_k the polygamma functions).  The left-out modes of a family are taken with the identified
ones' shapes, each identified mode standing for 1 / N_f of the family's tail:

.. math::

    R(x, x') \\approx \\sum_f \\frac{T_f}{N_f} \\sum_{k \\in f} \\phi_k(x) \\phi_k(x'),

symmetric positive semi-definite, with the sign structure of each family (tape at 3 and 9
o'clock: the twist residuals of the two pieces cancel in their sum, the bending ones add).
Against the finite-element racket truths of the tests it is within a factor of about 0.6-1.9
of the true residual at the rim with modes to 1.5-2 kHz (docs/whatif.rst), so the frequency
change it brings is uncertain by as much: :func:`impact.whatif.sdm.modify` reports, as the
truncation error of each new frequency, the change when R is halved or doubled.

References
----------
R. H. MacNeal, "A hybrid method of component mode synthesis", Computers & Structures 1 (1971)
581-601: residual flexibility of the left-out modes as static pseudo-coordinates.
L. Meirovitch, *Fundamentals of Vibrations*, McGraw-Hill (2001), ch. 8: the free-free rod
(omega_n = n pi c / L) and the free-free beam (beta_n L = 4.730, 7.853, ... ~ (n + 1/2) pi).
"""
from __future__ import annotations

import numpy as np
from scipy import special

#: model points within this of the long axis (|y|) say nothing about twist [m]
AXIS_M = 0.005


def twist_family(field, point_xy_m) -> np.ndarray:
    """True for each mode whose shape is mostly odd across the long axis (a twist), (n_modes,) bool.

    The field (:class:`impact.shapes.ShapeField`) at the model points off the axis, phi(x, y), and
    at their mirror images, phi(x, -y): odd part phi(x, y) - phi(x, -y), even part the sum; a mode
    is a twist when the odd part's energy is the larger.  Without points off the axis no mode is.
    """
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    off = xy[np.abs(xy[:, 1]) > AXIS_M]
    if not len(off):
        return np.zeros(field(xy[:1]).shape[1], bool)
    a, b = field(off), field(off * np.array([1.0, -1.0]))
    return ((a - b) ** 2).sum(axis=0) > ((a + b) ** 2).sum(axis=0)


def family_tail(omega, twist) -> np.ndarray:
    """Each mode's share of its family's left-out flexibility, T_f / N_f [s^2] (module doc), (n_modes,)."""
    w = np.asarray(omega, float)
    twist = np.asarray(twist, bool)
    share = np.zeros(w.size)
    for fam in (True, False):
        sel = twist == fam
        n = int(sel.sum())
        if n == 0:
            continue
        top = float(w[sel].max())
        if fam:
            delta = top / n
            tail = special.polygamma(1, n + 1) / delta ** 2
        else:
            c = top / (n + 0.5) ** 2
            tail = special.polygamma(3, n + 1.5) / (6 * c ** 2)
        share[sel] = float(tail) / n
    return share


def residual_flexibility(field, point_xy_m, omega, mass_xy_m):
    """Estimated residual flexibility at the masses and between the model points and the masses.

    Parameters
    ----------
    field : impact.shapes.ShapeField
        The modal model's shape field (mass-normalised shapes [1/sqrt(kg)]).
    point_xy_m : (n_points, 2)   the model points [m]
    omega : (N,)                 the identified angular frequencies [rad/s]
    mass_xy_m : (n_masses, 2)    the masses' points [m]

    Returns
    -------
    r_masses : (n_masses, n_masses)   R between the masses [m/N]
    r_points : (n_points, n_masses)   R from the masses to the model points [m/N]
    """
    share = family_tail(omega, twist_family(field, point_xy_m))
    phi_m = field(np.asarray(mass_xy_m, float).reshape(-1, 2))
    phi_p = field(np.asarray(point_xy_m, float).reshape(-1, 2))
    return (phi_m * share) @ phi_m.T, (phi_p * share) @ phi_m.T
