"""Confidence intervals of predictions: the bootstrap replicas of a model carried through the chain.

A racket model built with ``--bootstrap`` holds N replicas of its modes
(/modal/replicas: frequencies, damping ratios, mass-normalised shapes) and of its
string bed (/stringbed/replicas: law, e_BG, the ball's law).  Replica r of the
modes and replica r of the string bed are one joint sample of the fitted model
(the two come from independent measurements; when their counts differ the
shorter set is reused cyclically).  The whole chain of :mod:`impact.approximate` is
evaluated for every replica -- jointly, not column by column, so that e_r, e,
V_B, Tc and E1 of one replica belong together -- vectorised over replicas x
points (no Python loop over either; the mode shapes of all replicas are
interpolated over the face in one thin-plate-spline solve, which is linear in
the shapes), and the percentile interval of every column is taken over the
replicas (:func:`modalid.data.replicas.percentile_interval`).  The time-domain method
is evaluated replica by replica (its integration is per point anyway).

What the intervals cover -- and what they do not (model-form bias, systematic
errors common to every hit or test, the physical properties) -- is in
docs/uncertainty.rst.

Functions
---------
replica_inputs       the (R, ...) arrays of the replicas, missed modes filled with the nominal ones
predict_replicas     every prediction column for every replica, (R, n)
add_intervals        ``<column>_lo`` / ``<column>_hi`` of a predictions table
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from impact import approximate, shape_error, vibration
from impact.shapes import PARITY_EXTRA, TWIST_EXTRA, ShapeField, shape_field
from impact.conditions import Conditions
from impact.result import COLUMNS
from modalid.errors import InputError
from modalid.data.replicas import check_confidence, percentile_interval
from impact.chain import BATCH_OPTIONS, _points, predict
from impact.racket import load_racket

#: columns that carry an interval (those the replicas move); e_r, e, V_B, Tc and E1 first
INTERVAL_COLUMNS = ("cor", "rebound_power", "ball_exit_speed_m_per_s", "contact_time_s", "vibration_energy_j",
                    "e_bg", "stiffness_n_per_m", "mean_force_n", "peak_force_n", "impulse_n_s", "deformation_m",
                    "ball_deformation_m", "string_deformation_m", "string_bed_energy_j", "twist_angle_rad")
DEFAULT_CONFIDENCE = 0.95
NO_REPLICAS_HINT = ("fit with 'modalid fit --bootstrap N' / 'modalid stringbed --bootstrap N' and rebuild, or "
                    "set [bootstrap] replicas in campaign.toml")


@dataclass(frozen=True, eq=False)
class ReplicaInputs:
    """The model's replicas as arrays, ready for the vectorised chain.

    Attributes
    ----------
    n_replicas : int                     R
    frequency_hz, damping_ratio : ndarray (R, m) or None    (None: no /modal or no modal replicas)
    mode_shape : ndarray (R, n_points, m) or None
    stringbeds : tuple of StringBed (R,)  every replica's string bed
    numbers : dict name -> ndarray (R,)   the string bed's fitted numbers per replica
    notes : tuple of str                  what was held fixed, what was filled in
    mode_parity : ndarray (m,) of int or None   the nominal modes' parities, which every replica's shape
        field takes (:mod:`impact.mirror`; None: not needed, no point lacks its mirror image)
    twist_trend : impact.twist.TwistTrend or None   the nominal field's fitted-rod twist, which every
        replica's field rests on too (:func:`impact.shapes.shape_field`; None: no rod fits)
    """

    n_replicas: int
    frequency_hz: Any
    damping_ratio: Any
    mode_shape: Any
    stringbeds: tuple
    numbers: dict
    notes: tuple = field(default_factory=tuple)
    mode_parity: Any = None
    twist_trend: Any = None


def has_replicas(model) -> bool:
    return model.modal_replicas is not None or model.stringbed_replicas is not None


def require_replicas(model, file=None) -> None:
    """Refuse, in one line, a model without bootstrap replicas."""
    if not has_replicas(model):
        raise InputError(f"racket {model.name!r} has no bootstrap replicas (/modal/replicas, /stringbed/replicas) "
                         f"to give intervals: {NO_REPLICAS_HINT}", file=file, place="option --confidence")


def replica_inputs(model) -> ReplicaInputs:
    """Replica arrays of a model: R = the larger replica count, the shorter set cycled.

    A mode a replica missed takes the nominal mode's values in that replica; a
    failed string-bed refit takes the nominal string bed (both noted).
    """
    mr, sr = model.modal_replicas, model.stringbed_replicas
    if mr is None and sr is None:
        require_replicas(model)
    notes = []
    R = max(r.n_replicas for r in (mr, sr) if r is not None)
    f = z = phi = None
    if mr is not None and model.modal is not None and model.modal.n_modes:
        f, z, phi = mr.filled(model.modal)
        idx = np.arange(R) % mr.n_replicas
        f, z, phi = f[idx], z[idx], phi[idx]
        miss = mr.missed
        if miss.any():
            notes.append("nominal values stand in for missed modes: "
                         + ", ".join(f"mode {k + 1} in {int(c)} replica(s)" for k, c in enumerate(miss) if c))
    elif model.modal is not None and model.modal.n_modes:
        notes.append("the modes are held at their nominal values (no /modal/replicas)")
    sb = model.stringbed
    if sr is not None:
        idx = np.arange(R) % sr.n_replicas
        beds = tuple(sr.stringbed(sb, int(i)) for i in idx)
        numbers = {n: np.where(sr.failed[idx], np.nan, sr.values[idx, k]) for k, n in enumerate(sr.names)}
        if sr.failed.any():
            notes.append(f"the nominal string bed stands in for {int(sr.failed.sum())} failed refit(s)")
    else:
        beds = (sb,) * R
        numbers = {}
        notes.append("the string bed is held at its nominal values (no /stringbed/replicas)")
    if mr is not None and sr is not None and mr.n_replicas != sr.n_replicas:
        notes.append(f"{mr.n_replicas} modal and {sr.n_replicas} string-bed replicas: the shorter set is reused "
                     f"cyclically")
    nominal = shape_field(model.modal, model.properties) if model.modal is not None and model.modal.n_modes else None
    return ReplicaInputs(R, f, z, phi, beds, numbers, tuple(notes), None if nominal is None else nominal.parity,
                         None if nominal is None else nominal.twist)


# --------------------------------------------------------------------------- the vectorised chain


def _stacked_params(beds, which):
    """{name: (R, 1) array} of the law parameters (``which`` = "params" or "ball_params") of every replica."""
    keys = getattr(beds[0], which).keys()
    return {k: np.array([getattr(b, which)[k] for b in beds], float)[:, None] for k in keys}


def _replica_modal(model, inputs: ReplicaInputs, r: int):
    if inputs.frequency_hz is None:
        return model.modal
    m = model.modal
    # the replica's shape field takes the nominal modes' parities (impact.mirror; impact.shapes.shape_field)
    par = inputs.mode_parity
    extras = dict(m.extras) if par is None else {**m.extras, PARITY_EXTRA: (np.asarray(par, int), "1")}
    # and the nominal field's fitted-rod twist, or its having none (no replica fits a rod of its own)
    trend = inputs.twist_trend
    extras[TWIST_EXTRA] = (np.zeros(0) if trend is None else trend.table(), "1/(sqrt(kg) m)")
    return dataclasses.replace(m, natural_frequency_hz=inputs.frequency_hz[r],
                               damping_ratio=inputs.damping_ratio[r], mode_shape=inputs.mode_shape[r], extras=extras)


def replica_model(model, inputs: ReplicaInputs, r: int):
    """Replica ``r`` of the model as a RacketModel (for the per-replica time domain and for checks)."""
    return model.replace(modal=_replica_modal(model, inputs, r), stringbed=inputs.stringbeds[r],
                         modal_replicas=None, stringbed_replicas=None)


def _approximate(model, xy, cond: Conditions, inputs: ReplicaInputs, shape_interpolation: bool = True) -> dict:
    """Every numeric column (R, n) of the approximate method, all replicas at once (:func:`impact.approximate.kernel`)."""
    props, modal = model.properties, model.modal
    beds = inputs.stringbeds
    sb = beds[0]
    for b in beds:
        if b.law != sb.law or b.e_bg_model != sb.e_bg_model or b.ball_law != sb.ball_law:
            raise InputError("the string-bed replicas do not share one law", place="group /stringbed/replicas")
    R, n = inputs.n_replicas, len(xy)
    on = props.on_face(xy[:, 0], xy[:, 1])
    xy_on = xy[on]
    freq = phi_j = None
    if modal is not None and modal.n_modes:
        n_pts = modal.point_xy_m.shape[0]
        if inputs.mode_shape is None:
            phi_all = np.broadcast_to(np.asarray(modal.mode_shape)[None], (R, n_pts, modal.n_modes))
            freq = np.broadcast_to(modal.natural_frequency_hz[None], (R, modal.n_modes))
        else:
            phi_all = inputs.mode_shape
            freq = inputs.frequency_hz
        m, mask = modal.n_modes, modal.face_mask
        stack = np.moveaxis(phi_all, 0, 1).reshape(n_pts, R * m)    # (n_points, R m): linear in the shapes
        # the replicas take the nominal modes' parities (impact.mirror): one set of mirror images for all
        par = inputs.mode_parity
        trend = inputs.twist_trend
        phi_j = ShapeField(modal.point_xy_m, stack, modal.face_mask, parity=None if par is None else np.tile(par, R),
                           twist=None if trend is None else trend.tiled(R))(xy_on)
        phi_j = np.moveaxis(phi_j.reshape(len(xy_on), R, m), 1, 0)             # (R, n_on, m)
        if shape_interpolation:                     # the error between the measured points (impact.shape_error)
            sig = shape_error.field_sigma(modal.point_xy_m, np.asarray(modal.mode_shape), modal.face_mask, xy_on)
            phi_j = phi_j + shape_error.perturbations(sig, R, xy_on, modal.point_xy_m[mask])
    k = approximate.kernel(
        **approximate.point_inputs(props, xy_on, cond), ball_mass_kg=model.ball.mass_kg, law=sb.law,
        params=_stacked_params(beds, "params"), ball_law=sb.ball_law,
        ball_params=None if sb.ball_law is None else _stacked_params(beds, "ball_params"),
        e_bg_intercept=np.array([b.e_bg_intercept for b in beds])[:, None],
        e_bg_slope_s_per_m=np.array([b.e_bg_slope_s_per_m for b in beds])[:, None], freq=freq, phi_j=phi_j)
    out = {"x_m": np.broadcast_to(xy[:, 0], (R, n)), "y_m": np.broadcast_to(xy[:, 1], (R, n))}
    for name in approximate.VALUE_COLUMNS:
        out[name] = approximate.spread(on, np.broadcast_to(k[name], (R, len(xy_on))))
    out["ball_speed_m_per_s"][:] = cond.ball_speed_m_per_s          # as impact.approximate: known off the face too
    return out


@dataclass(frozen=True, eq=False)
class ReplicaPrediction:
    """Predictions of every replica.

    Attributes
    ----------
    columns : dict name -> ndarray (R, n)   every numeric predictions column, replica by replica
    n_replicas : int
    notes : tuple of str                    from :func:`replica_inputs`
    method : str
    """

    columns: dict
    n_replicas: int
    notes: tuple = ()
    method: str = "approximate"

    def interval(self, column, confidence=DEFAULT_CONFIDENCE):
        """(lo, hi) (n,) percentile interval of ``column`` over the replicas."""
        return percentile_interval(self.columns[column], confidence)


def predict_replicas(model, points, conditions: Conditions | None = None, per_replica: bool = False,
                     progress=None, shape_interpolation: bool = True) -> ReplicaPrediction:
    """Every predictions column for every bootstrap replica of ``model``.

    Parameters
    ----------
    model : RacketModel or path    with /modal/replicas and/or /stringbed/replicas
    points : array_like (n, 2)     impact points (x, y) [m]
    conditions : Conditions, optional
    per_replica : bool             evaluate :func:`impact.chain.predict` replica by replica (the
                                   reference the vectorised evaluation is tested against; always so
                                   for the time-domain method)
    progress : bool or None        tqdm bar of a per-replica evaluation
    shape_interpolation : bool     the approximate method's replicas also carry the estimated error of the
                                   shapes interpolated between the measured points (:mod:`impact.shape_error`);
                                   not the per-replica and time-domain evaluations (noted)

    Returns
    -------
    ReplicaPrediction
    """

    conditions = Conditions() if conditions is None else conditions
    model = load_racket(model)
    require_replicas(model)
    xy = _points(points)
    inputs = replica_inputs(model)
    if per_replica or conditions.method != "approximate":
        from tqdm import tqdm
        cols = {c: np.full((inputs.n_replicas, len(xy)), np.nan) for c in COLUMNS[:-1]}
        for r in tqdm(range(inputs.n_replicas), desc="replicas", unit="replica", leave=False,
                      disable=None if progress is None else not progress):
            p = predict(replica_model(model, inputs, r), xy, conditions, **BATCH_OPTIONS[conditions.method])
            for c in cols:
                cols[c][r] = p.columns[c]
        notes = inputs.notes
        if shape_interpolation and model.modal is not None and model.modal.n_modes:
            notes = notes + ("the intervals leave out the error of the shapes interpolated between the measured "
                             "points (carried by the approximate method's replicas only)",)
        return ReplicaPrediction(cols, inputs.n_replicas, notes, conditions.method)
    notes = inputs.notes
    if shape_interpolation and model.modal is not None and model.modal.n_modes:
        notes = notes + (_shape_note(model.modal),)
    return ReplicaPrediction(_approximate(model, xy, conditions, inputs, shape_interpolation), inputs.n_replicas,
                             notes, "approximate")


def _shape_note(modal) -> str:
    """What the intervals say about the shapes between the measured points."""
    mask = modal.face_mask
    if int(mask.sum()) < 4:
        return (f"the error of the shapes interpolated between the measured points is not estimated: "
                f"{int(mask.sum())} face point(s), at least 4 are needed to leave one out")
    method = vibration.FaceShapes(modal.point_xy_m[mask], np.asarray(modal.mode_shape)[mask]).method
    if method != "tps":
        return ("the intervals include the error of the shapes interpolated between the measured points along "
                "their line only (the face points are collinear: how the shapes vary across it is not measured)")
    return ("the intervals include the error of the shapes interpolated between the measured points "
            "(leave-one-out estimate, docs/uncertainty.rst)")


def interval_columns(rp: ReplicaPrediction, confidence=DEFAULT_CONFIDENCE, columns=INTERVAL_COLUMNS) -> dict:
    """{``<column>_lo``: (n,), ``<column>_hi``: (n,)} for ``columns``, in that order."""
    c = check_confidence(confidence)
    out = {}
    for name in columns:
        lo, hi = rp.interval(name, c)
        out[f"{name}_lo"], out[f"{name}_hi"] = lo, hi
    return out


def add_intervals(df, rp: ReplicaPrediction, confidence=DEFAULT_CONFIDENCE, columns=INTERVAL_COLUMNS):
    """The predictions DataFrame with ``<column>_lo`` and ``<column>_hi`` appended after ``flags``."""
    df = df.copy()
    for k, v in interval_columns(rp, confidence, columns).items():
        df[k] = v
    return df
