"""Confidence intervals of predictions: the bootstrap replicas of a model carried through the chain.

A racket model built with ``--bootstrap`` holds N replicas of its modes
(/modal/replicas: frequencies, damping ratios, mass-normalised shapes) and of its
string bed (/stringbed/replicas: law, e_BG, the ball's law).  Replica r of the
modes and replica r of the string bed are one joint sample of the fitted model
(the two come from independent measurements; when their counts differ the
shorter set is reused cyclically).  The whole chain of :mod:`impact.chain` is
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

from impact import contact, massprops, restitution, shape_error, stability, swing, vibration
from impact.conditions import Conditions
from impact.result import COLUMNS
from modalid.errors import InputError
from modalid.laws import LAWS
from modalid.laws import contact_stiffness as _laws_contact_stiffness
from modalid.data.replicas import check_confidence, percentile_interval

#: columns that carry an interval (those the replicas move); the issue's five first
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
    """

    n_replicas: int
    frequency_hz: Any
    damping_ratio: Any
    mode_shape: Any
    stringbeds: tuple
    numbers: dict
    notes: tuple = field(default_factory=tuple)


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
    return ReplicaInputs(R, f, z, phi, beds, numbers, tuple(notes))


# --------------------------------------------------------------------------- the vectorised chain


def _stacked_params(beds, which):
    """{name: (R, 1) array} of the law parameters (``which`` = "params" or "ball_params") of every replica."""
    keys = getattr(beds[0], which).keys()
    return {k: np.array([getattr(b, which)[k] for b in beds], float)[:, None] for k in keys}


def _stiffness(law, params, C):
    """K_GB (R, n) for replica-wise parameters (R, 1): closed forms broadcast, a root solve per element."""
    from modalid.laws import _CLOSED_FORMS
    if law in _CLOSED_FORMS:
        return _laws_contact_stiffness(law, params, C)
    flat = {k: np.broadcast_to(v, C.shape).ravel() for k, v in params.items()}
    out = np.empty(C.size)
    for i in range(C.size):      # pragma: no cover - every registered law has a closed form
        out[i] = _laws_contact_stiffness(law, {k: v[i] for k, v in flat.items()}, C.ravel()[i])
    return out.reshape(C.shape)


def _replica_modal(model, inputs: ReplicaInputs, r: int):
    if inputs.frequency_hz is None:
        return model.modal
    return dataclasses.replace(model.modal, natural_frequency_hz=inputs.frequency_hz[r],
                               damping_ratio=inputs.damping_ratio[r], mode_shape=inputs.mode_shape[r])


def replica_model(model, inputs: ReplicaInputs, r: int):
    """Replica ``r`` of the model as a RacketModel (for the per-replica time domain and for checks)."""
    return model.replace(modal=_replica_modal(model, inputs, r), stringbed=inputs.stringbeds[r],
                         modal_replicas=None, stringbed_replicas=None)


def _approximate(model, xy, cond: Conditions, inputs: ReplicaInputs, shape_interpolation: bool = True) -> dict:
    """Every numeric column (R, n) of the approximate method, all replicas at once (mirrors impact.chain)."""
    props, modal = model.properties, model.modal
    beds = inputs.stringbeds
    sb = beds[0]
    for b in beds:
        if b.law != sb.law or b.e_bg_model != sb.e_bg_model or b.ball_law != sb.ball_law:
            raise InputError("the string-bed replicas do not share one law", place="group /stringbed/replicas")
    R, n = inputs.n_replicas, len(xy)
    m_b = model.ball.mass_kg
    on = props.on_face(xy[:, 0], xy[:, 1])
    x, y = xy[on, 0], xy[on, 1]
    body = massprops.rigid_body(props, cond.grip, cond.hand_mass_kg)
    m_r = body.reduced_mass(x, y)
    v_r = swing.racket_speed_of(props, x, cond.swing) if cond.racket_speed_m_per_s is None \
        else np.full(x.shape, cond.racket_speed_m_per_s)
    v = np.full(x.shape, cond.ball_speed_m_per_s)
    U = contact.approach_speed(v, v_r)
    icpt = np.array([b.e_bg_intercept for b in beds])[:, None]
    slope = np.array([b.e_bg_slope_s_per_m for b in beds])[:, None]
    e_bg = np.clip(icpt + slope * U[None, :], 0.0, 1.0)                    # (R, n_on)
    C = contact.contact_constant(U[None, :], e_bg, m_b, m_r[None, :])
    params = _stacked_params(beds, "params")
    K = _stiffness(sb.law, params, C)
    f_mean = contact.mean_force(C, K)
    tc = contact.contact_time(K, m_b, m_r[None, :])
    f_max = contact.peak_force(f_mean)
    P = contact.impulse(U[None, :], e_bg, m_b, m_r[None, :])
    d_tot = LAWS[sb.law].deflection(f_max, **params)
    if sb.ball_law is None:
        d_ball = np.full(d_tot.shape, np.nan)
        d_str = d_ball.copy()
    else:
        d_ball = LAWS[sb.ball_law].deflection(f_max, **_stacked_params(beds, "ball_params"))
        d_str = d_tot - d_ball
    rigid = modal is None or modal.n_modes == 0
    if rigid:
        e1 = np.zeros((R, x.size))
    else:
        mask = modal.face_mask
        if inputs.mode_shape is None:
            phi_face = np.broadcast_to(np.asarray(modal.mode_shape)[mask][None], (R, int(mask.sum()), modal.n_modes))
            freq = np.broadcast_to(modal.natural_frequency_hz[None], (R, modal.n_modes))
        else:
            phi_face = inputs.mode_shape[:, mask, :]
            freq = inputs.frequency_hz
        m = modal.n_modes
        stack = np.moveaxis(phi_face, 0, 1).reshape(int(mask.sum()), R * m)    # (n_face, R m): linear in the shapes
        phi_j = vibration.FaceShapes(modal.point_xy_m[mask], stack)(np.column_stack([x, y]))
        phi_j = np.moveaxis(phi_j.reshape(x.size, R, m), 1, 0)                 # (R, n_on, m)
        if shape_interpolation:                     # the error between the measured points (impact.shape_error)
            sig = shape_error.interpolation_sigma(modal.point_xy_m[mask], np.asarray(modal.mode_shape)[mask],
                                                  np.column_stack([x, y]))
            phi_j = phi_j + shape_error.perturbations(sig, R, np.column_stack([x, y]), modal.point_xy_m[mask])
        S = vibration.half_sine_spectrum(freq[:, None, :], f_max[..., None], tc[..., None])
        e1 = vibration.vibration_energy(phi_j, S)
    e0 = restitution.initial_energy(U, m_b, m_r)[None, :]
    e2 = restitution.string_bed_energy(e0, e_bg)
    e_r, clamped = restitution.cor(e_bg, e1, e0)
    e1 = restitution.vibration_energy_within_budget(e1, e0, e2, clamped)      # as impact.chain
    e = restitution.rebound_power(e_r, m_b, m_r[None, :])
    v_b = swing.ball_exit_speed(e, v[None, :], v_r[None, :])
    theta = stability.twist_angle(y[None, :], P, tc, props.inertia_long_axis_kg_m2)
    values = {"ball_speed_m_per_s": v, "racket_speed_m_per_s": v_r, "approach_speed_m_per_s": U,
              "reduced_mass_kg": m_r, "e_bg": e_bg, "stiffness_n_per_m": K, "contact_time_s": tc,
              "mean_force_n": f_mean, "peak_force_n": f_max, "impulse_n_s": P, "deformation_m": d_tot,
              "ball_deformation_m": d_ball, "string_deformation_m": d_str, "vibration_energy_j": e1,
              "string_bed_energy_j": e2, "cor": e_r, "rebound_power": e, "ball_exit_speed_m_per_s": v_b,
              "twist_angle_rad": theta}
    out = {"x_m": np.broadcast_to(xy[:, 0], (R, n)), "y_m": np.broadcast_to(xy[:, 1], (R, n))}
    for name in COLUMNS[2:-1]:
        col = np.full((R, n), np.nan)
        col[:, on] = np.broadcast_to(values[name], (R, x.size))
        out[name] = col
    out["ball_speed_m_per_s"][:] = cond.ball_speed_m_per_s          # as impact.chain: known off the face too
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
    from impact.chain import _points, predict
    from impact.racket import load_racket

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
            p = predict(replica_model(model, inputs, r), xy, conditions, keep_point_amplitudes=False)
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
