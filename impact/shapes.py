"""One field of the mode shapes over the whole racket, through every measured point.

A modal model knows the shapes at its measured points only: FACE points on the
strings and FRAME points on the rim, the throat, the shaft and the handle.  The
predictions need them at any impact point of the face, the what-if at any point
of the racket where a mass is added.  :class:`ShapeField` gives one smooth field
that is exact at every measured point and uses the ones near where it is
evaluated, face and frame alike.

Method
------
Two thin-plate-spline interpolants (:class:`FaceShapes`; the
minimum-bending-energy surface through scattered points, exact at them, linear
fields reproduced exactly) and a blend between them:

* F, through the face points -- the interpolant the predictions have always used
  on the strings;
* G, through ALL the measured points, face and frame, its polynomial tail holding also
  a twist y theta(x) whose rate theta varies along x (a polynomial of degree
  :data:`TWIST_TREND_DEGREE`): the head's cross-sections turn nearly rigidly in its low
  modes, and the thin plate's energy would otherwise flatten the twist towards a rim
  point (docs/shapes.rst measures it).  With the racket's properties (:func:`shape_field`)
  and a rod that fits the twist modes (:mod:`impact.twist`), G interpolates phi - y theta_k(x)
  instead, theta_k the fitted rod's twist of mode k, and adds it back: 3-4 times closer to
  the truth beside the throat and along the rim where the points say least of the twist.

With delta(x) the distance from x to the convex hull of the face points and
w = s(delta / t), s(u) = 6u^5 - 15u^4 + 10u^3 on [0, 1] (0 below, 1 above; C^2),

.. math:: \\phi(x) = (1 - w(x)) F(x) + w(x) G(x).

Inside the face points' hull (w = 0) the field is F: an impact surrounded by
measured face points gets the shapes it always had (the face points around it
are the nearest information; the frame points are beyond them).  From the hull's
edge outward the field hands over, within the taper length t, to G, which is
anchored on the frame points: between the last face points and the rim, along
the rim (G interpolates around the head between the measured frame points, with
the face points inside them), at the throat and along the shaft and handle
(points on the long axis, G along that line).  t = :data:`TAPER_M`, cut to the
distance of the nearest frame point outside the hull so that w = 1 at every
frame point: the field is exact at every measured point (F and G both are at the
face points, G at the frame points).  A frame point inside the face hull (or
within :data:`HULL_JOIN_M` of it) is taken into F as well.

Why this and not the alternatives: one thin-plate spline through all the points
changes the shapes inside the face, where the face points alone already pin them
(and the sample predictions); a rim curve by arc length along the frame points
alone ignores the face points just inside the rim, which carry how the shape
varies across the head (torsion: w = y theta); a one-dimensional spline along the
shaft is what G is on a line of points, to the polyharmonic kernel.  The thin
plate reproduces the rigid-like tilt of the head and the linear variation across
it of a torsion mode exactly, at the rim as inside.

Mirror images.  A racket is symmetric about its long axis, so each mode is even or
odd across it; where a measured point off the axis has no measured point near its
mirror image (frame points on one side of the head only), the field adds the image
with the value of the mode's parity, when every mode passes the parity test on the
points measured on both sides (:mod:`impact.mirror`).  The images are points the
field uses: it is exact at them as at the measured points, and they count for the
extrapolation flag below.

Extrapolation.  A point farther than :data:`EXTRAPOLATION_M` from every measured
point the field uses, or outside their convex hull by more than
:data:`HULL_TOLERANCE_M`, has extrapolated shapes (:meth:`ShapeField.extrapolated`):
the what-if warns about such a mass, the predictions flag such an impact
``shape_extrapolated`` and warn.

References
----------
J. Duchon (1977), "Splines minimizing rotation-invariant semi-norms in Sobolev
spaces": thin-plate splines.
H. Wendland, *Scattered Data Approximation*, Cambridge University Press, 2005:
partition-of-unity blends of local interpolants (ch. 15).
"""
from __future__ import annotations

import numpy as np

from impact import mirror as _mirror
from modalid.errors import InputError, PhysicsWarning

#: taper length of the hand-over from the face spline to the spline through all points [m]
TAPER_M = 0.01
#: a frame point this close to the face points' hull (or inside it) is taken into the face spline [m]
HULL_JOIN_M = 0.002
#: a point farther than this from every measured point has extrapolated shapes [m]
EXTRAPOLATION_M = 0.05
#: a point outside the measured points' convex hull by more than this has extrapolated shapes [m]
#: (tape on the rim between two measured frame points lies a few mm outside their chord)
HULL_TOLERANCE_M = 0.01
#: points within this of the long axis (|y|) are on it: the shaft and handle line [m]
AXIS_BAND_M = 1e-4


#: the spline through all the head's points carries a twist y theta(x), theta a polynomial of this degree
#: in x, in its tail (module doc; measured in docs/shapes.rst)
TWIST_TREND_DEGREE = 4
#: the tail's monomials at the points (scaled coordinates) must have a condition number below this
TREND_CONDITION_MAX = 1e8


#: the most face points the shapes are interpolated from (a thin-plate spline is an n x n dense solve)
MAX_FACE_POINTS = 5000


class _Polyharmonic:
    """Interpolating polyharmonic spline with a linear tail (no smoothing), over points of 1 or 2 dimensions.

    The interpolant of :class:`scipy.interpolate.RBFInterpolator` with ``degree=1`` and
    ``smoothing=0`` (the same linear system, written here in NumPy so that a prediction
    does not import scipy.interpolate: a third of its start-up).

    Notes
    -----
    With kernel phi(r) = r^2 log r (``"thin_plate_spline"``) or r^3 (``"cubic"``),
    the interpolant s(x) = sum_i w_i phi(|x - x_i|) + c_0 + c^T x solves

    .. math:: \\begin{bmatrix} K & P \\\\ P^T & 0 \\end{bmatrix}
              \\begin{bmatrix} w \\\\ c \\end{bmatrix} = \\begin{bmatrix} f \\\\ 0 \\end{bmatrix},
              \\quad K_{ij} = \\phi(|x_i - x_j|),\\ P = [1, x]

    (Duchon 1977; Wahba, *Spline Models for Observational Data*, 1990, ch. 2).  The
    monomials are taken in coordinates shifted to the centre of the points and scaled
    by their half-range, as SciPy does, for the conditioning.  ``twist_degree`` d > 0 adds
    y x^k, k = 1 .. d, to the tail P (a twist whose rate varies along x, unpenalised:
    :class:`ShapeField`), with x held within the range of the points off the axis (beyond it
    the twist rate stays the one at the last of them: no polynomial extrapolated along x);
    the system is solvable when P has full column rank on the points.
    """

    def __init__(self, x, values, kernel, twist_degree=0):
        self._x = np.asarray(x, dtype=float)
        self._kernel = kernel
        self._twist = int(twist_degree) if self._x.shape[1] == 2 else 0
        lo, hi = self._x.min(axis=0), self._x.max(axis=0)
        self._shift = (lo + hi) / 2
        scale = (hi - lo) / 2
        self._scale = np.where(scale > 0, scale, 1.0)
        if self._twist:            # the twist's x held within the points off the axis (no polynomial beyond)
            u = (self._x[np.abs(self._x[:, 1]) > AXIS_BAND_M, 0] - self._shift[0]) / self._scale[0]
            self._twist_range = (float(u.min()), float(u.max()))
        poly = self._poly(self._x)
        n, p = len(self._x), poly.shape[1]
        a = np.zeros((n + p, n + p))
        a[:n, :n] = self._phi(self._x)
        a[:n, n:] = poly
        a[n:, :n] = a[:n, n:].T
        f = np.asarray(values, dtype=float).reshape(n, -1)
        rhs = np.zeros((n + p, f.shape[1]))
        rhs[:n] = f
        coef = np.linalg.solve(a, rhs)
        self._w, self._c = coef[:n], coef[n:]

    def _poly(self, x):
        u = (x - self._shift) / self._scale
        cols = [np.ones(len(x)), u]
        if self._twist:                                   # y x^k, k = 1 .. twist_degree (FaceShapes)
            ux = np.clip(u[:, 0:1], *self._twist_range)
            cols.append(u[:, 1:2] * ux ** np.arange(1, self._twist + 1))
        return np.column_stack(cols)

    def _phi(self, x):
        r2 = np.zeros((len(x), len(self._x)))
        for k in range(x.shape[1]):
            d = np.subtract.outer(x[:, k], self._x[:, k])
            d *= d
            r2 += d
        if self._kernel == "cubic":
            return r2 * np.sqrt(r2)
        out = np.log(np.where(r2 > 0, r2, 1.0))       # r^2 log r = r^2 log(r^2) / 2, 0 at r = 0
        out *= r2
        out *= 0.5
        return out

    def __call__(self, x, chunk=20_000):
        x = np.asarray(x, dtype=float)
        out = np.empty((len(x), self._w.shape[1]))
        for i in range(0, len(x), chunk):      # the (chunk, n) kernel matrix bounds the memory
            xi = x[i:i + chunk]
            out[i:i + chunk] = self._phi(xi) @ self._w + self._poly(xi) @ self._c
        return out


class FaceShapes:
    """Mode shapes interpolated over the face from a modal model's face points.

    Parameters
    ----------
    point_xy_m : array_like (n_face, 2)
        Face point coordinates [m].
    mode_shape : array_like (n_face, n_modes)
        phi at those points [1/sqrt(kg)].
    twist_degree : int
        Add y x^k, k = 1 .. twist_degree, to the spline's polynomial tail (at most: fewer where the
        points cannot carry them, :func:`twist_trend_degree`); 0, the face spline: none.

    Call it with points (n, 2) [m] to get phi (n, n_modes).  See the module
    docstring for the method and its degenerate cases.
    """

    def __init__(self, point_xy_m, mode_shape, *, twist_degree=0):
        xy = np.asarray(point_xy_m, dtype=float).reshape(-1, 2)
        if xy.shape[0] == 0:
            raise InputError("the modal model has no face points to interpolate the mode shapes from",
                             place="group /modal")
        phi = np.asarray(mode_shape, dtype=float).reshape(xy.shape[0], -1)
        if len(xy) > MAX_FACE_POINTS:      # work bounded before it starts: the spline is an n x n solve
            raise InputError(f"{len(xy)} face points: the thin-plate spline through them is a {len(xy)} x "
                             f"{len(xy)} solve, more than the {MAX_FACE_POINTS} points this toolkit interpolates "
                             f"(a roving-hammer test has tens to a few hundred): thin the points table",
                             place="group /modal")
        d = np.sqrt(((xy[:, None, :] - xy[None, :, :]) ** 2).sum(-1)) + np.eye(len(xy))
        if np.any(d < 1e-9):
            i, j = np.argwhere(d < 1e-9)[0]
            raise InputError(f"face points {i} and {j} have the same coordinates", place="group /modal")
        self.n_modes = phi.shape[1]
        self._xy, self._phi = xy, phi
        self._mode = "constant"
        if len(xy) >= 2:
            c = xy.mean(axis=0)
            _, sv, vt = np.linalg.svd(xy - c, full_matrices=False)
            self._centre = c
            self._dir = vt[0]
            if len(xy) >= 3 and sv[1] > 1e-6 * sv[0]:
                self._mode = "tps"
                self._rbf = _Polyharmonic(xy, phi, "thin_plate_spline", twist_trend_degree(xy, twist_degree))
            else:
                self._mode = "line"
                s = (xy - c) @ self._dir
                # 1-D polyharmonic r^3 + linear tail = natural cubic spline
                self._rbf = _Polyharmonic(s[:, None], phi, "cubic")

    @property
    def method(self) -> str:
        """"tps" (thin-plate spline), "line" (1-D natural cubic spline) or "constant"."""
        return self._mode

    def __call__(self, xy_m) -> np.ndarray:
        xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
        if self._mode == "constant" or len(xy) == 0:
            return np.broadcast_to(self._phi[0], (len(xy), self.n_modes)).copy()
        if self._mode == "tps":
            return self._rbf(xy)
        s = (xy - self._centre) @ self._dir
        return self._rbf(s[:, None])


def twist_trend_degree(xy, degree) -> int:
    """The highest d <= ``degree`` for which the tail [1, x, y, y x, ..., y x^d] has full column rank on the
    points (n, 2), with a condition number below :data:`TREND_CONDITION_MAX` (scaled coordinates), and d at
    most the number of stations along x of the points off the axis (1 mm apart) less 2: the twist rate is
    then fitted, not interpolated through the stations."""
    xy = np.asarray(xy, float).reshape(-1, 2)
    off = np.abs(xy[:, 1]) > AXIS_BAND_M
    stations = np.unique(np.round(xy[off, 0], 3)).size
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    half = np.where(hi > lo, (hi - lo) / 2, 1.0)
    u = (xy - (lo + hi) / 2) / half
    for d in range(min(int(degree), stations - 2), 0, -1):
        p = np.column_stack([np.ones(len(xy)), u, u[:, 1:2] * u[:, 0:1] ** np.arange(1, d + 1)])
        if len(xy) > p.shape[1] and np.linalg.cond(p) < TREND_CONDITION_MAX:
            return d
    return 0


def convex_hull(xy) -> np.ndarray:
    """Indices of the convex hull's vertices of points (n, 2), counter-clockwise (Andrew's monotone chain).

    A. M. Andrew (1979), "Another efficient algorithm for convex hulls in two dimensions".
    """
    xy = np.asarray(xy, float).reshape(-1, 2)
    order = np.lexsort((xy[:, 1], xy[:, 0]))

    def half(indices):
        out = []
        for i in indices:
            while len(out) >= 2:
                a, b = xy[out[-2]], xy[out[-1]]
                if (b[0] - a[0]) * (xy[i, 1] - a[1]) - (b[1] - a[1]) * (xy[i, 0] - a[0]) > 0:
                    break
                out.pop()
            out.append(int(i))
        return out

    lower, upper = half(order), half(order[::-1])
    return np.array(lower[:-1] + upper[:-1], int)


def nearest_distance(points_xy_m, xy_m, chunk=8192) -> np.ndarray:
    """Distance [m] from each point of ``xy_m`` (n, 2) to the nearest of ``points_xy_m`` (in chunks: bounded memory)."""
    p = np.asarray(points_xy_m, float).reshape(-1, 2)
    q = np.asarray(xy_m, float).reshape(-1, 2)
    out = np.empty(len(q))
    for a in range(0, len(q), chunk):
        d2 = ((q[a:a + chunk, None, :] - p[None, :, :]) ** 2).sum(-1)
        out[a:a + chunk] = np.sqrt(d2.min(axis=1)) if len(p) else np.inf
    return out


def _smooth_step(u):
    u = np.clip(u, 0.0, 1.0)
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))


class _Hull:
    """Distance [m] from points to the convex hull of a point set (a segment or a point if degenerate)."""

    def __init__(self, xy):
        xy = np.asarray(xy, float).reshape(-1, 2)
        self._edges = None
        self._eq = None
        self.degenerate = True
        if len(xy) >= 3:
            c = xy.mean(axis=0)
            sv = np.linalg.svd(xy - c, compute_uv=False)
            if sv[1] > 1e-6 * sv[0]:
                v = xy[convex_hull(xy)]
                self._edges = np.stack([v, np.roll(v, -1, axis=0)], axis=1)       # (E, 2, 2)
                d = self._edges[:, 1] - self._edges[:, 0]
                n = np.column_stack([d[:, 1], -d[:, 0]]) / np.hypot(d[:, 0], d[:, 1])[:, None]   # outward (CCW)
                self._eq = np.column_stack([n, -(n * self._edges[:, 0]).sum(-1)])  # n.x + c <= 0 inside
                self.degenerate = False
                return
        if len(xy) >= 2:
            c = xy.mean(axis=0)
            d = np.linalg.svd(xy - c)[2][0]
            s = (xy - c) @ d
            self._edges = np.array([[c + s.min() * d, c + s.max() * d]])
        else:
            self._edges = np.array([[xy[0], xy[0]]])

    def distance(self, q) -> np.ndarray:
        q = np.asarray(q, float).reshape(-1, 2)
        a, b = self._edges[:, 0], self._edges[:, 1]                 # (E, 2)
        ab = b - a
        L2 = np.maximum((ab ** 2).sum(-1), 1e-300)
        t = np.clip(((q[:, None, :] - a[None]) * ab[None]).sum(-1) / L2[None], 0.0, 1.0)
        p = a[None] + t[..., None] * ab[None]
        d = np.sqrt(((q[:, None, :] - p) ** 2).sum(-1)).min(axis=1)
        if self._eq is not None:
            inside = np.all(q @ self._eq[:, :2].T + self._eq[:, 2] <= 1e-12, axis=1)
            d[inside] = 0.0
        return d


class ShapeField:
    """Mode shapes anywhere on the racket from every measured point (module doc).

    Parameters
    ----------
    point_xy_m : array_like (n_points, 2)
        Measured points [m].
    mode_shape : array_like (n_points, m)
        The shapes there (any m columns: modes, or modes x replicas) [1/sqrt(kg)].
    face_mask : array_like of bool (n_points,)
        True for the points on the face (the strings); at least one.
    mirror : bool
        Add the mirror images across the long axis of the measured points that lack one, when every
        column is even or odd there (:mod:`impact.mirror`); False: the measured points alone.
    parity : array_like of int (m,), optional
        The columns' parities (+1 even, -1 odd, 0 none clear) when the caller knows them (replicas take
        their modes'), each kept unless the shapes contradict it (:func:`impact.mirror.carried`);
        default: decided from the columns (:func:`impact.mirror.parity`).
    twist_trend : bool
        The twist trend in the tail of the spline through all the points (module doc); False: the
        linear tail alone (the shape-error estimate's leave-one-out refits, :mod:`impact.shape_error`).

    Call it with points (n, 2) [m] to get (n, m).  For given parities the field is linear in
    the shapes (each column is interpolated on its own with the same weights).
    """

    def __init__(self, point_xy_m, mode_shape, face_mask, *, mirror=True, parity=None, twist_trend=True,
                 twist=None):
        xy = np.asarray(point_xy_m, float).reshape(-1, 2)
        phi = np.asarray(mode_shape, float).reshape(xy.shape[0], -1)
        face = np.asarray(face_mask, bool).reshape(-1)
        if not face.any():
            raise InputError("no point of /modal is on the face (region 'face'), so the mode shapes cannot be "
                             "interpolated", place="group /modal")
        self._twist = self._pending = None
        #: for each point the field uses, the measured point it is the mirror image of (-1: measured itself)
        self.mirror_source = np.full(len(xy), -1)
        #: each column's parity across the long axis, +1 even, -1 odd, 0 none clear (impact.mirror.parity);
        #: None where it was not needed (no measured point lacks its image, or ``mirror=False``)
        self.parity = None
        self.asymmetry = np.zeros(phi.shape[1])
        if mirror and mirror_images_lacking(xy):
            plain = ShapeField(xy, phi, face, mirror=False)
            e = _mirror.energies(xy, phi, plain, AXIS_BAND_M)            # once: the parities and the asymmetry
            par = _mirror.parity(e, phi.shape[1]) if parity is None else _mirror.carried(parity, e, phi.shape[1])
            self.parity = par
            add = _mirror.images(xy, phi, face, par, AXIS_BAND_M)
            if add is not None:
                #: each column's asymmetry at the pairs (impact.mirror.asymmetry): the relative error of an image
                self.asymmetry = _mirror.asymmetry(e, phi.shape[1])
                xy, phi = np.vstack([xy, add[0]]), np.vstack([phi, add[1]])
                face = np.concatenate([face, add[2]])
                self.mirror_source = np.concatenate([self.mirror_source, add[3]])
        #: the shapes at the points the field uses (the measured ones, then any mirror images) and their face mask
        self.used_shape, self.used_face_mask = phi, face
        self._xy, self.n_modes = xy, phi.shape[1]
        self._hull = _Hull(xy[face])
        d = self._hull.distance(xy)
        inner = face | (d <= HULL_JOIN_M)
        self.inner_mask = inner
        #: the points of the shaft and handle line (interpolated along the long axis)
        self.shaft_mask = np.zeros(len(xy), bool)
        self._face = FaceShapes(xy[inner], phi[inner])
        self._all = self._axis = None
        self.taper_m, self.axis_end_m = 0.0, -np.inf
        if (~inner).any():
            self.taper_m = float(min(TAPER_M, d[~inner].min()))
            on_axis = np.abs(xy[:, 1]) <= AXIS_BAND_M
            # the 2-D layout (the head) starts at the lowest point off the long axis or on the face;
            # the points on the axis below it are the shaft and handle, interpolated along the axis
            end = float(xy[face | ~on_axis, 0].min())
            shaft = on_axis & (xy[:, 0] < end - TAPER_M)
            head = ~shaft
            if on_axis.sum() >= 2 and shaft.any():
                self.shaft_mask = shaft
                self._axis = FaceShapes(np.column_stack([xy[on_axis, 0], np.zeros(int(on_axis.sum()))]),
                                        phi[on_axis])
                self.axis_end_m = end
            else:
                head = np.ones(len(xy), bool)
            # the twist trend only where points off the axis lie beyond the face points (the rim): it is
            # anchored on them, and G is used beyond the face points only
            rim = ~inner & (np.abs(xy[:, 1]) > AXIS_BAND_M)
            trend = TWIST_TREND_DEGREE if twist_trend and rim.any() else 0
            self._all = FaceShapes(xy[head], phi[head], twist_degree=trend)
            self._head = head
            # the fitted rod's twist: a TwistTrend, or a callable that makes one from this field (or None),
            # called only when the field is first wanted beyond the face points (no fit for a prediction
            # inside them)
            self._pending = twist if twist_trend else None

    @property
    def mirrored_mask(self) -> np.ndarray:
        """True for the points the field uses that are mirror images of measured points (:mod:`impact.mirror`)."""
        return self.mirror_source >= 0

    @property
    def method(self) -> str:
        """The face spline's method: "tps", "line" or "constant" (:class:`FaceShapes`)."""
        return self._face.method

    @property
    def point_xy_m(self) -> np.ndarray:
        """The points the field uses (n_used, 2) [m]: the measured ones, then any mirror images of them."""
        return self._xy

    def weight(self, xy_m) -> np.ndarray:
        """w (n,): 0 where the face spline alone gives the shapes, 1 where the outer field does (module doc)."""
        q = np.asarray(xy_m, float).reshape(-1, 2)
        if self._all is None:
            return np.zeros(len(q))
        return _smooth_step(self._hull.distance(q) / self.taper_m)

    def axis_weight(self, x_m) -> np.ndarray:
        """v (n,): 1 along the shaft and handle (the spline along the long axis), 0 in the head."""
        x = np.asarray(x_m, float).reshape(-1)
        if self._axis is None:
            return np.zeros(len(x))
        return 1.0 - _smooth_step((x - (self.axis_end_m - TAPER_M)) / TAPER_M)

    def line_weight(self, xy_m) -> np.ndarray:
        """v (n,) of :meth:`axis_weight`, fading to 0 within :data:`TAPER_M` off the long axis: the share of the
        shaft and handle line at a point.  Off the axis beside the throat the spline through the head's points
        carries what varies across the racket (the twist, nil at every point of the line), so the line's misses
        say nothing of its error there (:func:`impact.shape_error.field_sigma`)."""
        q = np.asarray(xy_m, float).reshape(-1, 2)
        return self.axis_weight(q[:, 0]) * (1.0 - _smooth_step(np.abs(q[:, 1]) / TAPER_M))

    @property
    def twist(self):
        """The fitted rod's twist (:class:`impact.twist.TwistTrend`) the spline through the head's points rests
        on, or None (the polynomial twist trend: module doc)."""
        if self._pending is not None:
            pending, self._pending = self._pending, None
            trend = pending(self) if isinstance(pending, _Fitted) else pending
            if trend is not None:
                # the rod's twist y theta(x) is the trend, the spline interpolates what is left (module doc)
                xy, phi = self._xy[self._head], self.used_shape[self._head]
                self._all = FaceShapes(xy, phi - xy[:, 1:2] * trend(xy[:, 0]))
                self._twist = trend
        return self._twist

    def _outer(self, q):
        twist = self.twist
        g = self._all(q)
        if twist is not None:
            g = g + q[:, 1:2] * twist(q[:, 0])
        v = self.axis_weight(q[:, 0])
        on = v > 0
        if on.any():
            q0 = np.column_stack([q[on, 0], np.zeros(int(on.sum()))])
            g[on] += v[on, None] * (self._axis(q0) - self._all(q0))
        return g

    def __call__(self, xy_m) -> np.ndarray:
        q = np.asarray(xy_m, float).reshape(-1, 2)
        if self._all is None or len(q) == 0:
            return self._face(q)
        w = self.weight(q)[:, None]
        out = np.empty((len(q), self.n_modes))
        inside, full = w[:, 0] == 0.0, w[:, 0] == 1.0
        mixed = ~(inside | full)
        if inside.any():
            out[inside] = self._face(q[inside])
        if full.any():
            out[full] = self._outer(q[full])
        if mixed.any():
            out[mixed] = (1.0 - w[mixed]) * self._face(q[mixed]) + w[mixed] * self._outer(q[mixed])
        return out

    def nearest_m(self, xy_m) -> np.ndarray:
        """Distance [m] from each point (n, 2) to the nearest measured point the field uses."""
        return nearest_distance(self._xy, xy_m)

    def extrapolated(self, xy_m) -> np.ndarray:
        """True where a point (n, 2) lies farther than :data:`EXTRAPOLATION_M` from every measured point,
        or outside their convex hull by more than :data:`HULL_TOLERANCE_M`."""
        q = np.asarray(xy_m, float).reshape(-1, 2)
        far = self.nearest_m(q) > EXTRAPOLATION_M
        hull = _Hull(self._xy)
        if hull.degenerate:           # points on a line: the distance alone
            return far
        return far | (hull.distance(q) > HULL_TOLERANCE_M)


def mirror_images_lacking(point_xy_m) -> bool:
    """True when a measured point off the long axis has no measured point near its mirror image."""
    return bool(_mirror.pairs(point_xy_m, AXIS_BAND_M)[1].any())


#: the extra of a replica's /modal that carries its nominal modes' parities (impact.analysis.uncertainty)
PARITY_EXTRA = "mode_parity"


def shape_field(modal, props=None) -> ShapeField:
    """The :class:`ShapeField` of a :class:`modalid.data.ModalModel` (all its points).

    With the racket's properties (``props``, its length and I_GX) the spline through the head's points rests on
    the twist of a free rod fitted to the twist modes (:func:`impact.twist.twist_trend`), where one fits: beside
    the throat and along the rim, where the measured points say least of the twist.  A bootstrap replica takes
    the nominal modes' parities and trend from its extras :data:`PARITY_EXTRA` and :data:`TWIST_EXTRA`.
    """
    extras = modal.extras or {}
    par = extras.get(PARITY_EXTRA)
    parity = None if par is None else np.asarray(par[0])
    trend = None
    if TWIST_EXTRA in extras:                   # a replica: the nominal field's (an empty table: none)
        from impact.twist import TwistTrend
        trend = TwistTrend.from_table(extras[TWIST_EXTRA][0])
    elif props is not None and modal.n_modes:
        trend = _Fitted(modal, props)           # fitted when the field is first wanted beyond the face points
    return ShapeField(modal.point_xy_m, modal.mode_shape, modal.face_mask, parity=parity, twist=trend)


class _Fitted:
    """The fitted rod's twist of a modal model, to be made from its field (:func:`impact.twist.twist_trend`)."""

    def __init__(self, modal, props):
        self.modal, self.props = modal, props

    def __call__(self, field):
        from impact.twist import twist_trend
        try:
            return twist_trend(self.modal, self.props, field)
        except (ValueError, np.linalg.LinAlgError):    # no rod to be had: the polynomial twist trend
            return None


#: the extra of a replica's /modal that carries its nominal field's fitted-rod twist, as
#: impact.twist.TwistTrend.table() (an empty array: the nominal field has none)
TWIST_EXTRA = "twist_trend"


#: the flag word of an impact point whose shapes are extrapolated (farther than EXTRAPOLATION_M from every point)
FLAG = "shape_extrapolated"


def flag_extrapolated(pred, model, *, warn=True):
    """The prediction with ``shape_extrapolated`` added to the points farther than :data:`EXTRAPOLATION_M`
    from every measured point of the model (a PhysicsWarning names how many and the farthest).

    Parameters
    ----------
    pred : impact.result.Prediction
    model : modalid.data.RacketModel
    warn : bool

    Returns
    -------
    impact.result.Prediction
        ``pred`` itself when no point is that far (or the model has no modes).
    """
    import dataclasses
    import warnings

    modal = model.modal
    if modal is None or modal.n_modes == 0 or len(pred) == 0:
        return pred
    on = ~pred.has_flag("outside_face")
    xy = np.column_stack([pred.columns["x_m"], pred.columns["y_m"]])
    d = np.zeros(len(pred))
    if on.any():
        d[on] = nearest_distance(modal.point_xy_m, xy[on])
    far = d > EXTRAPOLATION_M
    if not far.any():
        return pred
    if warn:
        # one message a racket (numbers in the predictions' flags, not in the words): said once per command
        warnings.warn(f"{model.name}: impact points farther than {EXTRAPOLATION_M * 1e3:.0f} mm from every measured "
                      f"point of /modal: their mode shapes are extrapolated (flag {FLAG} in the predictions); "
                      f"measure face or frame points there", PhysicsWarning, stacklevel=3)
    flags = tuple(f + (FLAG,) if b else f for f, b in zip(pred.flags, far.tolist()))
    return dataclasses.replace(pred, flags=flags)
