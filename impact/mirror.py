"""The racket's symmetry about its long axis: mirror images of the measured points.

A racket is symmetric about its long axis (y = 0: the frame, the string bed, the
throat and the handle), so each of its out-of-plane modes is either EVEN across
that axis (bending: phi(x, -y) = phi(x, y)) or ODD (twist: phi(x, -y) = -phi(x, y)).
A lab often measures the frame on one side only (a 10 o'clock point and no 2
o'clock one, as the sample campaigns do): the shape field (:mod:`impact.shapes`)
would then extrapolate tens of millimetres to lead tape at 2 o'clock, where the
measured point's mirror image already tells the shape, within the racket's
asymmetry.  This module checks the symmetry on the modes themselves and adds the
mirror images the layout lacks.

Method
------
Pairs.  A measured point off the axis whose mirror image has a measured point
within :data:`MIRROR_MATCH_M` is a pair: its shape is compared with the field
through the measured points alone at the exact mirror image (interpolated between
measured points there, not extrapolated).  Points on the axis (|y| <=
:data:`impact.shapes.AXIS_BAND_M`) are their own images.

Parity of each mode (column).  Over the pairs (a = phi(p), b = phi(p'))
the odd energy O = sum (a - b)^2 and the even energy E = sum (a + b)^2; the mode is
odd if E <= PARITY_TOL^2 O, even if O <= PARITY_TOL^2 E (the part of the other
parity is at most :data:`PARITY_TOL` of the mode's at the pairs), else of no clear
parity.  With fewer than :data:`MIN_PAIRS` pairs off the axis nothing is decided.

Completion.  Only when every mode has a clear parity (a racket whose modes all
pass the test: symmetric to the measurement's accuracy) is each measured point
off the axis whose image has no measured point within :data:`MIRROR_MATCH_M`
given an image, with the value +-phi(p) of its parity.  The field then
interpolates through the measured points and those images; its extrapolation flag
counts the images as points used (they are: at the racket's symmetry, as good as
the parity test).  A racket with one mode of no clear parity (an asymmetric mass,
a mode mixing bending and twist) keeps the measured points alone.

References
----------
D. J. Ewins, *Modal Testing: Theory, Practice and Application*, 2nd ed., Research Studies
Press (2000), ch. 6: symmetric structures, measuring half and inferring the other by symmetry.
"""
from __future__ import annotations

import numpy as np

#: a measured point this close to a point's mirror image makes the pair (and the image need not be added) [m]
MIRROR_MATCH_M = 0.01
#: the part of the other parity a mode may have at the pairs, relative RMS [-]
PARITY_TOL = 0.1
#: pairs off the axis needed to decide the parities
MIN_PAIRS = 3


def _nearest(points, q):
    d2 = ((np.asarray(q)[:, None, :] - np.asarray(points)[None, :, :]) ** 2).sum(-1)
    return np.sqrt(d2.min(axis=1)) if len(points) else np.full(len(q), np.inf)


def pairs(point_xy_m, axis_band_m) -> tuple[np.ndarray, np.ndarray]:
    """(paired, lonely) boolean masks over the points: off the axis with a measured point within
    :data:`MIRROR_MATCH_M` of the mirror image, and off the axis without one."""
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    off = np.abs(xy[:, 1]) > axis_band_m
    near = _nearest(xy, xy * np.array([1.0, -1.0])) <= MIRROR_MATCH_M
    return off & near, off & ~near


def parity(point_xy_m, mode_shape, plain_field, axis_band_m) -> np.ndarray:
    """Each column's parity across the long axis: +1 even, -1 odd, 0 no clear one (module doc), (m,) int.

    ``plain_field``: the field through the measured points alone (called at the pairs' images).
    """
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    phi = np.asarray(mode_shape, float).reshape(len(xy), -1)
    paired, _ = pairs(xy, axis_band_m)
    out = np.zeros(phi.shape[1], int)
    if paired.sum() < MIN_PAIRS:
        return out
    a = phi[paired]
    b = plain_field(xy[paired] * np.array([1.0, -1.0]))
    on = np.abs(xy[:, 1]) <= axis_band_m                        # their own images
    a = np.vstack([a, phi[on]])
    b = np.vstack([b, phi[on]])
    odd, even = ((a - b) ** 2).sum(axis=0), ((a + b) ** 2).sum(axis=0)
    out[even <= PARITY_TOL ** 2 * odd] = -1
    out[(odd <= PARITY_TOL ** 2 * even) & (out == 0)] = 1
    out[(odd == 0) & (even == 0)] = 0
    return out


def images(point_xy_m, mode_shape, face_mask, parities, axis_band_m):
    """The mirror images to add: (xy (k, 2) [m], shapes (k, m), face mask (k,), source indices (k,)).

    None when a column has no clear parity (the layout is left as measured) or nothing lacks an image.
    """
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    par = np.asarray(parities, int)
    if par.size == 0 or np.any(par == 0):
        return None
    _, lonely = pairs(xy, axis_band_m)
    src = np.flatnonzero(lonely)
    if not src.size:
        return None
    phi = np.asarray(mode_shape, float).reshape(len(xy), -1)
    return (xy[src] * np.array([1.0, -1.0]), phi[src] * par[None, :],
            np.asarray(face_mask, bool)[src], src)
