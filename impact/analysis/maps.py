"""Maps of a quantity over the head ellipse and the sweet area where it reaches a threshold.

The map is evaluated on a regular grid of nodes with step ``h`` centred on the
head centre (x_c, 0), so that the centre and the long axis (y = 0) are nodes.
Nodes inside the ellipse are evaluated where they are; nodes just outside it
(corners of grid cells that cut the ellipse) are evaluated at the boundary point
on the ray from the centre, so that the field is defined on every cell that
touches the face and every evaluation point lies on the face.

Sweet area (docs/equations.rst §12)
---------------------------
The area of the ellipse where the quantity reaches the threshold::

    A = integral over the ellipse of [q(x, y) reaches T] dx dy

is computed on a sub-grid ``refine`` times finer than the evaluation grid: q is
interpolated bilinearly at the centre of every sub-cell, and each sub-cell counts
with the exact area of its intersection with the ellipse (closed form, see
:func:`ellipse_cell_areas`).  The sub-cell areas add up to pi a b to rounding
(relative 1e-12), so a constant quantity that reaches the threshold gives pi a b
to that tolerance, and the error for a varying quantity is that of the bilinear
interpolation plus the counting on the sub-grid, O((h/refine) * contour length).

"Reaches" is ``q >= T`` for the powers (V_B, e, e_r) and ``|q| <= T`` for the
quantities that should be small (twist: its magnitude, vibration energy); see
:data:`SENSE`.  A value within a relative 1e-12 of T counts as reaching it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from modalid.errors import InputError

from impact.defaults import DEFAULT_MAP_STEP_M, MAP_QUANTITIES, SENSE  # noqa: F401  (re-exported)
from impact.analysis.sweetspots import sweet_spots
from impact.chain import BATCH_OPTIONS, predict
from impact.conditions import Conditions
from impact.racket import load_racket
from impact.result import Prediction, QUANTITY_ALIASES
from modalid.ranges import check
# default threshold when none is given: a fraction of the racket's best value on the face
DEFAULT_FRACTION = {"above": 0.9, "below": 0.5}
DEFAULT_STEP_M = DEFAULT_MAP_STEP_M
DEFAULT_REFINE = 4
REACH_RTOL = 1e-12
_INSIDE_SCALE = 1.0 - 1e-6     # boundary points lie this far inside the rim (survives 9-digit CSVs)


# --------------------------------------------------------------------------- geometry (pure)


def _quadrant_area(u, v):
    """Signed area of the unit disk between the origin and (u, v) (vectorised).

    For u, v >= 0 it is the area of {U^2 + V^2 <= 1, 0 <= U <= u, 0 <= V <= v};
    it is odd in u and in v, so a rectangle's area follows by inclusion-exclusion.

    Notes
    -----
    With u, v clipped to [0, 1] and u* = sqrt(1 - v^2) (where the circle crosses
    height v): G = u v when u <= u*, else G = v u* + F(u) - F(u*), with
    F(t) = (t sqrt(1 - t^2) + arcsin t) / 2 the antiderivative of sqrt(1 - t^2).
    """
    su, sv = np.sign(u), np.sign(v)
    u = np.minimum(np.abs(u), 1.0)
    v = np.minimum(np.abs(v), 1.0)
    us = np.sqrt(np.clip(1.0 - v * v, 0.0, None))

    def F(t):
        return 0.5 * (t * np.sqrt(np.clip(1.0 - t * t, 0.0, None)) + np.arcsin(t))

    g = np.where(u <= us, u * v, v * us + F(u) - F(np.minimum(us, u)))
    return su * sv * g


def ellipse_cell_areas(x_edges_m, y_edges_m, center_x_m, a_m, b_m) -> np.ndarray:
    """Exact areas [m^2] of the intersections of grid cells with the ellipse.

    Parameters
    ----------
    x_edges_m : array (nx + 1,)   cell edges along x [m], increasing
    y_edges_m : array (ny + 1,)   cell edges along y [m], increasing
    center_x_m : float            x_c, centre of the ellipse (at y = 0) [m]
    a_m, b_m : float              semi-axes along x and y [m]

    Returns
    -------
    ndarray (ny, nx)
        Area of cell (j, i) = [x_i, x_i+1] x [y_j, y_j+1] inside
        ((x - x_c)/a)^2 + (y/b)^2 <= 1 [m^2].

    Notes
    -----
    In the scaled coordinates u = (x - x_c)/a, v = y/b the ellipse is the unit
    disk and areas scale by a b; the rectangle's area in the disk is
    G(u1, v1) - G(u0, v1) - G(u1, v0) + G(u0, v0) with the signed quadrant
    area G of :func:`_quadrant_area`.  Over cells covering the ellipse the
    areas add up to pi a b.
    """
    u = (np.asarray(x_edges_m, dtype=float) - center_x_m) / a_m
    v = np.asarray(y_edges_m, dtype=float) / b_m
    G = _quadrant_area(u[None, :], v[:, None])          # (ny + 1, nx + 1)
    cells = G[1:, 1:] - G[1:, :-1] - G[:-1, 1:] + G[:-1, :-1]
    return np.clip(cells, 0.0, None) * a_m * b_m


@dataclass(frozen=True, eq=False)
class MapGrid:
    """Regular grid of map nodes around the head ellipse.

    Attributes
    ----------
    x_m : ndarray (nx,)        node x, from the butt [m]
    y_m : ndarray (ny,)        node y, across the face [m]
    step_m : float             grid step h [m]
    center_x_m, semi_axis_long_m, semi_axis_cross_m : float   x_c, a, b [m]
    inside : ndarray (ny, nx) bool        node inside (or on) the ellipse
    needed : ndarray (ny, nx) bool        node is a corner of a cell that cuts the ellipse
    eval_x_m, eval_y_m : ndarray (ny, nx) where each node is evaluated [m]
        (the node itself when inside, its radial projection onto the ellipse
        otherwise)
    """

    x_m: np.ndarray
    y_m: np.ndarray
    step_m: float
    center_x_m: float
    semi_axis_long_m: float
    semi_axis_cross_m: float
    inside: np.ndarray = field(init=False)
    needed: np.ndarray = field(init=False)
    eval_x_m: np.ndarray = field(init=False)
    eval_y_m: np.ndarray = field(init=False)

    def __post_init__(self):
        x = np.asarray(self.x_m, dtype=float)
        y = np.asarray(self.y_m, dtype=float)
        xc, a, b = self.center_x_m, self.semi_axis_long_m, self.semi_axis_cross_m
        X, Y = np.meshgrid(x, y)
        U, V = (X - xc) / a, Y / b
        r = np.hypot(U, V)
        inside = r <= 1.0
        scale = np.where(inside, 1.0, _INSIDE_SCALE / np.where(r > 0, r, 1.0))
        cells = ellipse_cell_areas(x, y, xc, a, b)     # the cells between adjacent nodes
        cut = cells > 0
        needed = np.zeros_like(inside)
        needed[:-1, :-1] |= cut
        needed[1:, :-1] |= cut
        needed[:-1, 1:] |= cut
        needed[1:, 1:] |= cut
        for name, arr in (("x_m", x), ("y_m", y), ("inside", inside), ("needed", needed),
                          ("eval_x_m", xc + U * scale * a), ("eval_y_m", V * scale * b)):
            arr = np.array(arr)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def ellipse_area_m2(self) -> float:
        return math.pi * self.semi_axis_long_m * self.semi_axis_cross_m

    def points(self) -> np.ndarray:
        """The evaluation points of the needed nodes, (n, 2) [m], row-major order."""
        m = self.needed
        return np.column_stack([self.eval_x_m[m], self.eval_y_m[m]])


def map_grid(center_x_m, semi_axis_long_m, semi_axis_cross_m, step_m=DEFAULT_STEP_M) -> MapGrid:
    """Grid of nodes x_c + i h, j h covering the ellipse with one node to spare on each side.

    Parameters
    ----------
    center_x_m, semi_axis_long_m, semi_axis_cross_m : float   x_c, a, b [m]
    step_m : float     grid step h [m] (> 0, at most min(a, b) / 2)
    """
    a, b = float(semi_axis_long_m), float(semi_axis_cross_m)
    h = float(step_m)
    if not (math.isfinite(h) and h > 0):
        raise InputError(f"must be a positive number of metres, got {step_m!r}", place="grid step")
    check("grid_step_m", h, place="grid step", warn=False)        # mm given as m: the unit, named
    if h > min(a, b) / 2:
        raise InputError(f"{h} m is too coarse for a head of semi-axes {a} m x {b} m (at most {min(a, b) / 2} m)",
                         place="grid step")
    if (2 * a / h + 3) * (2 * b / h + 3) > 4e6:
        raise InputError(f"{h} m gives more than 4 million nodes; use a coarser step", place="grid step")
    ki = math.ceil(a / h) + 1
    kj = math.ceil(b / h) + 1
    x = center_x_m + h * np.arange(-ki, ki + 1)
    y = h * np.arange(-kj, kj + 1)
    return MapGrid(x, y, h, float(center_x_m), a, b)


def grid_for(props, step_m=DEFAULT_STEP_M) -> MapGrid:
    """:func:`map_grid` over the head ellipse of :class:`modalid.data.Properties` ``props``."""
    return map_grid(props.head_center_from_butt_m, props.head_semi_axis_long_m, props.head_semi_axis_cross_m,
                    step_m)


# --------------------------------------------------------------------------- sweet area (pure)


def reaches(values, threshold, sense="above") -> np.ndarray:
    """Where ``values`` reach ``threshold``: q >= T ("above") or |q| <= T ("below").

    A value within a relative :data:`REACH_RTOL` of T counts as reaching it, so a
    quantity that is constant up to rounding reaches its own value.
    """
    q = np.asarray(values, dtype=float)
    tol = REACH_RTOL * abs(threshold)
    if sense == "above":
        return q >= threshold - tol
    if sense == "below":
        return np.abs(q) <= threshold + tol
    raise ValueError(f"sense must be 'above' or 'below', got {sense!r}")


def sweet_area_m2(grid: MapGrid, values, threshold: float, sense="above", refine=DEFAULT_REFINE) -> float:
    """Area [m^2] of the ellipse where the mapped quantity reaches ``threshold``.

    Parameters
    ----------
    grid : MapGrid
    values : array (ny, nx)
        The quantity at the grid's evaluation points (NaN allowed at nodes that
        are not ``grid.needed``).
    threshold : float
        T, in the quantity's unit.
    sense : "above" or "below"
        See :func:`reaches`.
    refine : int
        Sub-cells per grid step along each axis (>= 1).

    Returns
    -------
    float
        A = sum over sub-cells of [q_bilinear(centre) reaches T] * area(sub-cell
        inside the ellipse) [m^2]; pi a b when the quantity reaches T everywhere.
    """
    values = np.asarray(values, dtype=float)
    if values.shape != grid.inside.shape:
        raise ValueError(f"values have shape {values.shape}, grid has {grid.inside.shape}")
    refine = int(refine)
    if refine < 1:
        raise ValueError("refine must be >= 1")
    xs = _subdivide(grid.x_m, refine)
    ys = _subdivide(grid.y_m, refine)
    w = ellipse_cell_areas(xs, ys, grid.center_x_m, grid.semi_axis_long_m, grid.semi_axis_cross_m)
    jj, ii = np.nonzero(w > 0)
    xm = 0.5 * (xs[ii] + xs[ii + 1])
    ym = 0.5 * (ys[jj] + ys[jj + 1])
    q = bilinear(grid, values, xm, ym)
    hit = reaches(q, threshold, sense)
    return math.fsum(w[jj, ii][hit])


def _subdivide(nodes, refine):
    nodes = np.asarray(nodes, dtype=float)
    t = np.arange(refine) / refine
    inner = (nodes[:-1, None] + np.diff(nodes)[:, None] * t[None, :]).ravel()
    return np.append(inner, nodes[-1])


def bilinear(grid: MapGrid, values, x_m, y_m) -> np.ndarray:
    """Bilinear interpolation of node ``values`` (ny, nx) at points inside the node hull."""
    x, y = grid.x_m, grid.y_m
    h = grid.step_m
    fi = np.clip((np.asarray(x_m) - x[0]) / h, 0, len(x) - 1 - 1e-12)
    fj = np.clip((np.asarray(y_m) - y[0]) / h, 0, len(y) - 1 - 1e-12)
    i = np.floor(fi).astype(int)
    j = np.floor(fj).astype(int)
    s, t = fi - i, fj - j
    v = np.asarray(values, dtype=float)
    return ((1 - s) * (1 - t) * v[j, i] + s * (1 - t) * v[j, i + 1]
            + (1 - s) * t * v[j + 1, i] + s * t * v[j + 1, i + 1])


def resolve_threshold(values_on_face, quantity, threshold=None, fraction=None):
    """The threshold T and how it was chosen.

    Parameters
    ----------
    values_on_face : array   the quantity at points of the face
    quantity : str           a key of :data:`SENSE`
    threshold : float, optional   an absolute threshold (the quantity's unit)
    fraction : float, optional    T = fraction * best (max for "above", max |q| for "below")

    Returns
    -------
    (float, str)
        T and a phrase saying how it was chosen.
    """
    sense = SENSE[quantity]
    if threshold is not None and fraction is not None:
        raise InputError("give --threshold or --threshold-fraction, not both", place="arguments")
    if threshold is not None:
        t = float(threshold)
        if not math.isfinite(t):
            raise InputError(f"must be a finite number, got {threshold!r}", place="threshold")
        return t, "absolute threshold"
    q = np.asarray(values_on_face, dtype=float)
    q = q[np.isfinite(q)]
    if q.size == 0:
        raise InputError("no point of the face has a value", place=quantity)
    if fraction is None:
        fraction = DEFAULT_FRACTION[sense]
        how = "default"
    else:
        how = "given"
    f = float(fraction)
    if not (math.isfinite(f) and 0 < f <= 1):
        raise InputError(f"must lie in (0, 1], got {fraction!r}", place="threshold fraction")
    best = float(np.max(q)) if sense == "above" else float(np.max(np.abs(q)))
    word = "maximum" if sense == "above" else "largest magnitude"
    return f * best, f"{how} fraction {f:g} of the face's {word} {best:.6g}"


# --------------------------------------------------------------------------- evaluation (the engine)

CHUNK = 2048


def predict_points(model, points_m, conditions, progress=None, desc="predict"):
    """:func:`impact.chain.predict` at many points, in chunks with a progress bar.

    Parameters
    ----------
    model : modalid.data.RacketModel
    points_m : array (n, 2)    impact points (x, y) [m]
    conditions : impact.conditions.Conditions
    progress : bool or None    tqdm bar on stderr (None: only on a terminal)

    Returns
    -------
    impact.result.Prediction
        Every column and the flags at the n points, in order.  Intermediate
        quantities are kept only when a single chunk was needed.
    """
    from tqdm import tqdm

    pts = np.asarray(points_m, dtype=float).reshape(-1, 2)
    options = BATCH_OPTIONS["approximate" if conditions is None else conditions.method]
    if len(pts) <= CHUNK:
        return predict(model, pts, conditions, **options)
    parts = []
    starts = range(0, len(pts), CHUNK)
    for s in tqdm(starts, desc=desc, unit="chunk", disable=None if progress is None else not progress):
        parts.append(predict(model, pts[s:s + CHUNK], conditions, **options))
    first = parts[0]
    cols = {k: np.concatenate([p.columns[k] for p in parts]) for k in first.columns}
    flags = tuple(f for p in parts for f in p.flags)
    return Prediction(columns=cols, flags=flags, racket=first.racket, method=first.method,
                      conditions=first.conditions)


# --------------------------------------------------------------------------- the map of a racket


@dataclass(frozen=True, eq=False)
class FaceMap:
    """A quantity mapped over the face, its sweet area and the sweet spots.

    Attributes
    ----------
    racket : str
    quantity : str                 seed symbol ("V_B", "e", "e_r", "twist", "vibration")
    column : str                   its predictions-CSV column (``ball_exit_speed_m_per_s``, ...)
    grid : MapGrid
    values : ndarray (ny, nx)      the quantity at the grid's evaluation points (NaN where not needed)
    prediction : impact.result.Prediction
        Every column at ``grid.points()`` (row-major order of the needed nodes).
    threshold : float              T [unit of the quantity]
    threshold_rule : str           how T was chosen
    sense : str                    "above" or "below"
    sweet_area_m2 : float          area where the quantity reaches T [m^2]
    face_area_m2 : float           pi a b [m^2]
    spots : tuple of impact.analysis.sweetspots.SweetSpot
    conditions : impact.conditions.Conditions
    properties : modalid.data.Properties
    """

    racket: str
    quantity: str
    column: str
    grid: MapGrid
    values: np.ndarray
    prediction: Any
    threshold: float
    threshold_rule: str
    sense: str
    sweet_area_m2: float
    face_area_m2: float
    spots: tuple = ()
    conditions: Any = None
    properties: Any = None

    @property
    def sweet_fraction(self) -> float:
        return self.sweet_area_m2 / self.face_area_m2

    def table(self) -> dict:
        """Columns of MAP.csv: ``x_m``, ``y_m`` and the quantity's column."""
        p = self.prediction
        return {"x_m": p["x_m"], "y_m": p["y_m"], self.column: p[self.column]}

    def plot(self, ax=None, **kw):
        """Draw the map with its sweet area and spots (:func:`impact.views.plotting.plot_face_map`); the Axes."""
        from impact.views.plotting import plot_face_map
        return plot_face_map(self, ax=ax, **kw)


def values_on_grid(grid: MapGrid, column_values) -> np.ndarray:
    """Scatter values at ``grid.points()`` back onto the (ny, nx) node array (NaN elsewhere)."""
    out = np.full(grid.inside.shape, np.nan)
    out[grid.needed] = np.asarray(column_values, dtype=float)
    return out


def face_map(model, quantity="V_B", conditions=None, threshold=None, threshold_fraction=None,
             step_m=DEFAULT_STEP_M, refine=DEFAULT_REFINE, spots=True, progress=None,
             threshold_rule=None) -> FaceMap:
    """Map ``quantity`` over the head ellipse of ``model`` with its sweet area and spots.

    Parameters
    ----------
    model : modalid.data.RacketModel
        With properties and string bed (a model without /modal is a rigid frame).
    quantity : str
        "V_B", "e", "e_r", "twist" or "vibration".
    conditions : impact.conditions.Conditions, optional
        Default: the seed's figure conditions (ball 10 m/s, N_s = 56.9 N m swing).
    threshold, threshold_fraction : float, optional
        See :func:`resolve_threshold`.
    step_m : float
        Grid step [m].
    refine : int
        Sub-cells per step for the sweet area.
    spots : bool
        Also locate the sweet spots (:func:`impact.analysis.sweetspots.sweet_spots`).
    progress : bool or None
        tqdm progress bar (None: only on a terminal).
    threshold_rule : str, optional
        Words for how an absolute ``threshold`` was chosen (shown in outputs).
    """

    model = load_racket(model)
    if quantity not in SENSE:
        raise InputError(f"must be one of {', '.join(MAP_QUANTITIES)}, got {quantity!r}", place="quantity")
    conditions = Conditions() if conditions is None else conditions
    props = model.properties
    grid = grid_for(props, step_m)
    pts = grid.points()
    pred = predict_points(model, pts, conditions, progress=progress, desc=f"map {model.name}")
    column = QUANTITY_ALIASES[quantity]
    col = np.asarray(pred[column], dtype=float)
    values = values_on_grid(grid, col)
    sense = SENSE[quantity]
    T, rule = resolve_threshold(col, quantity, threshold, threshold_fraction)
    rule = threshold_rule or rule
    area = sweet_area_m2(grid, values, T, sense, refine)
    found = ()
    if spots:
        found = sweet_spots(model, conditions, pred)
    return FaceMap(racket=model.name, quantity=quantity, column=column, grid=grid, values=values, prediction=pred,
                   threshold=T, threshold_rule=rule, sense=sense, sweet_area_m2=area,
                   face_area_m2=grid.ellipse_area_m2, spots=found, conditions=conditions, properties=props)
