"""The identified modes as a python-control state-space model, driven by the
half-sine impact force: the frame's vibration time history (the seed's Fig. 5).

Model (modal coordinates q_k, mass-normalised shapes phi):

    q_k'' + 2 zeta_k w_k q_k' + w_k^2 q_k = phi_jk F(t)        (force at face point j)
    v_i(t) = sum_k phi_ik q_k'(t)                               (velocity at model point i)

State x = (q_1..q_n, q_1'..q_n'), one input (the force [N]), outputs the
velocities [m/s] at the chosen points.  ``control.forced_response`` integrates
it exactly for a piecewise-linear input (matrix exponential), so on a fine
time grid the free vibration after the pulse is the spectral result of
:mod:`impact.vibration`: for an undamped mode the velocity amplitude after
t = Tc is phi_ik phi_jk |S(f_k)| (tested).

References
----------
Y. Kawazoe (seed): "the racket vibrations can be simulated by applying the
impact force-time curve to the hitting portion on the string face of the
identified vibration model of the racket"; eq. 3; Fig. 5.
python-control 0.10, ``control.ss`` and ``control.forced_response``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from modalid.errors import InputError


def half_sine_force(time_s, peak_force_n, contact_time_s):
    """F(t) = F_max sin(pi t / Tc) on [0, Tc], 0 elsewhere [N] (seed eq. 3)."""
    t = np.asarray(time_s, dtype=float)
    on = (t >= 0) & (t <= contact_time_s)
    return np.where(on, peak_force_n * np.sin(np.pi * np.clip(t, 0.0, contact_time_s) / contact_time_s), 0.0)


def modal_state_space(frequency_hz, damping_ratio, shape_out, shape_in, output="velocity"):
    """A ``control.StateSpace`` of the modes: force at one point in, motion at points out.

    Parameters
    ----------
    frequency_hz : array_like (n_modes,)
        Undamped natural frequencies f_k [Hz].
    damping_ratio : array_like (n_modes,)
        zeta_k [-].
    shape_out : array_like (n_out, n_modes)
        phi_ik at the output points [1/sqrt(kg)].
    shape_in : array_like (n_modes,)
        phi_jk at the impact point [1/sqrt(kg)].
    output : "velocity" or "displacement"
        Outputs in m/s or m.

    Returns
    -------
    control.StateSpace
        2 n_modes states (q, q'), 1 input [N], n_out outputs.
    """
    import control

    w = 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)
    z = np.asarray(damping_ratio, dtype=float)
    n = w.size
    phi_o = np.asarray(shape_out, dtype=float).reshape(-1, n)
    phi_i = np.asarray(shape_in, dtype=float).reshape(n)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.diag(w * w), -np.diag(2.0 * z * w)]])
    B = np.concatenate([np.zeros(n), phi_i])[:, None]
    zero = np.zeros_like(phi_o)
    if output == "velocity":
        C = np.hstack([zero, phi_o])
    elif output == "displacement":
        C = np.hstack([phi_o, zero])
    else:
        raise ValueError(f"output must be 'velocity' or 'displacement', got {output!r}")
    D = np.zeros((phi_o.shape[0], 1))
    return control.ss(A, B, C, D)


@dataclass(frozen=True, eq=False)
class VibrationResponse:
    """Time history of the frame's vibration after an impact.

    Attributes
    ----------
    time_s : ndarray (n_t,)
    force_n : ndarray (n_t,)                    the half-sine input
    velocity_m_per_s : ndarray (n_out, n_t)     at the output points
    modal_coordinate : ndarray (n_modes, n_t)   q_k [sqrt(kg) m]
    modal_velocity : ndarray (n_modes, n_t)     q_k' [sqrt(kg) m/s]
    frequency_hz, damping_ratio : ndarray (n_modes,)
    shape_out : ndarray (n_out, n_modes)
    contact_time_s : float
    """

    time_s: np.ndarray
    force_n: np.ndarray
    velocity_m_per_s: np.ndarray
    modal_coordinate: np.ndarray
    modal_velocity: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    shape_out: np.ndarray
    contact_time_s: float

    def modal_amplitude(self):
        """Velocity amplitude of each mode's vibration, per time [sqrt(kg) m/s] (n_modes, n_t).

        The invariant sqrt(q'^2 + w_k^2 q^2) of the free undamped oscillator: exact
        for zeta = 0 once the force is off; with light damping it decays about as
        exp(-zeta w_k t).
        """
        w = 2.0 * np.pi * self.frequency_hz[:, None]
        return np.sqrt(self.modal_velocity ** 2 + (w * self.modal_coordinate) ** 2)

    def point_amplitude_after_pulse(self):
        """|phi_ik| x modal amplitude at the first sample after Tc -> (n_out, n_modes) [m/s]."""
        i = int(np.searchsorted(self.time_s, self.contact_time_s))
        i = min(i, self.time_s.size - 1)
        return np.abs(self.shape_out) * self.modal_amplitude()[:, i][None, :]


def vibration_response(frequency_hz, damping_ratio, shape_out, shape_in, peak_force_n, contact_time_s,
                       duration_s=None, samples_per_period=200) -> VibrationResponse:
    """Simulate the modes' response to the half-sine pulse with ``control.forced_response``.

    Parameters
    ----------
    frequency_hz, damping_ratio : array_like (n_modes,)
    shape_out : array_like (n_out, n_modes)     phi at the output points [1/sqrt(kg)]
    shape_in : array_like (n_modes,)            phi_jk at the impact point [1/sqrt(kg)]
    peak_force_n : float                        F_max [N]
    contact_time_s : float                      Tc [s]
    duration_s : float, optional
        Simulated time (default: Tc plus 5 periods of the lowest mode).
    samples_per_period : int
        Time steps per period of the highest mode (and at least 400 over Tc).

    Returns
    -------
    VibrationResponse
    """
    import control

    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if duration_s is None:
        duration_s = contact_time_s + 5.0 / f.min()
    dt = min(1.0 / (f.max() * samples_per_period), contact_time_s / 400.0)
    n_t = int(np.ceil(duration_s / dt)) + 1
    t = np.arange(n_t) * dt
    F = half_sine_force(t, peak_force_n, contact_time_s)
    phi_o = np.asarray(shape_out, dtype=float).reshape(-1, f.size)
    sys_v = modal_state_space(f, damping_ratio, phi_o, shape_in, "velocity")
    res = control.forced_response(sys_v, timepts=t, inputs=F, return_states=True)
    x = np.asarray(res.states)
    n = f.size
    y = np.asarray(res.outputs).reshape(phi_o.shape[0], -1)
    return VibrationResponse(time_s=t, force_n=F, velocity_m_per_s=y, modal_coordinate=x[:n], modal_velocity=x[n:],
                             frequency_hz=f, damping_ratio=np.atleast_1d(np.asarray(damping_ratio, dtype=float)),
                             shape_out=phi_o, contact_time_s=float(contact_time_s))


def impact_vibration(prediction, modal, index=0, duration_s=None) -> VibrationResponse:
    """The vibration time history at a model's points for impact ``index`` of a Prediction.

    Parameters
    ----------
    prediction : impact.result.Prediction
        From :func:`impact.chain.predict` (approximate method).
    modal : modalid.data.ModalModel
        The racket's modes (outputs: all its points).
    index : int
        Which impact point.
    """
    phi_j = prediction.intermediate["mode_shape_at_impact"][index]
    if phi_j.size == 0 or not np.all(np.isfinite(phi_j)):
        why = "the racket is rigid (no modes)" if phi_j.size == 0 else "the point is outside the face"
        raise InputError(f"no vibration to simulate at impact {index}: {why}", place="impact_vibration")
    return vibration_response(modal.natural_frequency_hz, modal.damping_ratio, modal.mode_shape, phi_j,
                              float(prediction["peak_force_n"][index]), float(prediction["contact_time_s"][index]),
                              duration_s=duration_s)
