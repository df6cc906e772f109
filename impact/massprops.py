"""Reduced mass of the racket at an impact point, free or hand-held (docs/equations.rst §1).

The frame is a rigid body for the reduced mass (the flexible modes enter later,
through the vibration energy E1).  An impact at (x, y) on a free rigid body of
mass M, centre of gravity x_G on the long axis, moment of inertia I_GY about the
cross axis through the CG and I_GX about the long axis has the reduced
(effective) mass

    1 / M_r = 1 / M + (x - x_G)^2 / I_GY + y^2 / I_GX.

References
----------
Y. Kawazoe, "Computer aided performance prediction and estimation system for a
tennis racket in terms of power and stability" (the seed), section "Prediction
of impacts": "the reduced mass M_r of a racket-arm system at the hitting
location"; Table 1 gives M_r at the centre (179 / 152 / 206 g).
Y. Kawazoe, "Experimental identification of a hand-held tennis racket and
prediction of rebound ball velocity in an impact", Theoretical and Applied
Mechanics 46 (1997): the hand adds an equivalent mass of about 1 kg at the grip.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modalid.data import RigidBody as RacketInertia
from modalid.errors import InputError
from modalid.physics.contact import reduced_mass  # noqa: F401  (re-exported: Kawazoe's reduced mass)


def hand_held_rigid_body(mass_kg, cg_from_butt_m, inertia_cg_kg_m2, hand_mass_kg, grip_axis_m):
    """Mass, CG and I_GY of racket + a point hand mass at the grip axis.

    Parameters
    ----------
    mass_kg, cg_from_butt_m, inertia_cg_kg_m2 : float or array_like
        The racket's M [kg], x_G [m], I_GY [kg m^2].
    hand_mass_kg : float or array_like
        Equivalent hand mass M_H [kg] (Kawazoe: about 1.0 kg).
    grip_axis_m : float or array_like
        Where the hand mass sits on the long axis, x_grip [m].

    Returns
    -------
    (mass_kg, cg_from_butt_m, inertia_cg_kg_m2) : tuple of ndarray
        M' = M + M_H; x_G' = (M x_G + M_H x_grip) / M'; I_GY' by the parallel-axis
        rule, I_GY' = I_GY + M (x_G - x_G')^2 + M_H (x_grip - x_G')^2.

    Notes
    -----
    docs/equations.rst §1, hand-held option.  The hand is a point mass on the long axis, so
    I_GX is unchanged (and the twist of docs/equations.rst §11 assumes no friction at the
    grip anyway).

    References
    ----------
    Kawazoe (1997), hand-held racket: equivalent hand mass about 1.0 kg at the grip.
    """
    M = np.asarray(mass_kg, dtype=float)
    xg = np.asarray(cg_from_butt_m, dtype=float)
    mh = np.asarray(hand_mass_kg, dtype=float)
    xh = np.asarray(grip_axis_m, dtype=float)
    m_new = M + mh
    xg_new = (M * xg + mh * xh) / m_new
    i_new = inertia_cg_kg_m2 + M * (xg - xg_new) ** 2 + mh * (xh - xg_new) ** 2
    return m_new, xg_new, i_new


@dataclass(frozen=True)
class RigidBody(RacketInertia):
    """The rigid body that meets the ball: racket, or racket + hand.

    The inertia of :class:`modalid.data.RigidBody` (validated there) plus the grip.

    Attributes
    ----------
    mass_kg : float                 M [kg]
    cg_from_butt_m : float          x_G [m]
    inertia_cg_kg_m2 : float        I_GY [kg m^2]
    inertia_long_axis_kg_m2 : float I_GX [kg m^2]
    grip : str                      "free" or "hand"
    """

    grip: str = "free"

    def reduced_mass(self, x_m, y_m):
        """M_r [kg] at (x, y) [m] (see :func:`reduced_mass`)."""
        return reduced_mass(x_m, y_m, self.mass_kg, self.cg_from_butt_m, self.inertia_cg_kg_m2,
                            self.inertia_long_axis_kg_m2)


def rigid_body(props, grip: str = "free", hand_mass_kg: float = 1.0) -> RigidBody:
    """The :class:`RigidBody` of a racket's :class:`modalid.data.Properties`.

    Parameters
    ----------
    props : modalid.data.Properties
    grip : "free" or "hand"
        ``"hand"`` adds ``hand_mass_kg`` at ``props.grip_axis_from_butt_m``.
    hand_mass_kg : float
        M_H [kg], used with ``grip="hand"``.
    """
    if grip == "free":
        return RigidBody(props.mass_kg, props.cg_from_butt_m, props.inertia_cg_kg_m2,
                         props.inertia_long_axis_kg_m2, "free")
    if grip == "hand":
        if not hand_mass_kg > 0:
            raise InputError(f"must be > 0, got {hand_mass_kg!r}", place="hand_mass_kg")
        m, xg, i = hand_held_rigid_body(props.mass_kg, props.cg_from_butt_m, props.inertia_cg_kg_m2,
                                        hand_mass_kg, props.grip_axis_from_butt_m)
        return RigidBody(float(m), float(xg), float(i), props.inertia_long_axis_kg_m2, "hand")
    raise InputError(f"must be 'free' or 'hand', got {grip!r}", place="grip")


def reduced_mass_of(props, x_m, y_m, grip: str = "free", hand_mass_kg: float = 1.0):
    """M_r [kg] of a racket (``Properties``) at (x, y) [m], free or hand-held."""
    return rigid_body(props, grip, hand_mass_kg).reduced_mass(x_m, y_m)
