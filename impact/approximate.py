"""Kawazoe's approximate method, written once: one pure kernel over replicas x points.

:func:`kernel` evaluates every equation of docs/equations.rst §1-11 on arrays with a
leading replica axis, (R, n_on) for n_on impact points on the face (no Python loop over
replicas or points).  :func:`predict` is the method of one model (R = 1), registered in
:data:`impact.chain.PREDICTORS`; :func:`impact.uncertainty.predict_replicas` calls the
same kernel with the R bootstrap replicas of a model, so that a new column or flag is
added in one place.

The steps:

1. reduced mass M_r (:mod:`impact.massprops`), free or hand-held;
2. U = v + V_R, e_BG(U) (:mod:`impact.contact`); V_R given or from the swing
   model (:mod:`impact.swing`);
3. contact: K_GB, F_mean, Tc, F_max, impulse P (Kawazoe, eqs. 1-3);
4. deformation at peak force (ball + strings, split when the ball law is known);
5. half-sine spectrum |S(f_k)| (:mod:`impact.vibration`);
6. modal velocity / displacement amplitudes at the model points (:func:`predict` only);
7. E0, E1, E2, e_r (:mod:`impact.restitution`), e_r clamped at 0 (``cor_clamped``), where E1 is then
   reported as E0 - E2 (energy never created; the spectral E1 stays in the intermediates);
8. e (Kawazoe, eq. 4);
9. V_R from the swing model (:mod:`impact.swing`) when not given;
10. V_B (Kawazoe, eq. 5);
11. twist angle and rate (:mod:`impact.stability`).

A linear e_BG(U) extrapolated outside its tested range is clipped to [0, 1] (such
points carry ``speed_outside_tested_range``).

References
----------
Y. Kawazoe, "Computer aided performance prediction and estimation system for a tennis
racket in terms of power and stability", eqs. 1-5.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from impact import contact, massprops, restitution, stability, swing, vibration
from impact.result import COLUMNS, FLAG_WORDS, Prediction
from modalid.physics.contact import CLOSED_FORMS, contact_stiffness_root
from modalid.physics.contact import contact_stiffness as _laws_contact_stiffness
from modalid.physics.laws import LAWS

# keep the per-model-point amplitudes (n, n_points, n_modes) when at most this many values
MAX_POINT_AMPLITUDES = 2_000_000

#: the kernel's outputs that are predictions columns (the others are intermediates)
VALUE_COLUMNS = COLUMNS[2:-1]


def stiffness(law: str, params: dict, C) -> np.ndarray:
    """K_GB (R, n) for replica-wise parameters ``{name: (R, 1) or scalar}`` (Kawazoe, eqs. 1-2).

    Closed forms broadcast; a law without one is solved a replica at a time (its scalar
    parameters over its points, :func:`modalid.physics.contact.contact_stiffness_root`).
    """
    C = np.asarray(C, dtype=float)
    if law in CLOSED_FORMS:
        return _laws_contact_stiffness(C, law, params)
    p = {k: np.asarray(v, dtype=float) for k, v in params.items()}
    if all(v.size == 1 for v in p.values()):
        return contact_stiffness_root(C, law, {k: float(v.ravel()[0]) for k, v in p.items()})
    shape = np.broadcast_shapes(C.shape, *(v.shape for v in p.values()))
    C2 = np.broadcast_to(C, shape)
    out = np.empty(shape)
    for r in range(shape[0]):
        out[r] = contact_stiffness_root(C2[r], law, {k: float(np.broadcast_to(v, (shape[0], 1))[r, 0])
                                                     for k, v in p.items()})
    return out


def kernel(*, m_r, v_r, v, ball_mass_kg, law, params, ball_law, ball_params, e_bg_intercept, e_bg_slope_s_per_m,
           inertia_long_axis_kg_m2, y, freq=None, phi_j=None) -> dict:
    """Every quantity of the approximate method, (R, n_on), from arrays (pure: no model, no I/O).

    Parameters
    ----------
    m_r, v_r, v : ndarray (n_on,)
        Reduced mass M_r [kg], racket speed V_R [m/s] and ball speed v [m/s] at the points.
    ball_mass_kg : float
        m_B [kg].
    law : str
        The string bed's restoring-force law (:data:`modalid.physics.laws.LAWS`); ``params`` its
        parameters, scalars or (R, 1) arrays (one row a replica).
    ball_law : str or None
        The ball's own law (splits the deformation), with ``ball_params`` as ``params``.
    e_bg_intercept, e_bg_slope_s_per_m : float or ndarray (R, 1)
        e_BG(U) = intercept + slope U [-, s/m].
    inertia_long_axis_kg_m2 : float
        I about the long axis [kg m^2] (twist).
    y : ndarray (n_on,)
        Lateral coordinate of the points [m] (twist).
    freq : ndarray (R, m), optional
        Natural frequencies [Hz]; None (or m = 0): a rigid frame.
    phi_j : ndarray (R, n_on, m), optional
        Mass-normalised shapes at the impact points [1/sqrt(kg)].

    Returns
    -------
    dict
        The predictions columns of :data:`VALUE_COLUMNS` and ``e0_j``,
        ``vibration_energy_spectral_j``, ``contact_constant``, ``twist_rate_rad_per_s``,
        ``cor_clamped`` (R, n_on); ``spectrum_n_s`` (R, n_on, m).  Arrays that do not
        depend on the replica (M_r, V_R, v, U) are broadcast to (R, n_on).
    """
    m_b = float(ball_mass_kg)
    v_r, v, m_r, y = (np.asarray(a, dtype=float)[None, :] for a in (v_r, v, m_r, y))
    U = contact.approach_speed(v, v_r)
    e_bg = np.clip(e_bg_intercept + e_bg_slope_s_per_m * U, 0.0, 1.0)
    C = contact.contact_constant(U, e_bg, m_b, m_r)
    K = stiffness(law, params, C)
    f_mean = contact.mean_force(C, K)
    tc = contact.contact_time(K, m_b, m_r)
    f_max = contact.peak_force(f_mean)
    P = contact.impulse(U, e_bg, m_b, m_r)
    d_tot = LAWS[law].deflection(f_max, **params)
    if ball_law is None:
        d_ball = np.full(np.shape(d_tot), np.nan)
        d_str = d_ball.copy()
    else:
        d_ball = LAWS[ball_law].deflection(f_max, **ball_params)
        d_str = d_tot - d_ball
    shape = np.broadcast_shapes(U.shape, np.shape(e_bg), np.shape(K), np.shape(freq)[:1] + (1,) if freq is not None
                                else (1, 1))
    if freq is None or np.shape(freq)[-1] == 0:
        S = np.zeros((*shape, 0))
        e1 = np.zeros(shape)
    else:
        S = vibration.half_sine_spectrum(np.asarray(freq)[:, None, :], f_max[..., None], tc[..., None])
        e1 = vibration.vibration_energy(phi_j, S)
    e0 = restitution.initial_energy(U, m_b, m_r)
    e2 = restitution.string_bed_energy(e0, e_bg)
    e_r, clamped = restitution.cor(e_bg, e1, e0)
    e1_spectral = e1
    e1 = restitution.vibration_energy_within_budget(e1, e0, e2, clamped)
    e = restitution.rebound_power(e_r, m_b, m_r)
    v_b = swing.ball_exit_speed(e, v, v_r)
    theta = stability.twist_angle(y, P, tc, inertia_long_axis_kg_m2)
    rate = stability.twist_rate(y, P, inertia_long_axis_kg_m2)
    out = {"ball_speed_m_per_s": v, "racket_speed_m_per_s": v_r, "approach_speed_m_per_s": U,
           "reduced_mass_kg": m_r, "e_bg": e_bg, "stiffness_n_per_m": K, "contact_time_s": tc,
           "mean_force_n": f_mean, "peak_force_n": f_max, "impulse_n_s": P, "deformation_m": d_tot,
           "ball_deformation_m": d_ball, "string_deformation_m": d_str, "vibration_energy_j": e1,
           "string_bed_energy_j": e2, "cor": e_r, "rebound_power": e, "ball_exit_speed_m_per_s": v_b,
           "twist_angle_rad": theta, "e0_j": e0, "vibration_energy_spectral_j": e1_spectral,
           "contact_constant": C, "twist_rate_rad_per_s": rate, "cor_clamped": clamped}
    out = {k: np.broadcast_to(a, shape) for k, a in out.items()}
    out["spectrum_n_s"] = S
    return out


def point_inputs(props, xy_on, cond) -> dict:
    """M_r, V_R, v and y at points on the face (n_on,): the kernel's inputs that come from the racket's body."""
    x, y = xy_on[:, 0], xy_on[:, 1]
    body = massprops.rigid_body(props, cond.grip, cond.hand_mass_kg)
    v_r = swing.racket_speed_of(props, x, cond.swing) if cond.racket_speed_m_per_s is None \
        else np.full(x.shape, cond.racket_speed_m_per_s)
    return {"m_r": body.reduced_mass(x, y), "v_r": v_r, "v": np.full(x.shape, cond.ball_speed_m_per_s), "y": y,
            "inertia_long_axis_kg_m2": props.inertia_long_axis_kg_m2}


def spread(on: np.ndarray, a, tail=()) -> np.ndarray:
    """Values on the face ``(R, n_on, *tail)`` -> ``(R, n, *tail)`` with NaN off the face."""
    a = np.asarray(a)
    if on.all():                             # a grid over the face: nothing to spread
        return np.array(np.broadcast_to(a, (a.shape[0], len(on), *tail)), dtype=float)
    out = np.full((a.shape[0], len(on), *tail), np.nan)
    out[:, on] = a
    return out


def flags_of(on, rigid: bool, clamped, outside_range) -> tuple:
    """Flag words per point, in the order of :data:`impact.result.FLAG_WORDS` (``clamped``, ``outside_range``: (n_on,))."""
    n = len(on)
    code = np.full(n, 1 if rigid else 0) + np.where(~on, 8, 0)
    code[on] += np.where(clamped, 2, 0) + np.where(outside_range, 4, 0)
    table = [tuple(w for b, w in enumerate(FLAG_WORDS) if k >> b & 1) for k in range(16)]
    return tuple(map(table.__getitem__, code.tolist()))


def predict(model, xy: np.ndarray, cond, *, keep_point_amplitudes: bool | None = None) -> Prediction:
    """The approximate method on one checked model (R = 1): :data:`impact.chain.PREDICTORS` ``"approximate"``.

    Parameters
    ----------
    model : modalid.data.RacketModel     checked (:func:`impact.racket.load_racket`)
    xy : ndarray (n, 2)                  impact points [m]
    cond : impact.conditions.Conditions
    keep_point_amplitudes : bool, optional
        Keep ``modal_velocity_m_per_s`` / ``modal_displacement_m`` (n, n_points, n_modes)
        in ``intermediate``; default: when they hold at most :data:`MAX_POINT_AMPLITUDES` values.
    """
    props, sb, modal = model.properties, model.stringbed, model.modal
    n = len(xy)
    on = props.on_face(xy[:, 0], xy[:, 1])
    xy_on = xy[on]
    rigid = modal is None or modal.n_modes == 0
    if rigid:
        freq, phi_j = np.zeros((1, 0)), np.zeros((1, len(xy_on), 0))
    else:
        freq = np.asarray(modal.natural_frequency_hz, dtype=float)[None, :]
        phi_j = vibration.face_shapes(modal, props)(xy_on)[None]
    k = kernel(**point_inputs(props, xy_on, cond), ball_mass_kg=model.ball.mass_kg, law=sb.law, params=sb.params,
               ball_law=sb.ball_law, ball_params=sb.ball_params, e_bg_intercept=sb.e_bg_intercept,
               e_bg_slope_s_per_m=sb.e_bg_slope_s_per_m, freq=freq, phi_j=phi_j)
    columns: dict[str, Any] = {"x_m": xy[:, 0].copy(), "y_m": xy[:, 1].copy()}
    for name in VALUE_COLUMNS:
        columns[name] = spread(on, k[name])[0]
    columns["ball_speed_m_per_s"][:] = cond.ball_speed_m_per_s          # known off the face too
    n_modes = freq.shape[1]
    intermediate = {name: spread(on, k[name])[0] for name in ("e0_j", "vibration_energy_spectral_j",
                                                              "contact_constant", "twist_rate_rad_per_s")}
    intermediate.update({"spectrum_n_s": spread(on, k["spectrum_n_s"], (n_modes,))[0],
                         "mode_shape_at_impact": spread(on, phi_j, (n_modes,))[0],
                         "natural_frequency_hz": freq[0].copy(), "on_face": on})
    if not rigid:
        n_pts = modal.point_xy_m.shape[0]
        keep = n * n_pts * n_modes <= MAX_POINT_AMPLITUDES if keep_point_amplitudes is None else keep_point_amplitudes
        intermediate["model_point_xy_m"] = np.array(modal.point_xy_m)
        if keep:
            vel = vibration.modal_velocity_amplitude(modal.mode_shape, phi_j[0], k["spectrum_n_s"][0])
            intermediate["modal_velocity_m_per_s"] = spread(on, vel[None], (n_pts, n_modes))[0]
            intermediate["modal_displacement_m"] = spread(
                on, vibration.modal_displacement_amplitude(vel, freq[0])[None], (n_pts, n_modes))[0]
    outside_range = ~sb.in_tested_range(k["approach_speed_m_per_s"][0])
    flags = flags_of(on, rigid, k["cor_clamped"][0], outside_range)
    return Prediction(columns=columns, flags=flags, intermediate=intermediate, racket=model.name,
                      method="approximate", conditions=cond)
