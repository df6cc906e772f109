"""Time-domain impact simulation: the ball on the string bed against the rigid
body + identified modes of the racket, integrated to separation.

The cross-check of docs/equations.rst §13 and the ``--method timedomain`` of ``impact
predict``.  Where the approximate method (:mod:`impact.chain`) assumes a linear
spring of the stiffness at the mean force, a half-sine force on a rigid reduced
mass, and the frame's vibration energy from that pulse's spectrum, this module
integrates the coupled dynamics:

* the ball, mass m_B, on the string bed's fitted law with Hunt-Crossley
  damping calibrated so that the COR on the rigid, clamped frame is e_BG(U)
  (:mod:`impact.timedomain.contact`);
* the racket as a rigid body (translation and both rotations about the CG, so
  the twist comes out of the motion; ``grip="hand"`` adds the hand mass at the
  grip axis) plus the identified flexible modes with their damping, as a
  state-space model (:mod:`impact.timedomain.model`, python-control);
* contact ends when the force returns to zero: an event located inside the
  step (:mod:`impact.timedomain.integrate`), not a fixed end time.

All impacts are integrated together, vectorised (fixed-step RK4 with a step per
impact and per-impact events), in chunks spread over processes.

Outputs (the same columns as the approximate method, docs/formats.rst, predictions)
----------------------------------------------------------------------
``contact_time_s``     the separation time Tc
``impulse_n_s``        P = m_B (v - v_B,sep), the ball's momentum change
``mean_force_n``       P / Tc (the time-averaged force)
``peak_force_n``       the largest force during contact
``stiffness_n_per_m``  pi^2 mu / Tc^2: the linear spring with that contact time
                       on the rigid reduced mass (mu = m_B M_r / (m_B + M_r))
``deformation_m``      the largest deformation of ball + strings; the ball /
                       strings split at the elastic force of that deformation
``vibration_energy_j`` E1, the energy left in the modes at separation,
                       sum_k (q_k'^2 + w_k^2 q_k^2) / 2
``string_bed_energy_j`` E2, the energy lost in ball and strings: the
                       hysteresis loop's area plus any strain energy left in the bed
                       when the strings let go of the ball first (a dashpot term)
``cor``                e_r = (rigid-body velocity of the impact point - ball
                       velocity) at separation / U: the relative separation
                       speed of the rigid motion (with eq. 4 exact by momentum)
``rebound_power``      e = (V_B - V_R) / U, the rebound coefficient of a racket
                       at rest (Galilean change of frame)
``ball_exit_speed_m_per_s`` V_B, minus the ball's velocity at separation
``twist_angle_rad``    the rigid body's rotation about the long axis at
                       separation
With E0 = mu U^2 / 2 the energy balance is E0 (1 - e_r^2) = E1 + E2 + D, D the
energy dissipated by the modal damping during contact (``intermediate``).

Energy lost in the string bed and in the frame, apart (``intermediate``):
``string_bed_energy_j`` = ``string_bed_hysteresis_energy_j`` +
``string_bed_residual_energy_j``; ``frame_energy_j`` = E1 + D.  Energy is never
created: E_out <= E_in (lab frame: ball, rigid body and modes, kinetic plus the
modes' strain energy) is checked for every impact (``energy_in_j``,
``energy_out_j``).

Differences from the approximate method that are physics, not error: the
contact time is that of the fitted law itself (a stiffening law integrated
lasts longer than the linear spring of the stiffness at the mean force, by
40-60 % for the default string bed at 20-30 m/s, frame rigid or not; see
``impact compare-methods``, "String bed on the clamped frame"); the force pulse
is not a half-sine; the frame's compliance feeds back on the contact, which
lowers E1 and can raise e_r slightly above e_BG where it lowers the deformation
rate of ball and strings (and so their loss).  On a rigid frame e_r = e_BG
exactly (:mod:`impact.timedomain.contact`), as in the approximate method, and with a
linear elastic spring the two methods agree on every column.

A swinging racket starts with the swing's velocity field (rotation rate
omega = V_R / L_X about the shoulder); a racket speed given directly is a
translation.  The racket is linear, so the relative motion depends on U only and
V_B = e v + (1 + e) V_R (seed eq. 5) holds exactly when the frame is rigid.

References
----------
Y. Kawazoe (seed), Fig. 2, eqs. 1-5; docs/equations.rst §13.
K. H. Hunt, F. R. E. Crossley, J. Appl. Mech. 42 (1975) 440-445.
"""
from __future__ import annotations

import dataclasses
import os
from typing import Any

import numpy as np

from impact import massprops, swing
from impact.conditions import Conditions
from impact.result import COLUMNS, Prediction
from impact.timedomain.contact import calibrate_damping, contact_law, contact_time_estimate
from impact.timedomain.integrate import DEFAULT_STEPS_PER_CONTACT, MAX_CONTACT_FACTOR, STABILITY_OMEGA_H, ImpactBatch, \
    integrate
from impact.timedomain.model import N_RIGID, generalised_masses, input_vectors, modal_diagonals, output_vectors
from impact.contact import deformation
from impact.invariants import check_before_writing, check_integration_work
from impact.racket import load_racket
from impact.timedomain.pool import run_in_pool
from impact.vibration import face_shapes
from modalid.errors import InputError, ValidationError
from modalid.physics.laws import LAWS

DEFAULT_CHUNK = 2048
PARALLEL_MIN_IMPACTS = 4096


def _points(points) -> np.ndarray:
    xy = np.asarray(points, dtype=float)
    if xy.shape == (2,):
        xy = xy[None, :]
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise InputError(f"impact points must be an array (n, 2) of x, y [m], got shape {xy.shape}", place="points")
    return xy


def setup(model, xy, conditions: Conditions, steps_per_contact=DEFAULT_STEPS_PER_CONTACT):
    """Everything the integration needs for the on-face points of ``xy``.

    Returns
    -------
    (batch, info) : (ImpactBatch, dict)
        ``info`` holds the per-point quantities of the on-face points (``on``
        mask over ``xy``, x, y, v, V_R, U, e_BG, M_r, mu, shapes, frequencies).
    """

    props, sb = model.properties, model.stringbed
    m_b = float(model.ball.mass_kg)
    on = props.on_face(xy[:, 0], xy[:, 1])
    x, y = xy[on, 0], xy[on, 1]
    body = massprops.rigid_body(props, conditions.grip, conditions.hand_mass_kg)
    m_r = body.reduced_mass(x, y)
    mu = m_b * m_r / (m_b + m_r)
    v = np.full(x.shape, conditions.ball_speed_m_per_s)
    vel0 = np.zeros((len(x), N_RIGID))
    if conditions.racket_speed_m_per_s is None:
        v_r = swing.racket_speed_of(props, x, conditions.swing)
        sw = conditions.swing
        x_grip = props.grip_axis_from_butt_m if sw.grip_axis_m is None else sw.grip_axis_m
        omega = v_r / swing.lever_arm(x, sw.shoulder_to_grip_m, x_grip)
        # rotation about the shoulder, at x = x_grip - L_sg on the long axis, toward the ball (-z)
        vel0[:, 0] = -omega * (sw.shoulder_to_grip_m + body.cg_from_butt_m - x_grip)
        vel0[:, 1] = -omega
    else:
        v_r = np.full(x.shape, conditions.racket_speed_m_per_s)
        vel0[:, 0] = -v_r
    U = v + v_r
    e_bg = np.clip(sb.e_bg(U), 1e-6, 1.0)
    contact = contact_law(model)
    modal = model.modal
    rigid = modal is None or modal.n_modes == 0
    if rigid:
        freq, zeta, phi = np.zeros(0), np.zeros(0), np.zeros((len(x), 0))
    else:
        freq, zeta = np.asarray(modal.natural_frequency_hz, float), np.asarray(modal.damping_ratio, float)
        phi = face_shapes(modal, model.properties)(np.column_stack([x, y]))
    kd, dd = modal_diagonals(freq, zeta)
    c = output_vectors(body, x, y, phi)
    g = input_vectors(body, x, y, phi)
    m = len(freq)
    vel0 = np.concatenate([vel0, np.zeros((len(x), m))], axis=1)
    tc_est = contact_time_estimate(contact.law, contact.params, mu, U) if len(x) else np.zeros(0)
    h = tc_est / steps_per_contact
    if m:
        h = np.minimum(h, STABILITY_OMEGA_H / np.sqrt(kd.max()))
    if contact.dynamic:
        ch = np.full(len(x), contact.damping_params.get("damping_s_per_m", 0.0))
    else:
        ch = calibrate_damping(U, e_bg) if len(x) else np.zeros(0)
    batch = ImpactBatch(output_vec=c, input_vec=g, stiffness_diag=kd, damping_diag=dd, pos0=np.zeros_like(vel0),
                        vel0=vel0, ball_velocity0=v.copy(), damping_s_per_m=ch, step_s=h, ball_mass_kg=m_b,
                        law=contact.law, params=dict(contact.params), damping_law=contact.damping_law,
                        damping_params=dict(contact.damping_params) if contact.dynamic else {})
    check_integration_work(len(x), tc_est, h, float(freq.max(initial=0.0)), contact)    # before any step is taken
    max_steps = int(np.ceil(MAX_CONTACT_FACTOR * np.max(tc_est / h))) if len(x) else 1
    info = dict(on=on, x=x, y=y, v=v, v_r=v_r, U=U, e_bg=e_bg, m_r=m_r, mu=mu, phi=phi, freq=freq, zeta=zeta,
                rigid=rigid, body=body, max_steps=max_steps, tc_estimate=tc_est, contact=contact)
    return batch, info


def _chunk(batch: ImpactBatch, sl) -> ImpactBatch:
    return dataclasses.replace(batch, output_vec=batch.output_vec[sl], input_vec=batch.input_vec[sl],
                               pos0=batch.pos0[sl], vel0=batch.vel0[sl], ball_velocity0=batch.ball_velocity0[sl],
                               damping_s_per_m=batch.damping_s_per_m[sl], step_s=batch.step_s[sl])


def _run_chunk(args):
    batch, max_steps = args
    return integrate(batch, max_steps=max_steps)


def integrate_all(batch: ImpactBatch, max_steps: int, *, workers=None, chunk=DEFAULT_CHUNK, progress=None):
    """Integrate a batch in chunks, over ``workers`` processes, with a progress bar.

    The processes are those of :func:`impact.timedomain.pool.run_in_pool`: forked, and
    killed with this process (SIGKILL, SIGTERM) rather than left waiting.

    Parameters
    ----------
    workers : int, optional
        Processes; default: up to 2 (the cores available) when the batch has
        at least :data:`PARALLEL_MIN_IMPACTS` impacts, else 1 (in process).
    chunk : int
        Impacts per chunk.
    progress : bool or None
        tqdm progress bar on stderr (None: only when stderr is a terminal).
    """
    from tqdm import tqdm

    n = batch.n
    slices = [slice(i, min(i + chunk, n)) for i in range(0, n, chunk)]
    if workers is None:
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
        workers = min(2, cores) if n >= PARALLEL_MIN_IMPACTS else 1
    bar = tqdm(total=n, unit="impact", desc="time-domain", disable=(None if progress is None else not progress),
               leave=False)
    parts = []
    try:
        if workers <= 1 or len(slices) <= 1:
            for sl in slices:
                parts.append(_run_chunk((_chunk(batch, sl), max_steps)))
                bar.update(sl.stop - sl.start)
        else:       # worker processes that die with this one (impact.timedomain.pool: why not Dask)
            parts = run_in_pool(_run_chunk, [(_chunk(batch, sl), max_steps) for sl in slices], workers,
                                on_result=lambda i, r: bar.update(slices[i].stop - slices[i].start))
    finally:
        bar.close()
    if not parts:
        return integrate(batch, max_steps=1)
    return {k: np.concatenate([p[k] for p in parts], axis=0) for k in parts[0]}


def outcomes(batch: ImpactBatch, res: dict, info: dict, stringbed) -> dict:
    """The physical quantities of integrated impacts (see the module docstring)."""

    m_b = batch.ball_mass_kg
    c = batch.output_vec
    v, v_r, U, mu = info["v"], info["v_r"], info["U"], info["mu"]
    tc = res["contact_time_s"]
    vb = res["ball_velocity_m_per_s"]
    vel, pos = res["vel"], res["pos"]
    P = m_b * (v - vb)
    v_point_rigid = np.einsum("ij,ij->i", c[:, :N_RIGID], vel[:, :N_RIGID])
    e_r = (v_point_rigid - vb) / U
    e_r_total = (np.einsum("ij,ij->i", c, vel) - vb) / U
    V_B = -vb
    e = (V_B - v_r) / U
    w2 = batch.stiffness_diag[N_RIGID:]
    q, qd = pos[:, N_RIGID:], vel[:, N_RIGID:]
    modal_e = 0.5 * (qd * qd + w2[None, :] * q * q)
    e1 = modal_e.sum(axis=1)
    law = LAWS[batch.law]
    e_h = res["hysteresis_energy_j"]
    # strain energy left in the bed when the strings let go of the ball first: lost to the ball, the bed's loss
    e_left = law.energy(np.nan_to_num(res["separation_deformation_m"]), **batch.params) if law.energy else 0.0 * e_h
    e2 = e_h + e_left
    dm = res["modal_damping_energy_j"]
    e0 = 0.5 * mu * U * U
    xmax = res["max_deformation_m"]
    f_el = law.force(xmax, **batch.params)
    _, d_ball, d_str = deformation(f_el, stringbed)
    # energy in and out (lab frame): nothing may be created
    mg = generalised_masses(info["body"], vel.shape[1] - N_RIGID)
    vel0 = batch.vel0
    e_in = 0.5 * m_b * v * v + 0.5 * np.einsum("ij,j,ij->i", vel0, mg, vel0)
    e_out = 0.5 * m_b * vb * vb + 0.5 * np.einsum("ij,j,ij->i", vel, mg, vel) + 0.5 * np.einsum("j,ij->i", w2, q * q)
    _check_energy(e_in, e_out, res["separated"])
    return {
        "ball_speed_m_per_s": v, "racket_speed_m_per_s": v_r, "approach_speed_m_per_s": U,
        "reduced_mass_kg": info["m_r"], "e_bg": info["e_bg"], "stiffness_n_per_m": np.pi ** 2 * mu / tc ** 2,
        "contact_time_s": tc, "mean_force_n": P / tc, "peak_force_n": res["peak_force_n"], "impulse_n_s": P,
        "deformation_m": xmax, "ball_deformation_m": d_ball, "string_deformation_m": d_str,
        "vibration_energy_j": e1, "string_bed_energy_j": e2, "cor": e_r, "rebound_power": e,
        "frame_energy_j": e1 + dm, "string_bed_hysteresis_energy_j": e_h, "string_bed_residual_energy_j": e_left,
        "energy_in_j": e_in, "energy_out_j": e_out,
        "ball_exit_speed_m_per_s": V_B, "twist_angle_rad": pos[:, 2],
        # intermediate
        "e0_j": e0, "modal_energy_j": modal_e, "modal_damping_energy_j": dm,
        "energy_balance_j": e0 * (1 - e_r ** 2) - e1 - e2 - dm, "twist_rate_rad_per_s": vel[:, 2],
        "cor_with_vibration": e_r_total, "damping_s_per_m": batch.damping_s_per_m, "step_s": batch.step_s, "n_steps": res["n_steps"].astype(float),
        "separated": res["separated"],
    }


INTERMEDIATE = ("e0_j", "modal_energy_j", "modal_damping_energy_j", "energy_balance_j", "twist_rate_rad_per_s",
                "cor_with_vibration", "damping_s_per_m", "step_s", "n_steps", "frame_energy_j",
                "string_bed_hysteresis_energy_j", "string_bed_residual_energy_j", "energy_in_j", "energy_out_j")
#: relative energy excess (E_out - E_in) / E_in the integration may show before it is refused (RK4 at 120
#: steps per contact balances energy to ~1e-8)
ENERGY_TOLERANCE = 1e-6


def _check_energy(e_in, e_out, separated):
    """Refuse a result that created energy: E_out <= E_in (1 + ENERGY_TOLERANCE) for every separated impact."""
    ok = ~separated | (e_out <= e_in * (1.0 + ENERGY_TOLERANCE))
    if not np.all(ok):
        i = int(np.flatnonzero(~ok)[0])
        raise ValidationError(f"the integration created energy: E_out {e_out[i]:.6g} J > E_in {e_in[i]:.6g} J (the "
                              f"step is too long for this contact law; raise steps_per_contact)",
                              place=f"time-domain impact {i}")


def predict_timedomain(racket, points, conditions: Conditions | None = None, *,
                       steps_per_contact: int = DEFAULT_STEPS_PER_CONTACT, workers=None, chunk: int = DEFAULT_CHUNK,
                       progress=None) -> Prediction:
    """Predict impacts by integrating the coupled ball-racket dynamics.

    Parameters
    ----------
    racket : modalid.data.RacketModel or path
        With /properties and /stringbed; without /modal the frame is rigid
        (flag ``rigid``).
    points : array_like (n, 2)
        Impact points (x, y) [m].
    conditions : impact.conditions.Conditions, optional
        Ball speed, racket speed or swing, grip.
    steps_per_contact : int
        RK4 steps per estimated contact time (120: energy to ~1e-8).
    workers, chunk, progress
        See :func:`integrate_all`.

    Returns
    -------
    impact.result.Prediction
        ``method="timedomain"``, the predictions columns (docs/formats.rst; module docstring) and
        ``intermediate``: ``e0_j``, ``modal_energy_j`` (n, n_modes),
        ``modal_damping_energy_j``, ``energy_balance_j`` (the integration's
        energy residual), ``twist_rate_rad_per_s``, ``cor_with_vibration``
        (the relative separation speed including the frame's vibration velocity
        at the impact point, over U), ``damping_s_per_m``
        (Hunt-Crossley c_h), ``step_s``, ``n_steps``, ``frame_energy_j`` (E1 + D),
        ``string_bed_hysteresis_energy_j`` and ``string_bed_residual_energy_j``
        (the two parts of E2), ``energy_in_j``, ``energy_out_j``, ``mode_shape_at_impact``,
        ``natural_frequency_hz``, ``on_face``.  Points that did not separate
        within 40 estimated contact times get NaN and the flag ``no_separation``.
    """

    conditions = Conditions() if conditions is None else conditions
    model = load_racket(racket)
    xy = _points(points)
    pred = timedomain_prediction(model, xy, conditions, steps_per_contact=steps_per_contact, workers=workers,
                                 chunk=chunk, progress=progress)
    return check_before_writing(pred, model)


def timedomain_prediction(model, xy, conditions: Conditions, *, steps_per_contact: int = DEFAULT_STEPS_PER_CONTACT,
                          workers=None, chunk: int = DEFAULT_CHUNK, progress=None) -> Prediction:
    """The time-domain method on a checked model and points (n, 2): :data:`impact.chain.PREDICTORS` ``"timedomain"``.

    The options as :func:`predict_timedomain`, which checks its inputs and then calls this.
    """
    batch, info = setup(model, xy, conditions, steps_per_contact)
    res = integrate_all(batch, info["max_steps"], workers=workers, chunk=chunk, progress=progress)
    out = outcomes(batch, res, info, model.stringbed)
    return _prediction(model, xy, conditions, info, out)


def _prediction(model, xy, cond, info, out) -> Prediction:
    n, on = len(xy), info["on"]
    sep = np.zeros(n, bool)
    sep[on] = out["separated"]

    def spread(a):
        a = np.asarray(a, dtype=float)
        full = np.full((n, *a.shape[1:]), np.nan)
        full[on] = a
        full[on & ~sep] = np.nan
        return full

    columns: dict[str, Any] = {"x_m": xy[:, 0].copy(), "y_m": xy[:, 1].copy()}
    for name in COLUMNS[2:-1]:
        columns[name] = spread(out[name])
    columns["ball_speed_m_per_s"][:] = cond.ball_speed_m_per_s
    inter = {k: spread(out[k]) for k in INTERMEDIATE}
    inter["mode_shape_at_impact"] = spread(info["phi"]) if info["phi"].shape[1] else np.zeros((n, 0))
    inter["natural_frequency_hz"] = np.array(info["freq"])
    inter["on_face"] = on
    in_range = np.ones(n, bool)
    in_range[on] = model.stringbed.in_tested_range(info["U"])
    flags = []
    for i in range(n):
        f = []
        if info["rigid"]:
            f.append("rigid")
        if on[i] and not in_range[i]:
            f.append("speed_outside_tested_range")
        if not on[i]:
            f.append("outside_face")
        elif not sep[i]:
            f.append("no_separation")
        flags.append(tuple(f))
    return Prediction(columns=columns, flags=tuple(flags), intermediate=inter, racket=model.name,
                      method="timedomain", conditions=cond)
