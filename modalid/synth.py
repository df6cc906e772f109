"""FRF kinds, their conversion, and FRF synthesis from modal parameters (one place for each).

Notes
-----
e^{+i w t} convention, ``s = i w``.  Real (normal) modes, receptance:

    H_ij(w) = sum_k phi_ik phi_jk / (w_k^2 - w^2 + 2 i zeta_k w_k w)
              - LR_ij / w^2 + UR_ij

with the lower residual ``LR`` [1/kg] (mass line of the rigid-body modes below
the band, positive at a driving point) and the upper residual ``UR`` [m/N]
(flexibility of the modes above it).  Complex pole-residue form:

    H_ij(w) = sum_k A_ijk / (i w - lambda_k) + conj(A_ijk) / (i w - conj(lambda_k))

with ``lambda_k = -zeta_k w_k + i w_dk``; for real modes
``A_ijk = phi_ik phi_jk / (2 i w_dk)``.  Mobility and accelerance multiply the
receptance by ``(i w)`` and ``(i w)^2``.
"""
from __future__ import annotations

import numpy as np

from modalid.errors import ValidationError

#: the FRF kinds: displacement, velocity and acceleration per force
FRF_KINDS = ("receptance", "mobility", "accelerance")
#: d in (i w)^d, the factor from a receptance to each kind (e^{+i w t}: d/dt -> i w)
KIND_POWER = {"receptance": 0, "mobility": 1, "accelerance": 2}


def _power(kind) -> int:
    try:
        return KIND_POWER[kind]
    except (KeyError, TypeError):
        raise ValidationError(f"FRF kind must be one of {FRF_KINDS}, got {kind!r}", place="argument 'kind'") from None


def kind_factor(omega_rad_per_s, kind):
    """(i w)^d converting a receptance into ``kind`` (d = 0, 1, 2)."""
    return (1j * np.asarray(omega_rad_per_s, dtype=float)) ** _power(kind)


def convert_frf(frf, frequency_hz, from_kind: str, to_kind: str):
    """Convert between receptance [m/N], mobility [m/s/N] and accelerance [m/s^2/N].

    H_to = H_from (i w)^(p_to - p_from), p = 0, 1, 2 for receptance, mobility,
    accelerance (e^{+i w t}: d/dt -> i w).  The first axis of ``frf`` is frequency.

    Raises
    ------
    ValidationError  unknown kind, or f = 0 where a division by i w is needed.
    """
    p = _power(to_kind) - _power(from_kind)
    iw = 2j * np.pi * np.asarray(frequency_hz, float)
    if p < 0 and np.any(iw == 0):
        raise ValidationError(f"cannot convert {from_kind} to {to_kind} at 0 Hz", place="field 'frequency_hz'")
    frf = np.asarray(frf, complex)
    return frf * (iw ** p).reshape((-1,) + (1,) * (frf.ndim - 1))


def poles_from_modal(natural_frequency_hz, damping_ratio):
    """lambda_k = -zeta w_k + i w_k sqrt(1 - zeta^2) [rad/s]."""
    w = 2 * np.pi * np.asarray(natural_frequency_hz, dtype=float)
    z = np.asarray(damping_ratio, dtype=float)
    return -z * w + 1j * w * np.sqrt(1 - z ** 2)


def modal_from_poles(poles):
    """(natural frequency [Hz], damping ratio [-]) of poles [rad/s]."""
    p = np.asarray(poles, dtype=complex)
    w = np.abs(p)
    return w / (2 * np.pi), -p.real / w


def synthesize_real(frequency_hz, natural_frequency_hz, damping_ratio, shape_out, shape_in, kind="receptance",
                    lower_residual=None, upper_residual=None):
    """FRFs of real modes.

    Parameters
    ----------
    frequency_hz : ndarray (n_freq,)            [Hz]
    natural_frequency_hz, damping_ratio : ndarray (n_modes,)   [Hz], [-]
    shape_out : ndarray (n_outputs, n_modes)    phi at the output points [1/sqrt(kg)]
    shape_in : ndarray (n_inputs, n_modes)      phi at the input points [1/sqrt(kg)]
    kind : str                                  "receptance", "mobility" or "accelerance"
    lower_residual : ndarray (n_outputs, n_inputs), optional   LR [1/kg]
    upper_residual : ndarray (n_outputs, n_inputs), optional   UR [m/N]

    Returns
    -------
    ndarray complex (n_freq, n_outputs, n_inputs)   in the SI unit of ``kind``
    """
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    wk = 2 * np.pi * np.asarray(natural_frequency_hz, dtype=float)
    z = np.asarray(damping_ratio, dtype=float)
    den = wk[None, :] ** 2 - w[:, None] ** 2 + 2j * z[None, :] * wk[None, :] * w[:, None]   # (nf, m)
    H = np.einsum("fm,om,im->foi", 1.0 / den, np.asarray(shape_out, float), np.asarray(shape_in, float))
    H = H + _residual_terms(w, lower_residual, upper_residual, H.shape[1:])
    return H * kind_factor(w, kind)[:, None, None]


def synthesize_poles(frequency_hz, poles, residues, kind="receptance", lower_residual=None, upper_residual=None):
    """FRFs of complex poles and residues.

    Parameters
    ----------
    frequency_hz : ndarray (n_freq,)           [Hz]
    poles : ndarray complex (n_modes,)         lambda_k, upper half plane [rad/s]
    residues : ndarray complex (n_outputs, n_inputs, n_modes)   A_ijk of the receptance [m/N rad/s]
    kind, lower_residual, upper_residual : as :func:`synthesize_real`

    Returns
    -------
    ndarray complex (n_freq, n_outputs, n_inputs)
    """
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    lam = np.asarray(poles, dtype=complex)
    A = np.asarray(residues, dtype=complex)
    s = 1j * w[:, None]
    b1 = 1.0 / (s - lam[None, :])
    b2 = 1.0 / (s - np.conj(lam)[None, :])
    H = np.einsum("fm,oim->foi", b1, A) + np.einsum("fm,oim->foi", b2, np.conj(A))
    H = H + _residual_terms(w, lower_residual, upper_residual, A.shape[:2])
    return H * kind_factor(w, kind)[:, None, None]


def _residual_terms(w, lower, upper, shape):
    out = np.zeros((w.size,) + tuple(shape), dtype=complex)
    with np.errstate(divide="ignore"):
        if lower is not None:
            out = out - np.asarray(lower)[None] / (w[:, None, None] ** 2)
    if upper is not None:
        out = out + np.asarray(upper)[None]
    return out

