"""Hammer-test records synthesised from a known modal model (truth for tests).

A freely suspended racket hit by an impact hammer responds with its rigid-body
motion (the "mass line") plus its flexible modes.  This module computes the
force and response time histories of such a test *exactly* (closed-form
convolution of the modal impulse responses with a half-sine force pulse; no
FFT, no wrap-around, no discretisation error) and the exact FRF of the same
truth, so that estimators can be checked against it.

Functions
---------
rigid_body_accelerance  the mass line r_ij = 1/M + (x_i-x_G)(x_j-x_G)/I_GY + y_i y_j/I_GX [1/kg]
exact_frf               H_ij(f) of the truth (receptance, mobility or accelerance)
simulate_hit            one blow -> :class:`modalid.io.records.Hit`
simulate_campaign       a roving-hammer test: every point hit n times, with faults
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from modalid.data import ModalModel
from modalid.data import RigidBody  # noqa: F401  (re-exported: simulate takes one)
from modalid.errors import ValidationError
from modalid.io.records import RESPONSE_KINDS, Hit
from modalid.synth import FRF_KINDS, KIND_POWER


def rigid_body_accelerance(rigid: RigidBody | None, xy_out, xy_in) -> np.ndarray:
    """Rigid-body (mass-line) accelerance r_ij of a free racket [1/kg = m/s^2/N].

    Parameters
    ----------
    rigid : RigidBody or None      None gives zeros (no rigid-body motion)
    xy_out : array (n_out, 2)      response points (x, y) [m]
    xy_in : array (n_in, 2)        excitation points (x, y) [m]

    Returns
    -------
    ndarray (n_out, n_in)

    Notes
    -----
    A force F along z at j gives the rigid body a translation F/M, a pitch
    rotation F (x_j - x_G)/I_GY about y and a roll F y_j/I_GX about x, so the
    acceleration along z at i is r_ij F with

    .. math:: r_{ij} = 1/M + (x_i - x_G)(x_j - x_G)/I_{GY} + y_i y_j / I_{GX}

    and the rigid receptance is -r_ij / w^2 (the "mass line").
    """
    xo = np.atleast_2d(np.asarray(xy_out, float))
    xi = np.atleast_2d(np.asarray(xy_in, float))
    if rigid is None:
        return np.zeros((xo.shape[0], xi.shape[0]))
    dx_o = xo[:, 0] - rigid.cg_from_butt_m
    dx_i = xi[:, 0] - rigid.cg_from_butt_m
    return (1.0 / rigid.mass_kg + np.outer(dx_o, dx_i) / rigid.inertia_cg_kg_m2
            + np.outer(xo[:, 1], xi[:, 1]) / rigid.inertia_long_axis_kg_m2)


def _index(modal: ModalModel, ids) -> np.ndarray:
    where = {p: i for i, p in enumerate(modal.point_id)}
    missing = [p for p in ids if p not in where]
    if missing:
        raise ValidationError(f"point {missing[0]!r} is not in the modal truth", place="field 'point_id'")
    return np.array([where[p] for p in ids], dtype=int)


def exact_frf(modal: ModalModel, rigid: RigidBody | None, output_point_id: Sequence[str],
              input_point_id: Sequence[str], frequency_hz, kind: str = "accelerance",
              exp_window_tau_s: float = 0.0) -> np.ndarray:
    """Exact FRF of the truth, e^{+i w t} convention.

    Parameters
    ----------
    modal : ModalModel          flexible modes (mass-normalised shapes [1/sqrt(kg)])
    rigid : RigidBody or None   rigid-body motion of the free racket
    output_point_id, input_point_id : sequence of str
    frequency_hz : array (n_freq,)  [Hz]
    kind : "receptance" [m/N] | "mobility" [m/s/N] | "accelerance" [m/s^2/N]
    exp_window_tau_s : float    when > 0, the FRF that an exponential window
                                exp(-t/tau) on force and response gives (the
                                transform of h(t) exp(-t/tau))

    Returns
    -------
    ndarray complex (n_freq, n_outputs, n_inputs)

    Notes
    -----
    Without window

    .. math:: H_{ij}(\\omega) = \\sum_k \\frac{\\phi_{ik}\\phi_{jk}}{\\omega_k^2 - \\omega^2
              + 2 i \\zeta_k \\omega_k \\omega} - \\frac{r_{ij}}{\\omega^2},

    mobility = i w H, accelerance = -w^2 H.  In pole-residue form, with
    lam_k = -zeta_k w_k + i w_dk, R_k = 1/(2 i w_dk) and s = 1/tau (0 without window),
    lam'_k = lam_k - s:

    receptance  sum_k phi phi [R/(i w - lam') + c.c.] + r/(i w + s)^2
    mobility    sum_k phi phi [R lam/(i w - lam') + c.c.] + r/(i w + s)
    accelerance sum_k phi phi [1 + R lam^2/(i w - lam') + c.c.] + r

    At f = 0 without window the rigid term makes receptance and mobility infinite.
    """
    if kind not in FRF_KINDS:
        raise ValidationError(f"must be one of {FRF_KINDS}", place="argument 'kind'")
    io, ii = _index(modal, output_point_id), _index(modal, input_point_id)
    w = 2 * np.pi * np.asarray(frequency_hz, float)
    wk = 2 * np.pi * modal.natural_frequency_hz
    zk = modal.damping_ratio
    wd = wk * np.sqrt(1 - zk ** 2)
    lam = -zk * wk + 1j * wd
    res = 1.0 / (2j * wd)
    sig = 1.0 / exp_window_tau_s if exp_window_tau_s > 0 else 0.0
    power = KIND_POWER[kind]
    iw = 1j * w[:, None]
    num = res * lam ** power
    g = num / (iw - (lam - sig)) + np.conj(num) / (iw - (np.conj(lam) - sig))       # (f, k)
    if kind == "accelerance":
        g = g + 1.0
    phi_o, phi_i = modal.mode_shape[io], modal.mode_shape[ii]
    out = np.einsum("fk,ok,ik->foi", g, phi_o, phi_i)
    r = rigid_body_accelerance(rigid, modal.point_xy_m[io], modal.point_xy_m[ii])
    with np.errstate(divide="ignore", invalid="ignore"):
        rig = (1.0 / (1j * w + sig) ** (2 - power)) if power < 2 else np.ones_like(w, dtype=complex)
    return out + rig[:, None, None] * r[None]


# --------------------------------------------------------------------------- time domain


@dataclass(frozen=True)
class Fault:
    """A fault injected into a simulated hit.

    Attributes
    ----------
    double_hit_delay_s : float or None   a second pulse this long after the first [s]
    double_hit_ratio : float             its amplitude relative to the first
    clip_fraction : float or None        the channel saturates at this fraction of its peak
    clip_channel : "response" | "force"  which channel clips (accelerometer overload by default)
    weak_factor : float or None          the pulse amplitude is multiplied by this (too weak a hit)
    """

    double_hit_delay_s: float | None = None
    double_hit_ratio: float = 0.5
    clip_fraction: float | None = None
    clip_channel: str = "response"
    weak_factor: float | None = None

    @property
    def name(self) -> str:
        parts = []
        if self.double_hit_delay_s is not None:
            parts.append("double hit")
        if self.clip_fraction is not None:
            parts.append("clipping")
        if self.weak_factor is not None:
            parts.append("weak")
        return "+".join(parts)


def _half_sine_convolution(t, lam, t0, width):
    """I(t) = int_{t0}^{min(t, t0+width)} sin(Omega (tau - t0)) exp(lam (t - tau)) dtau, 0 for t < t0.

    t (n,), lam (m,) complex -> (n, m) complex.  Closed form of the antiderivative
    exp(-lam s)(-lam sin(Omega s) - Omega cos(Omega s)) / (lam^2 + Omega^2).
    """
    om = np.pi / width
    s = np.asarray(t, float)[:, None] - t0           # time since pulse start
    lam = np.asarray(lam, complex)[None, :]
    u = np.clip(s, 0.0, width)                       # upper limit of the integral (in pulse time)
    den = lam ** 2 + om ** 2
    with np.errstate(over="ignore", invalid="ignore"):
        val = (np.exp(lam * (s - u)) * (-lam * np.sin(om * u) - om * np.cos(om * u)) + om * np.exp(lam * s)) / den
    return np.where(s > 0, val, 0.0)


def _half_sine(t, t0, width, amplitude):
    s = np.asarray(t, float) - t0
    return np.where((s >= 0) & (s <= width), amplitude * np.sin(np.pi * np.clip(s, 0, width) / width), 0.0)


def _half_sine_integral(t, t0, width, amplitude, order):
    """First (order 1) or second (order 2) time integral of a half-sine pulse."""
    om = np.pi / width
    s = np.asarray(t, float) - t0
    u = np.clip(s, 0.0, width)
    if order == 1:
        return amplitude * (1 - np.cos(om * u)) / om
    # second integral: within the pulse A (u/om - sin(om u)/om^2); after it the velocity 2A/om persists
    inside = amplitude * (u / om - np.sin(om * u) / om ** 2)
    return inside + (2 * amplitude / om) * np.maximum(s - width, 0.0)


def simulate_hit(modal: ModalModel, rigid: RigidBody | None, input_point_id: str, output_point_id: Sequence[str],
                 *, sample_rate_hz: float = 16384.0, n_samples: int = 16384, pulse_width_s: float = 0.3e-3,
                 pulse_amplitude_n: float = 200.0, pretrigger_s: float = 0.01,
                 response_kind: str = "acceleration", force_noise_n: float = 0.0, response_noise: float = 0.0,
                 fault: Fault | None = None, seed=None, hit: int = 1) -> Hit:
    """Force and response records of one hammer blow, computed exactly.

    Parameters
    ----------
    modal : ModalModel               flexible modes (mass-normalised shapes)
    rigid : RigidBody or None        rigid-body motion of the free racket (mass line)
    input_point_id : str             point hit (+z)
    output_point_id : sequence of str  sensor points (+z)
    sample_rate_hz : float           [Hz]
    n_samples : int                  record length in samples
    pulse_width_s : float            duration of the half-sine force pulse [s]
    pulse_amplitude_n : float        its peak [N]
    pretrigger_s : float             time of the pulse start after the first sample [s]
    response_kind : "acceleration" | "velocity" | "displacement"
    force_noise_n : float            std of white noise added to the force [N]
    response_noise : float           std of white noise added to the responses (SI unit of the kind)
    fault : Fault, optional          double hit, clipping, weak hit
    seed : int or numpy.random.Generator, optional   seeds the noise
    hit : int                        hit number stored in the record

    Returns
    -------
    Hit  (``label`` names the injected fault, "" for a clean hit)

    Notes
    -----
    Mode k (unit modal mass, w_k, zeta_k) has the impulse response
    h_k(t) = 2 Re(R e^{lam t}), R = 1/(2 i w_dk), lam = -zeta_k w_k + i w_dk.
    The displacement at i for force F at j is
    sum_k phi_ik phi_jk (h_k * F)(t) + rigid part; velocity uses lam R, acceleration
    lam^2 R plus the direct term h_k'(0) F(t) = F(t).  For a half-sine F the
    convolution has a closed form (:func:`_half_sine_convolution`), so the records
    are exact samples of the continuous response.  The rigid part is r_ij F(t) for
    acceleration and r_ij times the first / second integral of F otherwise.
    """
    if response_kind not in RESPONSE_KINDS:
        raise ValidationError(f"must be one of {RESPONSE_KINDS}", place="argument 'response_kind'")
    outs = tuple(str(p) for p in output_point_id)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    fault = fault or Fault()
    t = np.arange(int(n_samples)) / float(sample_rate_hz)
    amp = pulse_amplitude_n * (fault.weak_factor if fault.weak_factor is not None else 1.0)
    pulses = [(pretrigger_s, amp)]
    if fault.double_hit_delay_s is not None:
        pulses.append((pretrigger_s + fault.double_hit_delay_s, amp * fault.double_hit_ratio))

    io, (ij,) = _index(modal, outs), _index(modal, [input_point_id])
    wk = 2 * np.pi * modal.natural_frequency_hz
    zk = modal.damping_ratio
    wd = wk * np.sqrt(1 - zk ** 2)
    lam = -zk * wk + 1j * wd
    res = 1.0 / (2j * wd)
    power = {"displacement": 0, "velocity": 1, "acceleration": 2}[response_kind]
    coef = res * lam ** power                                      # (k,)
    part = modal.mode_shape[io] * modal.mode_shape[ij][None, :]    # (o, k)
    r = rigid_body_accelerance(rigid, modal.point_xy_m[io], modal.point_xy_m[[ij]])[:, 0]   # (o,)

    force = np.zeros_like(t)
    resp = np.zeros((t.size, len(outs)))
    for t0, a in pulses:
        f = _half_sine(t, t0, pulse_width_s, a)
        force += f
        conv = a * _half_sine_convolution(t, lam, t0, pulse_width_s)      # (n, k)
        modal_term = 2 * np.real(conv * coef[None, :])                     # (n, k)
        resp += modal_term @ part.T
        if response_kind == "acceleration":
            resp += f[:, None] * (part.sum(axis=1) + r)[None, :]
        else:
            resp += _half_sine_integral(t, t0, pulse_width_s, a, 2 - power)[:, None] * r[None, :]

    if force_noise_n:
        force = force + rng.normal(0.0, force_noise_n, force.shape)
    if response_noise:
        resp = resp + rng.normal(0.0, response_noise, resp.shape)
    if fault.clip_fraction is not None:
        if fault.clip_channel == "force":
            lim = fault.clip_fraction * np.max(np.abs(force))
            force = np.clip(force, -lim, lim)
        else:
            lim = fault.clip_fraction * np.max(np.abs(resp))
            resp = np.clip(resp, -lim, lim)
    return Hit(input_point_id=input_point_id, hit=hit, sample_rate_hz=sample_rate_hz, force_n=force,
               response=resp, output_point_id=outs, response_kind=response_kind, source="simulated",
               label=fault.name)


def simulate_campaign(modal: ModalModel, rigid: RigidBody | None, input_point_id: Sequence[str],
                      output_point_id: Sequence[str], hits_per_point: int = 5,
                      faults: Mapping[tuple[str, int], Fault] | None = None, seed=0, **kwargs) -> list[Hit]:
    """A roving-hammer test: every input point hit ``hits_per_point`` times.

    Parameters
    ----------
    modal, rigid : the truth (see :func:`simulate_hit`)
    input_point_id : sequence of str        points hit, in test order
    output_point_id : sequence of str       fixed sensor point(s)
    hits_per_point : int
    faults : dict (point id, hit number) -> Fault, optional   hits to spoil
    seed : int                              one seed for the whole campaign
    **kwargs : passed to :func:`simulate_hit` (sample rate, record length, noise, ...)

    Returns
    -------
    list of Hit, point by point, hit 1..n at each.
    """
    rng = np.random.default_rng(seed)
    faults = dict(faults or {})
    hits = []
    for p in input_point_id:
        for h in range(1, hits_per_point + 1):
            hits.append(simulate_hit(modal, rigid, p, output_point_id, fault=faults.get((str(p), h)),
                                     seed=rng, hit=h, **kwargs))
    return hits
