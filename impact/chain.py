"""The prediction chain: racket model + impact points + conditions -> Prediction.

Every equation of docs/equations.rst §1-11, evaluated on all points at
once (NumPy arrays, no Python loop over points):

1. reduced mass M_r (:mod:`impact.massprops`), free or hand-held;
2. U = v + V_R, e_BG(U) (:mod:`impact.contact`); V_R given or from the swing
   model (:mod:`impact.swing`);
3. contact: K_GB, F_mean, Tc, F_max, impulse P (seed eqs. 1-3);
4. deformation at peak force (ball + strings, split when the ball law is known);
5. half-sine spectrum |S(f_k)| (:mod:`impact.vibration`);
6. modal velocity / displacement amplitudes at the model points;
7. E0, E1, E2, e_r (:mod:`impact.restitution`), e_r clamped at 0 (``cor_clamped``), where E1 is then
   reported as E0 - E2 (energy never created; the spectral E1 stays in the intermediates);
8. e (seed eq. 4);
9. V_R from the swing model (:mod:`impact.swing`) when not given;
10. V_B (seed eq. 5);
11. twist angle and rate (:mod:`impact.stability`).

Flags per point: ``rigid`` (no /modal group), ``cor_clamped``,
``speed_outside_tested_range`` (U outside the string bed's tested speeds),
``outside_face`` (outside the head ellipse: no values, NaN, except x, y and
the ball speed), ``shape_extrapolated`` (farther than 50 mm from every measured
point: :mod:`impact.shapes`).  A linear e_BG(U) extrapolated outside its tested range is
clipped to [0, 1] (such points carry ``speed_outside_tested_range``).  The twist
angle and rate carry the sign of y.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from impact import contact, massprops, restitution, stability, swing, vibration
from impact.conditions import Conditions
from impact.racket import STRINGBED_HINT, load_racket  # noqa: F401  (re-exported: impact.chain.load_racket)
from impact.result import COLUMNS, Prediction
from modalid.data import RacketModel
from modalid.errors import InputError

# keep the per-model-point amplitudes (n, n_points, n_modes) when at most this many values
MAX_POINT_AMPLITUDES = 2_000_000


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


def predict(racket, points, conditions: Conditions | None = None, *,
            keep_point_amplitudes: bool | None = None) -> Prediction:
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
        ``Conditions()``, the seed's figure conditions).
    keep_point_amplitudes : bool, optional
        Keep ``modal_velocity_m_per_s`` / ``modal_displacement_m`` (n, n_points,
        n_modes) in ``intermediate``; default: when they hold at most
        :data:`MAX_POINT_AMPLITUDES` values.

    Returns
    -------
    impact.result.Prediction
        Every predictions column and the intermediate quantities ``e0_j``,
        ``contact_constant``, ``spectrum_n_s`` (n, n_modes),
        ``mode_shape_at_impact`` (n, n_modes), ``twist_rate_rad_per_s``,
        ``natural_frequency_hz`` (n_modes,), ``model_point_xy_m``, and the
        per-point amplitudes when kept.
    """
    conditions = Conditions() if conditions is None else conditions
    if not isinstance(conditions, Conditions):
        raise InputError(f"expected impact.conditions.Conditions, got {type(conditions).__name__}",
                         place="conditions")
    model = load_racket(racket)
    xy = _points(points)
    if conditions.method == "timedomain":
        from impact.timedomain.predict import predict_timedomain
        pred = predict_timedomain(model, xy, conditions)
    else:
        pred = _predict_approximate(model, xy, conditions, keep_point_amplitudes)
    from impact.shapes import flag_extrapolated
    pred = flag_extrapolated(pred, model)               # shapes farther than the stated distance from every point
    from impact.invariants import check_before_writing
    check_before_writing(pred, model, None if isinstance(racket, RacketModel) else racket)   # energy never created
    return pred


def _predict_approximate(model: RacketModel, xy: np.ndarray, cond: Conditions, keep) -> Prediction:
    props, sb, modal = model.properties, model.stringbed, model.modal
    m_b = model.ball.mass_kg
    n = len(xy)
    on = props.on_face(xy[:, 0], xy[:, 1])
    x, y = xy[on, 0], xy[on, 1]

    body = massprops.rigid_body(props, cond.grip, cond.hand_mass_kg)
    m_r = body.reduced_mass(x, y)
    if cond.racket_speed_m_per_s is None:
        v_r = swing.racket_speed_of(props, x, cond.swing)
    else:
        v_r = np.full(x.shape, cond.racket_speed_m_per_s)
    v = np.full(x.shape, cond.ball_speed_m_per_s)
    U = contact.approach_speed(v, v_r)
    e_bg = np.clip(contact.string_bed_cor(sb, U), 0.0, 1.0)
    C = contact.contact_constant(U, e_bg, m_b, m_r)
    K = contact.contact_stiffness(C, sb)
    f_mean = contact.mean_force(C, K)
    tc = contact.contact_time(K, m_b, m_r)
    f_max = contact.peak_force(f_mean)
    P = contact.impulse(U, e_bg, m_b, m_r)
    d_tot, d_ball, d_str = contact.deformation(f_max, sb)

    rigid = modal is None or modal.n_modes == 0
    if rigid:
        freq = np.zeros(0)
        phi_j = np.zeros((len(x), 0))
        S = np.zeros((len(x), 0))
    else:
        freq = modal.natural_frequency_hz
        phi_j = vibration.face_shapes(modal)(np.column_stack([x, y]))
        S = vibration.half_sine_spectrum(freq[None, :], f_max[:, None], tc[:, None])
    e1 = vibration.vibration_energy(phi_j, S)
    e0 = restitution.initial_energy(U, m_b, m_r)
    e2 = restitution.string_bed_energy(e0, e_bg)
    e_r, clamped = restitution.cor(e_bg, e1, e0)
    e1_spectral = e1
    e1 = restitution.vibration_energy_within_budget(e1, e0, e2, clamped)
    e = restitution.rebound_power(e_r, m_b, m_r)
    v_b = swing.ball_exit_speed(e, v, v_r)
    theta = stability.twist_angle(y, P, tc, props.inertia_long_axis_kg_m2)
    rate = stability.twist_rate(y, P, props.inertia_long_axis_kg_m2)
    outside_range = ~sb.in_tested_range(U)

    values = {
        "ball_speed_m_per_s": v, "racket_speed_m_per_s": v_r, "approach_speed_m_per_s": U,
        "reduced_mass_kg": m_r, "e_bg": e_bg, "stiffness_n_per_m": K, "contact_time_s": tc,
        "mean_force_n": f_mean, "peak_force_n": f_max, "impulse_n_s": P, "deformation_m": d_tot,
        "ball_deformation_m": d_ball, "string_deformation_m": d_str, "vibration_energy_j": e1,
        "string_bed_energy_j": e2, "cor": e_r, "rebound_power": e, "ball_exit_speed_m_per_s": v_b,
        "twist_angle_rad": theta,
    }
    columns: dict[str, Any] = {"x_m": xy[:, 0].copy(), "y_m": xy[:, 1].copy()}
    for name in COLUMNS[2:-1]:
        col = np.full(n, np.nan)
        col[on] = values[name]
        columns[name] = col
    columns["ball_speed_m_per_s"][:] = cond.ball_speed_m_per_s

    def spread(a, tail=()):
        out = np.full((n, *tail), np.nan)
        out[on] = a
        return out

    n_modes = len(freq)
    intermediate = {
        "e0_j": spread(e0), "vibration_energy_spectral_j": spread(e1_spectral), "contact_constant": spread(C),
        "twist_rate_rad_per_s": spread(rate),
        "spectrum_n_s": spread(S, (n_modes,)), "mode_shape_at_impact": spread(phi_j, (n_modes,)),
        "natural_frequency_hz": np.array(freq, dtype=float), "on_face": on,
    }
    if not rigid:
        n_pts = modal.point_xy_m.shape[0]
        if keep is None:
            keep = n * n_pts * n_modes <= MAX_POINT_AMPLITUDES
        intermediate["model_point_xy_m"] = np.array(modal.point_xy_m)
        if keep:
            vel = vibration.modal_velocity_amplitude(modal.mode_shape, phi_j, S)
            intermediate["modal_velocity_m_per_s"] = spread(vel, (n_pts, n_modes))
            intermediate["modal_displacement_m"] = spread(vibration.modal_displacement_amplitude(vel, freq),
                                                          (n_pts, n_modes))
    flags = _flags(n, on, rigid, clamped, outside_range)
    return Prediction(columns=columns, flags=flags, intermediate=intermediate, racket=model.name,
                      method="approximate", conditions=cond)


def _flags(n, on, rigid, clamped, outside_range):
    """Flag words per point, in the order of impact.result.FLAG_WORDS."""
    c = np.zeros(n, bool)
    c[on] = clamped
    s = np.zeros(n, bool)
    s[on] = outside_range
    code = (np.full(n, 1 if rigid else 0) + np.where(c, 2, 0) + np.where(s, 4, 0) + np.where(~on, 8, 0)).astype(int)
    words = ("rigid", "cor_clamped", "speed_outside_tested_range", "outside_face")
    table = [tuple(w for b, w in enumerate(words) if k >> b & 1) for k in range(16)]
    return tuple(map(table.__getitem__, code.tolist()))
