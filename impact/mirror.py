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
Pairs.  A measured point off the axis (|y| >= :data:`MIRROR_MATCH_M` / 2; nearer, a
point is within the match distance of its own image and says nothing of the other side)
whose mirror image has another measured point within :data:`MIRROR_MATCH_M` is in a pair:
its shape is compared with the field through the measured points alone at the exact mirror
image (interpolated between measured points there, not extrapolated).  Points on the axis
(|y| <= :data:`impact.shapes.AXIS_BAND_M`) are their own images.

Parity of each mode (column).  Over the pairs (a = phi(p), b = phi(p')) the odd energy
O = sum (a - b)^2 and the even energy E = sum (a + b)^2, and over the points on the axis
A = sum (2 phi)^2 (evidence against oddness only: an odd mode vanishes there, an even one
need not).  The mode is odd if E + A <= PARITY_TOL^2 O, even if O <= PARITY_TOL^2 E (the
part of the other parity at most :data:`PARITY_TOL` of the mode's at the pairs), both
(taken even) if it vanishes at the pairs and on the axis, else of no clear parity.  With
fewer than :data:`MIN_PAIRS` pairs nothing is decided.

Completion.  Only when every mode has a clear parity (a racket whose modes all pass the
test: symmetric to the measurement's accuracy) is each measured point off the axis whose
image has no measured point within :data:`MIRROR_GAP_M` given an image, with the value
+-phi(p) of its parity.  (An image between :data:`MIRROR_MATCH_M` and :data:`MIRROR_GAP_M`
from a measured point is not added: beside a measured value with its own noise it would
only put a kink in the field.)  The field then interpolates through the measured points and
those images; its extrapolation flag counts the images as points used (they are: at the
racket's symmetry, as good as the parity test).  A racket with one mode of no clear parity
(an asymmetric mass, a mode mixing bending and twist, or a mode measured with noise of about
a tenth of its amplitude at the pairs) keeps the measured points alone.

References
----------
D. J. Ewins, *Modal Testing: Theory, Practice and Application*, 2nd ed., Research Studies
Press (2000), ch. 6: symmetric structures, measuring half and inferring the other by symmetry.
"""
from __future__ import annotations

import numpy as np

#: a measured point this close to a point's mirror image makes the pair [m]
MIRROR_MATCH_M = 0.01
#: an image is added only where no measured point lies within this of it [m]
MIRROR_GAP_M = 0.02
#: the part of the other parity a mode may have at the pairs, relative RMS [-]
PARITY_TOL = 0.1
#: pairs of measured points across the axis needed to decide the parities
MIN_PAIRS = 3
#: a parity given with the shapes (a bootstrap replica's, its nominal mode's) is kept only if the shapes do not
#: contradict it: the part of the other parity at most this at the pairs (a replica is noisier than its mode) [-]
CARRIED_TOL = 0.5

FLIP = np.array([1.0, -1.0])


def _nearest_other(points, q, same):
    """Distance from each q to the nearest of ``points``, its own point (``same``: q[i] is points[i]) left out."""
    d2 = ((np.asarray(q)[:, None, :] - np.asarray(points)[None, :, :]) ** 2).sum(-1)
    if same:
        np.fill_diagonal(d2, np.inf)
    return np.sqrt(d2.min(axis=1)) if len(points) > int(same) else np.full(len(q), np.inf)


def pairs(point_xy_m, axis_band_m) -> tuple[np.ndarray, np.ndarray]:
    """(paired, lonely) boolean masks over the points (module doc): off the axis with another measured point
    within :data:`MIRROR_MATCH_M` of the mirror image, and off the axis with none within :data:`MIRROR_GAP_M`.
    Points nearer the axis than MIRROR_MATCH_M / 2 (and any between the two distances) are neither."""
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    off = np.abs(xy[:, 1]) >= max(MIRROR_MATCH_M / 2, axis_band_m)
    near = _nearest_other(xy, xy * FLIP, same=True)
    return off & (near <= MIRROR_MATCH_M), off & (near > MIRROR_GAP_M)


def energies(point_xy_m, mode_shape, plain_field, axis_band_m):
    """(odd, even, on_axis) energies (m,) each of the columns at the pairs and on the axis (module doc), or None
    with fewer than :data:`MIN_PAIRS` pairs; what :func:`parity`, :func:`carried` and :func:`asymmetry` read.

    ``plain_field``: the field through the measured points alone (called at the pairs' images).
    """
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    phi = np.asarray(mode_shape, float).reshape(len(xy), -1)
    paired, _ = pairs(xy, axis_band_m)
    if paired.sum() < 2 * MIN_PAIRS:                     # each pair counts both its points
        return None
    a = phi[paired]
    b = plain_field(xy[paired] * FLIP)
    on_axis = ((2 * phi[np.abs(xy[:, 1]) <= axis_band_m]) ** 2).sum(axis=0)
    return ((a - b) ** 2).sum(axis=0), ((a + b) ** 2).sum(axis=0), on_axis


def asymmetry(e, m: int) -> np.ndarray:
    """Each of the m columns' part of the other parity at the pairs, relative RMS sqrt(min(O, E) / max(O, E))
    [-] from :func:`energies` ``e``: what a mirror image's value may be off by, relative to the measured one
    (:func:`impact.shape_error.field_sigma`).  Zeros without enough pairs (``e`` None)."""
    if e is None:
        return np.zeros(m)
    odd, even, _ = e
    big = np.maximum(odd, even)
    return np.sqrt(np.divide(np.minimum(odd, even), big, out=np.zeros(m), where=big > 0))


def parity(e, m: int, tol=PARITY_TOL) -> np.ndarray:
    """Each of the m columns' parity across the long axis from :func:`energies` ``e``: +1 even, -1 odd, 0 no
    clear one (module doc), (m,) int; ``tol``: the part of the other parity allowed (:data:`PARITY_TOL`)."""
    out = np.zeros(m, int)
    if e is None:
        return out
    odd, even, on_axis = e
    out[even + on_axis <= tol ** 2 * odd] = -1
    out[(odd <= tol ** 2 * even) & (out == 0)] = 1
    out[(odd == 0) & (even == 0) & (on_axis == 0)] = 1   # nil at the pairs and on the axis: either; even
    return out


def carried(parities, e, m: int) -> np.ndarray:
    """The given parities (m,), each kept where the shapes' :func:`energies` ``e`` do not contradict it
    (:data:`CARRIED_TOL`), else 0; all 0 when they are not m values of -1, 0, +1."""
    par = np.asarray(parities).reshape(-1)
    if par.size != m or not np.all(np.isin(par, (-1, 0, 1))):
        return np.zeros(m, int)
    loose = parity(e, m, tol=CARRIED_TOL)
    return np.where(loose == par, par, 0).astype(int)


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
    return xy[src] * FLIP, phi[src] * par[None, :], np.asarray(face_mask, bool)[src], src
