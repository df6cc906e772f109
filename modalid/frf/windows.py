"""Windows of impact testing: force window and exponential window.

The exponential window w(t) = exp(-(t - t_0)/tau), t_0 = the force onset, is
applied to the force *and* the response.  Then, exactly (for any t),

    (h * F)(t) w(t) = ((h w_0) * (F w))(t),   w_0(t) = exp(-t/tau),

so the estimated FRF is that of the impulse response h(t) exp(-t/tau): every pole
lambda_k moves to lambda_k - 1/tau, i.e. the window adds sigma = 1/tau [1/s] to
each mode's decay rate zeta_k w_k.  The FRF set stores tau
(``exponential_window_tau_s``) and the fit removes sigma (see
:func:`added_damping_ratio`).
"""
from __future__ import annotations

import numpy as np

from modalid.errors import InputError


def force_window(n_samples: int, sample_rate_hz: float, onset: int, length_s: float,
                 taper_fraction: float = 0.1, pre_samples: int = 2) -> np.ndarray:
    """Rectangular window around the force pulse, with half-cosine tapers.

    Parameters
    ----------
    n_samples : int
    sample_rate_hz : float       [Hz]
    onset : int                  sample index of the pulse onset
    length_s : float             window length after the onset [s]
    taper_fraction : float       taper length as a fraction of ``length_s`` (each side)
    pre_samples : int            samples kept before the onset (flat part starts there)

    Returns
    -------
    ndarray (n_samples,) in [0, 1]: 1 on [onset - pre, onset + L], cosine tapers
    of length taper_fraction L outside it, 0 elsewhere.
    """
    n_len = int(round(length_s * sample_rate_hz))
    n_tap = max(int(round(taper_fraction * n_len)), 1)
    i = np.arange(n_samples)
    a, b = onset - pre_samples, onset + n_len
    w = np.zeros(n_samples)
    w[(i >= a) & (i <= b)] = 1.0
    rise = (i >= a - n_tap) & (i < a)
    w[rise] = 0.5 * (1 - np.cos(np.pi * (i[rise] - (a - n_tap)) / n_tap))
    fall = (i > b) & (i <= b + n_tap)
    w[fall] = 0.5 * (1 + np.cos(np.pi * (i[fall] - b) / n_tap))
    return w


def exponential_window(n_samples: int, sample_rate_hz: float, onset: int, tau_s: float) -> np.ndarray:
    """w[n] = exp(-(n - onset)/(fs tau)) (tau <= 0: ones).

    Parameters
    ----------
    n_samples : int
    sample_rate_hz : float   [Hz]
    onset : int              the force onset (t_0)
    tau_s : float            time constant [s]
    """
    if tau_s <= 0:
        return np.ones(n_samples)
    return np.exp(-(np.arange(n_samples) - onset) / (sample_rate_hz * tau_s))


def added_damping_ratio(natural_frequency_hz, tau_s: float) -> np.ndarray:
    """Damping ratio an exponential window adds to a mode: sigma / w_k = 1/(tau 2 pi f_k).

    A fit that identifies zeta' subtracts this: zeta = zeta' - 1/(2 pi f tau)
    (exact for the decay rates: zeta w = zeta' w' - 1/tau with w_d unchanged).
    """
    f = np.asarray(natural_frequency_hz, float)
    if tau_s <= 0:
        return np.zeros_like(f)
    return 1.0 / (2 * np.pi * f * tau_s)


def validate_window_settings(force_window_s, exp_window_s, record_s: float, pulse_s: float) -> None:
    """Refuse window lengths that cannot work for these records."""
    if force_window_s is not None:
        if not np.isfinite(force_window_s) or force_window_s <= 0:
            raise InputError(f"must be positive, got {force_window_s}", place="frf.force_window_s")
        if force_window_s < pulse_s:
            raise InputError(f"{force_window_s:g} s is shorter than the force pulse ({pulse_s:.3g} s)",
                             place="frf.force_window_s")
        if force_window_s > record_s:
            raise InputError(f"{force_window_s:g} s is longer than the record ({record_s:.3g} s)",
                             place="frf.force_window_s")
    if exp_window_s is not None:
        if not np.isfinite(exp_window_s) or exp_window_s <= 0:
            raise InputError(f"must be positive, got {exp_window_s}", place="frf.exp_window_s")
        if exp_window_s < pulse_s:
            raise InputError(f"{exp_window_s:g} s is shorter than the force pulse ({pulse_s:.3g} s): the window "
                             f"would erase the response", place="frf.exp_window_s")
