"""The error of the mode shapes interpolated between the measured points, estimated from the points.

The predictions interpolate each mode shape over the face with a thin-plate
spline through the measured face points (:class:`impact.shapes.FaceShapes`).
Between the points the spline misses the true shape; a bootstrap of the hits
cannot show that (every replica is interpolated the same way), yet on rackets
with 20 face points it is about as large as the sampling scatter of e
(docs/uncertainty.rst).  This module estimates it from the measured points
themselves, so that the intervals of ``--confidence`` carry it.  Where the one
shape field (:mod:`impact.shapes`) hands over from the face spline to the frame
points, :func:`field_sigma` blends in the same estimate of the whole field.

Notes
-----
Leave-one-out: for every face point i the spline through the other points
misses phi_k(x_i) by r_ik.  x_i lies d_i from its nearest other point, and the
error of a spline interpolant grows with that distance (the fill distance;
Wendland 2005, ch. 11), so with p = :data:`GROWTH_EXPONENT`

    c_k^2 = mean_i r_ik^2 / (d_i / h)^(2 p),   h = median_i d_i,

and at a point x whose nearest measured face point is d(x) away

    sigma_k(x) = c_k min((d(x) / h)^p, SIGMA_GROWTH_CAP),

zero at the measured points.  For smooth shapes inside the points the error
grows like d^2; p = 1 is chosen because it also holds where the spline
extrapolates towards the rim and for shapes the leave-one-out sees little of.
Calibrated on the sample truths (16 face points, 1 cm grid): the RMS of the true
error over sigma's is 0.65-0.71 for the bending modes and 0.93-1.42 for the
torsion modes (p = 2: 0.93-1.10 and 1.66-2.27); on eight rackets not in
sample_data the 95 % intervals of e then hold the true e at 88-95 % of the face
grid, median width 0.025-0.030 (docs/uncertainty.rst).  Each replica r adds sigma_k(x) z_rk(x), z a
standard normal drawn with a fixed seed (the intervals are repeatable), to the
interpolated shape.  Only the approximate method's vectorised replicas carry
it (:func:`impact.analysis.uncertainty.predict_replicas`).

References
----------
H. Wendland, *Scattered Data Approximation*, Cambridge University Press, 2005
(error estimates of radial-basis-function interpolation in the fill distance).
"""
from __future__ import annotations

import numpy as np
from impact.shapes import FaceShapes, ShapeField, nearest_distance

#: at most this many leave-one-out refits (evenly spread over the points when there are more)
MAX_LOO_POINTS = 80
#: the growth of sigma beyond the typical spacing h is capped at this factor (extrapolation at the rim)
SIGMA_GROWTH_CAP = 4.0
#: seed of the standard normal draws added to the replicas' shapes
SEED = 0
#: query points x face points of the weights held at a time by :func:`perturbations`
PERTURBATION_CHUNK = 2_000_000
#: the error's growth with the distance to the nearest measured point, (d / h)^GROWTH_EXPONENT
GROWTH_EXPONENT = 1.0


def spacing(point_xy_m) -> float:
    """h [m]: the median distance from a measured point to its nearest neighbour."""
    from scipy.spatial import cKDTree
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    return float(np.median(cKDTree(xy).query(xy, k=2)[0][:, 1]))


def leave_one_out(point_xy_m, mode_shape, partner=None) -> tuple[np.ndarray, np.ndarray]:
    """(r (n_used, m), d (n_used,)): leave-one-out misses [1/sqrt(kg)] and nearest-point distances [m].

    ``partner`` (n,) int: a point's mirror-image partner (-1: none), left out with it (:func:`field_sigma`).
    """
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    phi = np.asarray(mode_shape, float).reshape(xy.shape[0], -1)
    n = xy.shape[0]
    partner = np.full(n, -1) if partner is None else np.asarray(partner, int)
    dist = np.sqrt(((xy[:, None, :] - xy[None, :, :]) ** 2).sum(-1))
    np.fill_diagonal(dist, np.inf)
    has = np.flatnonzero(partner >= 0)
    dist[has, partner[has]] = np.inf                   # the nearest of the points kept
    idx = np.arange(n) if n <= MAX_LOO_POINTS else np.unique(np.linspace(0, n - 1, MAX_LOO_POINTS).round().astype(int))
    r = np.empty((idx.size, phi.shape[1]))
    for j, i in enumerate(idx):
        keep = np.arange(n) != i
        if partner[i] >= 0:
            keep[partner[i]] = False
        r[j] = phi[i] - FaceShapes(xy[keep], phi[keep])(xy[i:i + 1])[0]
    return r, dist[idx].min(axis=1)


def interpolation_sigma(point_xy_m, mode_shape, query_xy_m, partner=None) -> np.ndarray:
    """sigma (n_query, m) [1/sqrt(kg)]: the estimated error of the interpolated shapes at the query points.

    Parameters
    ----------
    point_xy_m : array_like (n_face, 2)   measured face points [m]
    mode_shape : array_like (n_face, m)   the shapes there [1/sqrt(kg)]
    query_xy_m : array_like (n, 2)        where the shapes are interpolated [m]
    partner : array_like of int (n_face,), optional
        Each point's mirror-image partner among them (-1: none), left out with it.

    Returns
    -------
    ndarray (n, m)
        Zero at the measured points; zeros throughout with fewer than 4 face points
        (nothing to leave out of a plane through three).
    """
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    q = np.asarray(query_xy_m, float).reshape(-1, 2)
    m = np.asarray(mode_shape).reshape(xy.shape[0], -1).shape[1]
    if xy.shape[0] < 4 or q.shape[0] == 0:
        return np.zeros((q.shape[0], m))
    r, d = leave_one_out(xy, mode_shape, partner)
    h = spacing(xy)
    c = np.sqrt(np.mean(r ** 2 / (d[:, None] / h) ** (2 * GROWTH_EXPONENT), axis=0))          # (m,)
    from scipy.spatial import cKDTree
    dq = cKDTree(xy).query(q)[0]                                             # nearest measured point [m]
    growth = np.minimum((dq / h) ** GROWTH_EXPONENT, SIGMA_GROWTH_CAP)
    return growth[:, None] * c[None, :]


def perturbations(sigma, n_replicas: int, query_xy_m=None, point_xy_m=None) -> np.ndarray:
    """(R, n, m) draws sigma(x) z_r(x), z a standard normal field drawn with the fixed :data:`SEED`.

    With the query and measured points given, z_r is smooth over the face on the
    scale of the points' spacing h: z_r(x) = sum_j w_j(x) xi_rj, xi_rj standard
    normal at the measured points j, w_j(x) Gaussian weights exp(-|x - x_j|^2 / 2 h^2)
    normalised so that sum_j w_j^2 = 1 (unit variance at every x).  Neighbouring impact
    points then err together, as an interpolant does, and quantities of the whole map
    (a sweet area, the face's maximum) are not widened by point-to-point noise.
    Without them z is independent from point to point.
    """
    sigma = np.asarray(sigma, float)
    rng = np.random.default_rng(SEED)
    if query_xy_m is None or point_xy_m is None:
        return sigma[None] * rng.standard_normal((int(n_replicas),) + sigma.shape)
    q = np.asarray(query_xy_m, float).reshape(-1, 2)
    p = np.asarray(point_xy_m, float).reshape(-1, 2)
    h = spacing(p)
    xi = rng.standard_normal((int(n_replicas), p.shape[0], sigma.shape[1]))
    out = np.empty((int(n_replicas),) + sigma.shape)
    step = max(1, PERTURBATION_CHUNK // max(1, p.shape[0]))
    for a in range(0, q.shape[0], step):          # (chunk, n_face) weights at a time: memory bounded
        d2 = ((q[a:a + step, None, :] - p[None, :, :]) ** 2).sum(-1)
        # shifted by each row's nearest point before exp (far from the points the weights would underflow to 0;
        # the normalisation below takes the shift out)
        w = np.exp(-(d2 - d2.min(axis=1, keepdims=True)) / (2.0 * h * h))
        w /= np.sqrt((w ** 2).sum(axis=1, keepdims=True))
        out[:, a:a + step] = sigma[None, a:a + step] * np.einsum("qf,rfm->rqm", w, xi)
    return out


def field_sigma(point_xy_m, mode_shape, face_mask, query_xy_m) -> np.ndarray:
    """sigma (n_query, m) [1/sqrt(kg)]: the estimated error of the one shape field (:mod:`impact.shapes`).

    The field's own blend of the two estimates: inside the face points' hull (w = 0) the
    face estimate of :func:`interpolation_sigma` (the face spline there, its leave-one-out
    over the face points); outside it, w -> 1, the same leave-one-out estimate of the whole
    field over ALL its points, face and frame (each point left out of the field in turn),
    growing with the distance to the nearest point of all of them.  The misses are calibrated
    apart for the head (face and rim points) and for the shaft and handle line (its points),
    blended as the field blends them along the axis (:meth:`impact.shapes.ShapeField.line_weight`: off the
    axis beside the throat the head's, whose field carries the twist there).  The points are
    those the field uses (measured, and any mirror images: :mod:`impact.mirror`), a point left out
    with its image; the refits are of the field without its twist trend, whose misses at the points
    are nearly nil for a torsion mode and would not show the error between them (docs/shapes.rst).  Near
    an image its own error is added: the racket's asymmetry at the pairs times the image's value.

    Parameters
    ----------
    point_xy_m : array_like (n_points, 2)   measured points, face and frame [m]
    mode_shape : array_like (n_points, m)   the shapes there [1/sqrt(kg)]
    face_mask : array_like of bool (n_points,)
    query_xy_m : array_like (n, 2)          where the shapes are interpolated [m]

    Returns
    -------
    ndarray (n, m)
        Zero at the measured points.
    """
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    phi = np.asarray(mode_shape, float).reshape(xy.shape[0], -1)
    face = np.asarray(face_mask, bool).reshape(-1)
    q = np.asarray(query_xy_m, float).reshape(-1, 2)
    field = ShapeField(xy, phi, face)
    # the points the field uses: the measured ones and any mirror images of them (impact.mirror)
    xy, phi, face, partner = field.point_xy_m, field.used_shape, field.used_face_mask, _partners(field)
    inner = field.inner_mask
    at = np.full(len(xy), -1)
    at[inner] = np.arange(int(inner.sum()))               # index among the inner points
    sig = interpolation_sigma(xy[inner], phi[inner], q, np.where(partner[inner] >= 0, at[partner[inner]], -1))
    w = field.weight(q)
    h = spacing(xy)
    if not np.any(w > 0) or xy.shape[0] < 4:
        return _with_image_floor(sig, field, q, h)
    idx, r, d = _field_leave_one_out(xy, phi, face, partner)
    ratio = r ** 2 / (d[:, None] / h) ** (2 * GROWTH_EXPONENT)
    shaft = field.shaft_mask[idx]

    def calibrated(rows):
        return np.sqrt(np.mean(ratio[rows] if rows.any() else ratio, axis=0))
    c_head, c_axis = calibrated(~shaft), calibrated(shaft)               # (m,) each: head, shaft and handle
    v = field.line_weight(q)[:, None]
    c = (1.0 - v) * c_head[None, :] + v * c_axis[None, :]
    dq = field.nearest_m(q)
    outer = np.minimum((dq / h) ** GROWTH_EXPONENT, SIGMA_GROWTH_CAP)[:, None] * c
    out = (1.0 - w)[:, None] * sig + w[:, None] * outer
    return _with_image_floor(out, field, q, h)


def _with_image_floor(sigma, field, q, h):
    """sigma with, near a mirror image, the image's own error added in quadrature: the racket's asymmetry at the
    pairs times the image's value (:func:`impact.mirror.asymmetry`), fading to nothing one spacing h away and
    at the measured points (weight d_m / (d_m + d_i), d_m and d_i the distances to the nearest measured point
    and image)."""
    img = np.flatnonzero(field.mirrored_mask)
    if not img.size or not np.any(field.asymmetry):
        return sigma
    d2 = ((q[:, None, :] - field.point_xy_m[img][None, :, :]) ** 2).sum(-1)
    j = np.argmin(d2, axis=1)
    d_i = np.sqrt(d2[np.arange(len(q)), j])
    d_m = nearest_distance(field.point_xy_m[~field.mirrored_mask], q)
    with np.errstate(invalid="ignore"):
        near = np.where(d_m + d_i > 0, d_m / (d_m + d_i), 0.0)
    fade = np.clip(1.0 - d_i / h, 0.0, 1.0) * near
    floor = fade[:, None] * field.asymmetry[None, :] * np.abs(field.used_shape[img][j])
    return np.sqrt(sigma ** 2 + floor ** 2)


def _partners(field) -> np.ndarray:
    """For each point the field uses, the index of its mirror-image partner (the measured source of an
    image, the image of a source), -1 for none: the two are left out together."""
    src = field.mirror_source
    out = np.full(src.size, -1)
    img = np.flatnonzero(src >= 0)
    out[img] = src[img]
    out[src[img]] = img
    return out


def _field_leave_one_out(xy, phi, face, partner=None):
    """(indices (n_used,), leave-one-out misses (n_used, m) of the whole field, nearest-point distances
    (n_used,) [m]).  A point is left out with its mirror-image partner (``partner``, -1: none), which
    would otherwise give it back by symmetry; the refits add no images of their own."""
    n = xy.shape[0]
    partner = np.full(n, -1) if partner is None else np.asarray(partner, int)
    dist = np.sqrt(((xy[:, None, :] - xy[None, :, :]) ** 2).sum(-1))
    np.fill_diagonal(dist, np.inf)
    has = np.flatnonzero(partner >= 0)
    dist[has, partner[has]] = np.inf                   # the nearest of the points kept
    idx = np.arange(n) if n <= MAX_LOO_POINTS else np.unique(np.linspace(0, n - 1, MAX_LOO_POINTS).round().astype(int))
    keep_any = []
    r = []
    for i in idx:
        keep = np.arange(n) != i
        if partner[i] >= 0:
            keep[partner[i]] = False
        if not face[keep].any():
            continue
        r.append(phi[i] - ShapeField(xy[keep], phi[keep], face[keep], mirror=False, twist_trend=False)(xy[i:i + 1])[0])
        keep_any.append(i)
    used = np.array(keep_any, int)
    return used, np.array(r).reshape(len(used), phi.shape[1]), dist[used].min(axis=1)
