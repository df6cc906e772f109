"""The prediction chain: racket model + impact points + conditions -> Prediction, by a registered method.

:func:`predict` checks its inputs once (the model by :func:`impact.racket.load_racket`, the
points, the conditions), runs the method of :data:`PREDICTORS` named by
``method`` (default ``conditions.method``) with that method's own options, and refuses, in a
command, a prediction that creates energy (:func:`impact.invariants.check_before_writing`).
``impact predict``, ``report``, ``compare``, ``sweep`` and the methods' comparison all call it.

Methods (:data:`impact.conditions.METHODS`):

``"approximate"``
    Kawazoe's approximate method, :func:`impact.approximate.predict` (docs/equations.rst
    §1-11), options ``keep_point_amplitudes``.
``"timedomain"``
    The coupled ball-racket integration, :func:`impact.timedomain.predict.timedomain_prediction`
    (docs/equations.rst §12), options ``steps_per_contact``, ``workers``, ``chunk``, ``progress``.

Flags per point: ``rigid`` (no /modal group), ``cor_clamped``,
``speed_outside_tested_range`` (U outside the string bed's tested speeds),
``outside_face`` (outside the head ellipse: no values, NaN, except x, y and
the ball speed), ``shape_extrapolated`` (farther than 50 mm from every measured
point: :mod:`impact.shapes`); the time domain adds ``no_separation``.  The twist angle
and rate carry the sign of y.
"""
from __future__ import annotations

import numpy as np

from impact import approximate
from impact.approximate import MAX_POINT_AMPLITUDES  # noqa: F401  (re-exported)
from impact.conditions import Conditions
from impact.racket import STRINGBED_HINT, load_racket  # noqa: F401  (re-exported: impact.chain.load_racket)
from impact.result import Prediction
from impact.shapes import flag_extrapolated
from modalid.data import RacketModel
from modalid.errors import InputError
from impact.invariants import check_before_writing


def _timedomain(model, xy, cond, **options) -> Prediction:
    from impact.timedomain.predict import timedomain_prediction     # the integrator loads only when asked for
    return timedomain_prediction(model, xy, cond, **options)


#: method name -> ``function(checked RacketModel, points (n, 2), Conditions, **method_options) -> Prediction``
#: (its names are :data:`impact.conditions.METHODS`, in that order: tests/impact/test_chain.py)
PREDICTORS = {"approximate": approximate.predict, "timedomain": _timedomain}
#: each method's options for a batch inside an analysis (a map, replicas, the explorer): no per-point modal
#: amplitudes, no progress bar of its own
BATCH_OPTIONS = {"approximate": {"keep_point_amplitudes": False}, "timedomain": {"progress": False}}


def _points(points) -> np.ndarray:
    try:
        xy = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError("impact points must be numbers (an array (n, 2) of x, y in metres)",
                         place="points") from None
    if xy.ndim == 1 and xy.shape == (2,):
        xy = xy[None, :]
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise InputError(f"impact points must be an array (n, 2) of x, y [m], got shape {xy.shape}", place="points")
    if not np.all(np.isfinite(xy)):
        raise InputError("impact points hold NaN or infinite values", place="points")
    return xy


def predict(racket, points, conditions: Conditions | None = None, *, method: str | None = None,
            **method_options) -> Prediction:
    """Predict the impacts of a ball at points of a racket's face.

    Parameters
    ----------
    racket : RacketModel or path
        A racket model (file) with /properties and /stringbed; without /modal
        the frame is rigid (flag ``rigid``).
    points : array_like (n, 2)
        Impact points (x, y) [m].
    conditions : Conditions, optional
        Ball speed, racket speed or swing, grip, method (default:
        ``Conditions()``, the conditions of Kawazoe's figures).
    method : str, optional
        A name of :data:`PREDICTORS` (default ``conditions.method``).
    **method_options
        Options of that method: ``keep_point_amplitudes`` (approximate: keep
        ``modal_velocity_m_per_s`` / ``modal_displacement_m`` (n, n_points, n_modes)
        in ``intermediate``; default when they hold at most
        :data:`impact.approximate.MAX_POINT_AMPLITUDES` values); ``steps_per_contact``,
        ``workers``, ``chunk``, ``progress`` (timedomain, :func:`impact.timedomain.predict.integrate_all`).

    Returns
    -------
    impact.result.Prediction
        Every predictions column and the method's intermediate quantities (approximate:
        ``e0_j``, ``contact_constant``, ``spectrum_n_s`` (n, n_modes),
        ``mode_shape_at_impact`` (n, n_modes), ``twist_rate_rad_per_s``,
        ``natural_frequency_hz`` (n_modes,), ``model_point_xy_m``, and the
        per-point amplitudes when kept).
    """
    conditions = Conditions() if conditions is None else conditions
    if not isinstance(conditions, Conditions):
        raise InputError(f"expected impact.conditions.Conditions, got {type(conditions).__name__}",
                         place="conditions")
    method = conditions.method if method is None else method
    if method not in PREDICTORS:
        raise InputError(f"must be one of {', '.join(PREDICTORS)}, got {method!r}", place="method")
    if method != conditions.method:
        import dataclasses
        conditions = dataclasses.replace(conditions, method=method)
    model = load_racket(racket)
    xy = _points(points)
    pred = PREDICTORS[method](model, xy, conditions, **method_options)
    pred = flag_extrapolated(pred, model)               # shapes farther than the stated distance from every point
    return check_before_writing(pred, model, None if isinstance(racket, RacketModel) else racket)   # energy never created
