"""The numbers behind ``impact explore``: every racket's predictions over its face, per ball speed.

For every racket and every precomputed ball speed the face is evaluated on the
map grid of :mod:`impact.analysis.maps` (one grid per racket, shared by every quantity
and speed), along the centreline (Kawazoe, Figs. 9-10) and at the named
locations of :mod:`impact.analysis.compare`; the sweet spots come from
:func:`impact.analysis.sweetspots.sweet_spots`.  When a model carries bootstrap replicas
every quantity also gets its percentile interval at the grid nodes
(:func:`impact.analysis.uncertainty.predict_replicas`).

The quantities (:data:`QUANTITIES`) are the predictions-CSV columns of
docs/formats.rst, plus E1/E0: the frame's vibration energy over the initial
energy of the relative motion, E0 = mu U^2 / 2 (docs/equations.rst §7,
:func:`impact.restitution.initial_energy`).  E0 holds no fitted quantity (the
mass properties and the approach speed only), so the interval of E1/E0 is the
interval of E1 over E0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from modalid.errors import InputError
from impact.defaults import DEFAULT_EXPLORE_STEP_M, MAX_SPEEDS  # noqa: F401  (re-exported)


@dataclass(frozen=True)
class Quantity:
    """One quantity the explorer maps.

    Attributes
    ----------
    key : str       short name (Kawazoe's symbol where there is one)
    column : str    predictions-CSV column ("" for the derived E1/E0)
    label : str     words for people
    unit : str      display unit
    scale : float   display value = SI value * scale
    sense : str     "above": the sweet area is where q >= T; "below": where |q| <= T
    """

    key: str
    column: str
    label: str
    unit: str
    scale: float
    sense: str


#: the quantities on the page's menu, in its order
QUANTITIES = (
    Quantity("V_B", "ball_exit_speed_m_per_s", "post-impact ball speed V_B", "m/s", 1.0, "above"),
    Quantity("e", "rebound_power", "rebound power coefficient e", "", 1.0, "above"),
    Quantity("e_r", "cor", "coefficient of restitution e_r", "", 1.0, "above"),
    Quantity("E1/E0", "", "vibration energy over initial energy E1/E0", "", 1.0, "below"),
    Quantity("Tc", "contact_time_s", "contact time T_c", "ms", 1e3, "above"),
    Quantity("F_max", "peak_force_n", "peak contact force F_max", "N", 1.0, "below"),
    Quantity("twist", "twist_angle_rad", "twist angle about the long axis", "deg", 180.0 / math.pi, "below"),
)
QUANTITY_KEYS = tuple(q.key for q in QUANTITIES)


@dataclass(frozen=True, eq=False)
class SpeedData:
    """One racket at one ball speed.

    Attributes
    ----------
    conditions : impact.conditions.Conditions
    values : dict key -> ndarray (ny, nx)      every quantity at the grid nodes (NaN where not needed) [SI]
    lo, hi : dict key -> ndarray (ny, nx)      interval bounds (empty without replicas) [SI]
    centreline_x_m : ndarray (n,)              x from the butt of the centreline points [m]
    centreline : dict key -> ndarray (n,)      every quantity along the centreline [SI]
    locations : dict name -> dict key -> float  at centre, top, throat [SI]
    spots : tuple of impact.analysis.sweetspots.SweetSpot
    flags : dict word -> int                    grid nodes with the flag
    """

    conditions: Any
    values: dict
    lo: dict
    hi: dict
    centreline_x_m: np.ndarray
    centreline: dict
    locations: dict
    spots: tuple
    flags: dict


@dataclass(frozen=True, eq=False)
class RacketData:
    """One racket: its grid and its predictions at every ball speed.

    Attributes
    ----------
    name : str
    reference : bool                 the reference of the comparison (Kawazoe, Fig. 11)
    grid : impact.analysis.maps.MapGrid
    properties : modalid.data.Properties
    speeds : tuple of SpeedData      in the order of :attr:`ExploreData.ball_speeds_m_per_s`
    confidence : float or None       the level of the intervals (None: no replicas)
    n_replicas : int
    notes : tuple of str
    """

    name: str
    reference: bool
    grid: Any
    properties: Any
    speeds: tuple
    confidence: float | None = None
    n_replicas: int = 0
    notes: tuple = ()


@dataclass(frozen=True, eq=False)
class ExploreData:
    """Everything the explorer page shows.

    Attributes
    ----------
    rackets : tuple of RacketData    the reference first when it was given apart
    reference : str
    ball_speeds_m_per_s : tuple of float
    conditions : tuple of Conditions  one per ball speed
    """

    rackets: tuple
    reference: str
    ball_speeds_m_per_s: tuple
    conditions: tuple = field(default_factory=tuple)

    def plot(self, title="Racket explorer") -> str:
        """The explorer page, HTML text (:func:`impact.views.explore.explore_page`; needs plotly)."""
        from impact.views.explore import explore_page
        return explore_page(self, title=title)


def quantity_values(columns, ball_mass_kg) -> dict:
    """{key: array} of every :data:`QUANTITIES` entry from predictions columns [SI].

    Parameters
    ----------
    columns : mapping column -> array     predictions columns (a Prediction or a dict)
    ball_mass_kg : float                  m_B [kg], for E0

    Notes
    -----
    E1/E0 = vibration_energy_j / E0 with E0 = m_B M_r / (m_B + M_r) U^2 / 2
    (:func:`impact.restitution.initial_energy`).
    """
    from impact.restitution import initial_energy
    out = {}
    for q in QUANTITIES:
        if q.column:
            out[q.key] = np.asarray(columns[q.column], dtype=float)
    e0 = initial_energy(np.asarray(columns["approach_speed_m_per_s"], dtype=float), ball_mass_kg,
                        np.asarray(columns["reduced_mass_kg"], dtype=float))
    with np.errstate(invalid="ignore", divide="ignore"):
        out["E1/E0"] = np.asarray(columns["vibration_energy_j"], dtype=float) / e0
    return {q.key: out[q.key] for q in QUANTITIES}


def check_speeds(speeds) -> tuple:
    """The ball speeds [m/s], each > 0, distinct, at most :data:`MAX_SPEEDS`; one-line refusals."""
    out = []
    for s in speeds:
        v = float(s)
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"ball speeds must be positive numbers of m/s, got {s!r}", place="option --ball-speeds")
        if any(abs(v - o) <= 1e-9 * v for o in out):
            raise InputError(f"ball speed {v:g} m/s is given twice", place="option --ball-speeds")
        out.append(v)
    if not out:
        raise InputError("needs at least one ball speed", place="option --ball-speeds")
    if len(out) > MAX_SPEEDS:
        raise InputError(f"{len(out)} ball speeds; at most {MAX_SPEEDS} are precomputed (each one adds to the "
                         f"page's weight)", place="option --ball-speeds")
    return tuple(out)


def _racket_at(model, grid, cond, confidence, progress):
    """SpeedData and (n_replicas, notes) of one racket at one condition."""
    from impact.chain import predict
    from impact.analysis.compare import LOCATIONS, location_points
    from impact.analysis.maps import predict_points, values_on_grid
    from impact.analysis.sweetspots import centreline_points, sweet_spots

    m_b = model.ball.mass_kg
    pts = grid.points()
    pred = predict_points(model, pts, cond, progress=progress, desc=f"explore {model.name}")
    values = {k: values_on_grid(grid, v) for k, v in quantity_values(pred, m_b).items()}
    cl_pts = centreline_points(model.properties)
    cl = predict(model, cl_pts, cond)
    locs = predict(model, np.array([location_points(model.properties)[k] for k in LOCATIONS]), cond)
    lq = quantity_values(locs, m_b)
    spots = sweet_spots(model, cond, pred, cl)
    lo, hi, n_rep, notes = {}, {}, 0, ()
    if confidence is not None:
        from impact.analysis.uncertainty import predict_replicas
        rp = predict_replicas(model, pts, cond, progress=progress)
        lo_cols, hi_cols = {}, {}
        for c in rp.columns:
            lo_cols[c], hi_cols[c] = rp.interval(c, confidence)
        for c in ("approach_speed_m_per_s", "reduced_mass_kg"):      # E0 holds no fitted quantity
            lo_cols[c] = hi_cols[c] = pred[c]
        lo = {k: values_on_grid(grid, v) for k, v in quantity_values(lo_cols, m_b).items()}
        hi = {k: values_on_grid(grid, v) for k, v in quantity_values(hi_cols, m_b).items()}
        for k in lo:          # a bound of a negative quantity (twist) may come out on either side
            lo[k], hi[k] = np.fmin(lo[k], hi[k]), np.fmax(lo[k], hi[k])
        n_rep, notes = rp.n_replicas, tuple(rp.notes)
    flags = {w: int(pred.has_flag(w).sum()) for w in ("rigid", "cor_clamped", "speed_outside_tested_range")}
    sd = SpeedData(conditions=cond, values=values, lo=lo, hi=hi, centreline_x_m=np.asarray(cl_pts[:, 0]),
                   centreline=quantity_values(cl, m_b),
                   locations={k: {q: float(v[i]) for q, v in lq.items()} for i, k in enumerate(LOCATIONS)},
                   spots=tuple(spots), flags=flags)
    return sd, n_rep, notes


def explore_data(models, conditions, ball_speeds_m_per_s=None, reference=0, step_m=DEFAULT_EXPLORE_STEP_M,
                 confidence=None, progress=None) -> ExploreData:
    """Predict every racket over its face at every ball speed.

    Parameters
    ----------
    models : sequence of RacketModel or paths
    conditions : impact.conditions.Conditions
        Everything but the ball speed (and the ball speed when ``ball_speeds_m_per_s`` is None).
    ball_speeds_m_per_s : sequence of float, optional
        The ball speeds to precompute [m/s] (default: the conditions' own).
    reference : int or RacketModel
        Index of the reference among ``models`` or a separate model (then shown first).
    step_m : float
        Grid step [m].
    confidence : float, optional
        Level of the intervals of the models with bootstrap replicas (None: no intervals).
    progress : bool or None
        tqdm bars (None: only on a terminal).

    Returns
    -------
    ExploreData
    """
    import dataclasses

    from impact.analysis.compare import _unique_names
    from impact.analysis.maps import grid_for
    from impact.racket import load_racket
    from impact.analysis.uncertainty import has_replicas

    models = [load_racket(m) for m in models]
    if not models:
        raise InputError("needs at least one racket", place="rackets")
    if isinstance(reference, int):
        if not 0 <= reference < len(models):
            raise InputError(f"reference index {reference} out of range", place="reference")
        ref_index = reference
    else:
        models = [load_racket(reference)] + models
        ref_index = 0
    speeds = check_speeds([conditions.ball_speed_m_per_s] if ball_speeds_m_per_s is None else ball_speeds_m_per_s)
    conds = tuple(dataclasses.replace(conditions, ball_speed_m_per_s=v) for v in speeds)
    names = _unique_names(models)
    rackets = []
    for k, (name, model) in enumerate(zip(names, models)):
        grid = grid_for(model.properties, step_m)
        c = confidence if confidence is not None and has_replicas(model) else None
        per, n_rep, notes = [], 0, ()
        for cond in conds:
            sd, n_rep, notes = _racket_at(model, grid, cond, c, progress)
            per.append(sd)
        rackets.append(RacketData(name=name, reference=k == ref_index, grid=grid, properties=model.properties,
                                  speeds=tuple(per), confidence=c, n_replicas=n_rep, notes=notes))
    return ExploreData(rackets=tuple(rackets), reference=names[ref_index], ball_speeds_m_per_s=speeds,
                       conditions=conds)
