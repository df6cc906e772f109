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
modes) and BEND (even, w = v(x), a beam's).

Twist: a free rod fitted to the identified twist modes and to I_GX (:mod:`impact.twist`),
when it reproduces them (:attr:`impact.twist.RodFit.ok`); its own modes above the fitted
ones are the left-out ones, so that

.. math::

    R_{twist}(x, x') = y\\, y' \\sum_{r > N_t} \\frac{\\theta_r(x) \\theta_r(x')}{\\omega_r^2}, \\qquad
    R_{2, twist}(x, x') = y\\, y' \\sum_{r > N_t} \\frac{\\theta_r(x) \\theta_r(x')}{\\omega_r^4},

the second the racket's own mass moving in the static deflection of the left-out modes (their
residual mass, the second-order term of the static correction).  On the FE racket truths of the
tests it is within 0.88-1.25 of the truth's twist tail at the head's centre with modes to 1-2 kHz
(:data:`ROD_FACTOR`, with room for an error of the measured I_GX).

Otherwise, and for the bend family, each family is continued above its highest identified mode by
the asymptotic law of its kind, counting the identified modes of the family as its first N_f:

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
of the true residual (docs/whatif.rst, :data:`LAW_FACTOR`).  The law's second-order term is not
added: measured, it took the throat and the handle further below the truth (the law's bending
tail is up to twice the true one there) and gained nothing at the rim.

:func:`impact.whatif.sdm.modify` reports, as the truncation error of each new frequency, the
larger change when each family's tail is divided or multiplied by its factor.

References
----------
R. H. MacNeal, "A hybrid method of component mode synthesis", Computers & Structures 1 (1971)
581-601: residual flexibility of the left-out modes as static pseudo-coordinates.
S. Rubin, "Improved component-mode representation for structural dynamic analysis", AIAA J. 13
(1975) 995-1006: the residual inertia of the left-out modes (the second-order term).
L. Meirovitch, *Fundamentals of Vibrations*, McGraw-Hill (2001), ch. 8: the free-free rod
(omega_n = n pi c / L) and the free-free beam (beta_n L = 4.730, 7.853, ... ~ (n + 1/2) pi).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from impact.twist import RodFit, twist_family, twist_rod  # noqa: F401  (twist_family, twist_rod: re-exported)

#: the law's tail is taken good within this factor either way (0.6-1.9 of the FE truths', module doc)
LAW_FACTOR = 2.0
#: the fitted rod's within this: 0.88-1.25 of the FE truths' at the head's centre with exact data
#: (:mod:`impact.twist`), and the tail goes about as I_GX^-1.4 (the polar inertia and the mass-normalised
#: shapes both set the scale of j), so a few per cent of error in a measured I_GX moves it 5-15 % more
ROD_FACTOR = 1.5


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


@dataclass(frozen=True)
class Tail:
    """One family's left-out modes at the masses (m of them) and the model points (n of them).

    Attributes
    ----------
    masses_m_per_n : (m, m)            residual flexibility R between the masses [m/N]
    points_m_per_n : (n, m)            R from the masses to the model points [m/N]
    second_order_m_s2_per_n : (m, m)   its second-order term, sum over the left-out modes of phi phi^T / omega^4
                                       (the residual inertia) [m s^2/N]
    factor : float           the estimate is taken good within this factor either way [-]
    source : str             "rod" (:mod:`impact.twist`), "law" (module doc) or "none"
    """

    masses_m_per_n: np.ndarray
    points_m_per_n: np.ndarray
    second_order_m_s2_per_n: np.ndarray
    factor: float
    source: str


@dataclass(frozen=True)
class Residual:
    """The estimated residual of the left-out modes at the masses: the twist and the bend families' tails.

    Attributes
    ----------
    twist, bend : Tail
    rod : impact.twist.RodFit or None   the rod fitted to the twist modes, used or not (its ``ok``)
    """

    twist: Tail
    bend: Tail
    rod: RodFit | None = None

    def scaled(self, k=0):
        """(masses, points, second_order): the two tails summed, each times its factor ** k (k = -1, 0, 1).

        The second-order term is scaled with the first: the tail's amplitude is what is uncertain, not the
        left-out modes' frequencies (scaling it by factor ** 2k instead, a frequency error, gives truncation
        estimates 3-20 % larger on the tests' rackets; both cover the true error there)."""
        parts = [(t.factor ** k, t) for t in (self.twist, self.bend)]
        names = ("masses_m_per_n", "points_m_per_n", "second_order_m_s2_per_n")
        return tuple(sum(f * getattr(t, name) for f, t in parts) for name in names)


def residual_flexibility(field, point_xy_m, omega, mass_xy_m, *, twist=None, rod=None) -> Residual:
    """Estimated residual of the left-out modes at the masses and between the model points and the masses.

    Parameters
    ----------
    field : impact.shapes.ShapeField
        The modal model's shape field (mass-normalised shapes [1/sqrt(kg)]).
    point_xy_m : (n_points, 2)   the model points [m]
    omega : (N,)                 the identified angular frequencies [rad/s]
    mass_xy_m : (n_masses, 2)    the masses' points [m]
    twist : (N,) bool, optional  the twist family (default :func:`twist_family`)
    rod : impact.twist.RodFit, optional
        The rod fitted to the twist modes (:func:`twist_rod`): when it fits (``rod.ok``), the twist
        family's tail is its modes above the fitted ones, within :data:`ROD_FACTOR`; otherwise the
        law's, within :data:`LAW_FACTOR`.

    Returns
    -------
    Residual
    """
    mxy, pxy = np.asarray(mass_xy_m, float).reshape(-1, 2), np.asarray(point_xy_m, float).reshape(-1, 2)
    tw = twist_family(field, pxy) if twist is None else np.asarray(twist, bool)
    share = family_tail(omega, tw)
    phi_m, phi_p = field(mxy), field(pxy)

    def law(sel, source):                        # no second-order term (module doc)
        s = np.where(sel, share, 0.0)
        return Tail((phi_m * s) @ phi_m.T, (phi_p * s) @ phi_m.T, np.zeros((len(mxy), len(mxy))),
                    LAW_FACTOR, source if sel.any() else "none")

    if rod is not None and rod.ok:
        twist_tail = Tail(rod.tail(mxy, mxy), rod.tail(pxy, mxy), rod.tail(mxy, mxy, order=2), ROD_FACTOR, "rod")
    else:
        twist_tail = law(tw, "law")
    return Residual(twist_tail, law(~tw, "law"), rod)


def estimate(field, modal, props, mass_xy_m) -> Residual:
    """The estimated residual of a modal model's left-out modes at the masses (n_masses, 2) [m]: its modes sorted
    into the families (:func:`twist_family`), the rod fitted to the twist ones (:func:`twist_rod`) and the
    tails (:func:`residual_flexibility`).  ``field``: the model's :class:`impact.shapes.ShapeField`."""
    twist = twist_family(field, modal.point_xy_m)
    omega = 2 * np.pi * np.asarray(modal.natural_frequency_hz, float)
    return residual_flexibility(field, modal.point_xy_m, omega, mass_xy_m, twist=twist,
                                rod=twist_rod(modal, props, twist))
