"""The pole set of an estimator run and the helpers the estimators share.

A :class:`PoleSet` holds, for every model order, the poles in the band
(e^{+i w t} convention, ``lambda = -zeta w_n + i w_d`` [rad/s], upper half
plane only) and one complex *vector* per pole (the estimated residue vector
``kron(psi_k, L_k)`` over outputs x inputs); see :mod:`modalid.identify.poles`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from modalid.errors import FitError

@dataclass(frozen=True, eq=False)
class PoleSet:
    """Poles of every model order of one estimator run.

    Attributes
    ----------
    method : str                        "plscf" or "lsce"
    band_hz : (float, float)            fitted band [Hz]
    orders : ndarray of int (n_orders,)  model order (pole pairs, sdypy-EMA's convention)
    poles : tuple of ndarray complex     per order, poles in the band with Im > 0 and
                                         Re < 0 [rad/s]
    vectors : tuple of ndarray complex   per order, (n_poles_i, n_outputs * n_inputs)
                                         residue-shape vectors (None for LSCE: filled
                                         on demand)
    n_outputs, n_inputs : int
    sample_time_s : float               dt of the z-domain model (z = exp(i w dt)) [s]
    """

    method: str
    band_hz: tuple
    orders: Any
    poles: tuple
    vectors: tuple
    n_outputs: int
    n_inputs: int
    sample_time_s: float = 0.0

    @property
    def frequency_hz(self) -> tuple:
        return tuple(np.abs(p) / (2 * np.pi) for p in self.poles)

    @property
    def damping_ratio(self) -> tuple:
        return tuple(-p.real / np.abs(p) for p in self.poles)


# --------------------------------------------------------------------------- helpers


def band_lines(frequency_hz, band_hz):
    """Indices of the frequency lines inside ``band_hz`` = (fmin, fmax) [Hz]."""
    f = np.asarray(frequency_hz, dtype=float)
    fmin, fmax = map(float, band_hz)
    if not (0 <= fmin < fmax):
        raise FitError(f"band {fmin:g}..{fmax:g} Hz is empty or negative", place="fit.band_hz")
    idx = np.flatnonzero((f >= fmin - 1e-9 * fmax) & (f <= fmax + 1e-9 * fmax) & (f > 0))
    if idx.size < 8:
        raise FitError(f"band {fmin:g}..{fmax:g} Hz holds {idx.size} frequency lines (need at least 8; "
                       f"data span {f[0]:g}..{f[-1]:g} Hz)", place="fit.band_hz")
    return idx


def _uniform_step(f):
    df = np.diff(f)
    step = float(np.median(df))
    if np.max(np.abs(df - step)) > 1e-6 * step:
        raise FitError("frequency lines are not uniformly spaced; pLSCF and LSCE need a uniform grid",
                       place="dataset frequency_hz")
    return step


def _exp_sums(x, f, df, L, lags):
    """sum_k x[..., k] exp(i 2 pi f_k dt m) for m in ``lags`` with dt = 1/(L df), by FFT.

    ``f_k = f_0 + k df``; the phase of f_0 is applied per lag.
    """
    n = x.shape[-1]
    q0 = f[0] / df
    q0i = int(round(q0))
    frac = q0 - q0i
    if abs(frac) < 1e-9:
        pad = np.zeros(x.shape[:-1] + (L,), dtype=complex)
        pos = (q0i + np.arange(n)) % L
        pad[..., pos] = x
        full = np.fft.ifft(pad, axis=-1) * L
        return full[..., np.asarray(lags) % L]
    pad = np.zeros(x.shape[:-1] + (L,), dtype=complex)
    pad[..., :n] = x
    full = np.fft.ifft(pad, axis=-1) * L
    lags = np.asarray(lags)
    return full[..., lags % L] * np.exp(2j * np.pi * f[0] / (L * df) * lags)


def _row_scaled(frf):
    """Scale each output row to unit RMS (pLSCF weighting); returns (n_freq, n_o, n_i)."""
    rms = np.sqrt(np.mean(np.abs(frf) ** 2, axis=(0, 2)))
    rms[rms == 0] = 1.0
    return frf / rms[None, :, None]


def _degrees(max_order, n_inputs):
    if max_order < 1:
        raise FitError(f"maximum order must be at least 1, got {max_order}", place="fit.max_order")
    p_max = int(math.ceil(2 * max_order / n_inputs))
    step = 2 if n_inputs == 1 else 1
    degrees = np.arange(step, p_max + 1, step)
    if degrees.size == 0:
        degrees = np.array([p_max])
    return degrees


def _disable(progress):
    """tqdm's ``disable`` for a progress option: True -> show, False -> hide, None -> only on a tty."""
    return None if progress is None else not progress


def _keep(lam, band_hz):
    f = np.abs(lam) / (2 * np.pi)
    ok = (lam.imag > 0) & (lam.real < 0) & (f >= band_hz[0]) & (f <= band_hz[1]) & np.isfinite(lam)
    return ok
