"""Time histories of single impacts: force, deformation and frame velocity
(the seed's Figs. 4 and 5, integrated) as CSV files and plots.

``impact predict RACKET.h5 --at X,Y ... --history DIR`` writes, for every
``--at`` point on the face, ``DIR/history_<k>.csv`` and ``DIR/history_<k>.png``:

``time_s``                     from first contact [s]
``force_n``                    contact force [N] (0 after separation)
``deformation_m``              ball + strings [m] (during contact)
``ball_velocity_m_per_s``      along z, the ball's incoming direction [m/s]
``frame_velocity_m_per_s``     the frame at the impact point, rigid body + modes,
                               same axis (a racket swung toward the ball starts
                               negative) [m/s]
``vibration_velocity_m_per_s`` the modes' part of it [m/s]
``approximate_force_n``        the approximate method's half-sine pulse [N]
``in_contact``                 1 during contact, 0 after

and, when the racket has modes, ``DIR/history_<k>_modes.csv``: the velocity
amplitude of every mode at every model point after the impact, integrated and
approximate (the seed's Fig. 5), drawn in the figure's last panel for mode 1.

During contact the samples are the integrator's steps (plus the separation
event); after separation the free motion is exact (rigid body at constant
velocity, each mode a damped free oscillation) on the same time step.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from modalid.errors import InputError

HISTORY_COLUMNS = ("time_s", "force_n", "deformation_m", "ball_velocity_m_per_s", "frame_velocity_m_per_s",
                   "vibration_velocity_m_per_s", "approximate_force_n", "in_contact")
DEFAULT_AFTER_S = 0.010


def _free_modes(q0, qd0, w, z, t):
    """Modal velocities q'(t) (nt, m) of the damped free vibration from (q0, q0') (m,) at times t (nt,).

    q(t) = exp(-s t) (q0 cos(w_d t) + B sin(w_d t)), s = zeta w, w_d = w sqrt(1 - zeta^2),
    B = (q0' + s q0) / w_d, so q'(t) = exp(-s t) (q0' cos(w_d t) - (s q0' + w^2 q0) / w_d sin(w_d t)).
    """
    wd = w * np.sqrt(1.0 - z * z)
    s = z * w
    tt = t[:, None]
    return np.exp(-s * tt) * (qd0 * np.cos(wd * tt) - (s * qd0 + w * w * q0) / wd * np.sin(wd * tt))


def _mode_amplitudes(modal, res, approx, i, w):
    """Velocity amplitude of each mode at the model points after impact i, both methods (the seed's Fig. 5).

    Time domain: mode k rings at the modal velocity amplitude
    a_k = sqrt(q_k'^2 + w_k^2 q_k^2) at separation, so point i vibrates at
    phi_ik a_k (signed by phi_jk, the direction of the modal impulse).
    Approximate: V_ik = phi_ik phi_jk |S(f_k)| (docs/equations.rst §6).
    """
    from impact.timedomain.model import N_RIGID
    q, qd = res["pos"][i, N_RIGID:], res["vel"][i, N_RIGID:]
    a = np.sqrt(qd * qd + (w * q) ** 2)
    phi_j = np.asarray(approx["mode_shape_at_impact"][i], dtype=float)
    S = np.asarray(approx["spectrum_n_s"][i], dtype=float)
    shapes = np.asarray(modal.mode_shape, dtype=float)
    return {"point_id": list(modal.point_id), "point_xy_m": np.asarray(modal.point_xy_m, dtype=float),
            "point_region": list(modal.point_region), "frequency_hz": np.asarray(modal.natural_frequency_hz),
            "timedomain_m_per_s": shapes * (np.sign(phi_j) * a)[None, :],
            "approximate_m_per_s": shapes * (phi_j * S)[None, :]}


def mode_table(modes):
    """The mode amplitudes of one impact as a DataFrame, one row a (model point, mode)."""
    import pandas as pd
    n_pts, n_modes = modes["timedomain_m_per_s"].shape
    return pd.DataFrame({
        "point_id": np.repeat(modes["point_id"], n_modes), "x_m": np.repeat(modes["point_xy_m"][:, 0], n_modes),
        "y_m": np.repeat(modes["point_xy_m"][:, 1], n_modes), "region": np.repeat(modes["point_region"], n_modes),
        "mode": np.tile(np.arange(1, n_modes + 1), n_pts), "frequency_hz": np.tile(modes["frequency_hz"], n_pts),
        "velocity_amplitude_timedomain_m_per_s": modes["timedomain_m_per_s"].ravel(),
        "velocity_amplitude_approximate_m_per_s": modes["approximate_m_per_s"].ravel()})


def impact_histories(racket, points, conditions, after_s=DEFAULT_AFTER_S):
    """Histories of the impacts at ``points`` (on the face) under ``conditions``.

    Returns
    -------
    list of dict
        One per point on the face (points outside it are skipped with a
        warning): the :data:`HISTORY_COLUMNS` arrays plus ``x_m``, ``y_m``,
        ``contact_time_s``, ``approximate_contact_time_s`` and ``index`` (the
        point's position in ``points``).
    """
    from impact.approximate import predict as approximate_prediction
    from impact.racket import load_racket
    from impact.timedomain.integrate import integrate
    from impact.timedomain.model import N_RIGID
    from impact.timedomain.predict import setup

    model = load_racket(racket)
    xy = np.asarray(points, dtype=float).reshape(-1, 2)
    on = model.properties.on_face(xy[:, 0], xy[:, 1])
    if not np.any(on):
        raise InputError("no point lies on the face: no impact history", place="option --history")
    if not np.all(on):
        import warnings
        bad = ", ".join(f"{x:g},{y:g}" for x, y in xy[~on])
        warnings.warn(f"no impact history for point(s) outside the face: {bad}", stacklevel=2)
    index = np.flatnonzero(on)
    xy = xy[on]
    cond = dataclasses.replace(conditions, method="timedomain")
    batch, info = setup(model, xy, cond)
    res = integrate(batch, record=True, max_steps=info["max_steps"])
    approx = approximate_prediction(model, xy, dataclasses.replace(conditions, method="approximate"))
    w = np.sqrt(batch.stiffness_diag[N_RIGID:])
    z = batch.damping_diag[N_RIGID:] / np.where(w > 0, 2 * w, 1.0)
    out = []
    for i, h in enumerate(res["history"]):
        tc = float(res["contact_time_s"][i])
        c = batch.output_vec[i]
        t = list(h["time_s"])
        F, x = list(h["force_n"]), list(h["deformation_m"])
        ub, wv, wm = list(h["ball_velocity_m_per_s"]), list(h["point_velocity_m_per_s"]), \
            list(h["modal_point_velocity_m_per_s"])
        if np.isfinite(tc):   # the separation sample, then the free motion
            vel = res["vel"][i]
            t.append(tc), F.append(0.0), x.append(0.0), ub.append(res["ball_velocity_m_per_s"][i])
            wv.append(float(c @ vel)), wm.append(float(c[N_RIGID:] @ vel[N_RIGID:]))
            n_in = len(t)
            dt = float(batch.step_s[i])
            tf = dt * np.arange(1, int(np.ceil(after_s / dt)) + 1)
            q0, qd0 = res["pos"][i, N_RIGID:], vel[N_RIGID:]
            qd = _free_modes(q0, qd0, w, z, tf) if len(w) else np.zeros((len(tf), 0))
            v_rigid = float(c[:N_RIGID] @ vel[:N_RIGID])
            vib = qd @ c[N_RIGID:]
            t += list(tc + tf)
            F += [0.0] * len(tf)
            x += [np.nan] * len(tf)
            ub += [float(res["ball_velocity_m_per_s"][i])] * len(tf)
            wv += list(v_rigid + vib)
            wm += list(vib)
        else:
            n_in = len(t)
        t = np.asarray(t)
        modes = _mode_amplitudes(model.modal, res, approx, i, w) if len(w) else None
        fa, ta = float(approx["peak_force_n"][i]), float(approx["contact_time_s"][i])
        half = np.where((t >= 0) & (t <= ta), fa * np.sin(np.pi * np.clip(t, 0, ta) / ta), 0.0)
        out.append({"time_s": t, "force_n": np.asarray(F), "deformation_m": np.asarray(x),
                    "ball_velocity_m_per_s": np.asarray(ub), "frame_velocity_m_per_s": np.asarray(wv),
                    "vibration_velocity_m_per_s": np.asarray(wm), "approximate_force_n": half,
                    "in_contact": (np.arange(len(t)) < n_in).astype(int), "x_m": float(xy[i, 0]),
                    "y_m": float(xy[i, 1]), "contact_time_s": tc, "approximate_contact_time_s": ta,
                    "index": int(index[i]), "modes": modes})
    return out
