"""Residues by least squares in the frequency domain (LSFD) and real mode shapes.

Notes
-----
For the selected poles ``lambda_k`` the measured FRFs of kind d (0 receptance,
1 mobility, 2 accelerance) are fitted, every FRF at once with one basis, by

    H_ij(w) = (i w)^d [ sum_k A_ijk / (i w - lambda_k) + conj(A_ijk) / (i w - conj(lambda_k))
                        - LR_ij / w^2 + UR_ij ]

with complex residues ``A_ijk`` and complex lower / upper residual terms
``LR_ij`` [1/kg] (the mass line of the rigid-body modes of a free-free test lies
below the band: for a free body of mass m the driving-point LR is 1/m) and
``UR_ij`` [m/N].  The problem is linear in the real and imaginary parts; the
columns are scaled to unit norm before the least-squares solve.

Real shapes, their mass normalisation and the scaling checks: :mod:`modalid.identify.scaling`.

The least squares are solved through the SVD of the column-scaled basis; the
standard errors of the residues of mode k follow from ``sigma_ijk^2 (B^T B)^{-1}``
with ``sigma_ijk^2`` the residual variance of FRF ij near the mode (lines within
``f_k +- max(3 zeta_k f_k, 5 df)``; residual energy over twice their number).

An exponential window ``exp(-t / tau)`` on the response multiplies every modal
decay by the same factor, so it moves every pole by ``-1/tau`` along the real
axis and leaves the residues unchanged: the true pole is
``lambda_k + sigma_w``, ``sigma_w = 1 / tau`` [1/s].

References
----------
W. Heylen, S. Lammens, P. Sas, *Modal Analysis Theory and Testing*, KU Leuven
(1997), ch. 3.4 (LSFD, residual terms) and 2.3 (exponential window).
D. J. Ewins, *Modal Testing*, 2nd ed., Research Studies Press (2000), 4.3, 6.6.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from modalid.errors import FitError
from modalid.identify.metrics import fit_error
from modalid.identify.scaling import RealModes, modal_residues, real_shapes  # noqa: F401  (re-exported)
from modalid.synth import kind_factor


@dataclass(frozen=True, eq=False)
class ResidueFit:
    """LSFD result.

    Attributes
    ----------
    frequency_hz : ndarray (n_freq,)      fitted lines [Hz]
    poles : ndarray complex (n_modes,)    poles used [rad/s]
    residues : ndarray complex (n_outputs, n_inputs, n_modes)   A_ijk of the receptance [m/(N s)]
    lower_residual : ndarray complex (n_outputs, n_inputs)     LR [1/kg]
    upper_residual : ndarray complex (n_outputs, n_inputs)     UR [m/N]
    kind : str                            FRF kind fitted
    synthesized : ndarray complex (n_freq, n_outputs, n_inputs) fitted FRFs (kind ``kind``)
    fit_error : ndarray (n_outputs, n_inputs)   relative squared error per FRF [-]
    residue_stderr : ndarray complex (n_outputs, n_inputs, n_modes)  standard errors of Re A + 1j Im A
    parameters : ndarray (n_parameters, n_outputs * n_inputs)   real parameters (Re A, Im A, LR, UR)
    normal_inverse : ndarray (n_parameters, n_parameters)   (B^T B)^{-1} of the real basis
    lower, upper : bool                   residual terms fitted
    """

    frequency_hz: Any
    poles: Any
    residues: Any
    lower_residual: Any
    upper_residual: Any
    kind: str
    synthesized: Any
    fit_error: Any
    residue_stderr: Any = None
    parameters: Any = None
    normal_inverse: Any = None
    lower: bool = True
    upper: bool = True


def _basis(w, poles, kind, lower, upper):
    """Complex basis (n_freq, n_real_params); column j multiplies real parameter j."""
    s = 1j * w[:, None]
    b1 = 1.0 / (s - poles[None, :])
    b2 = 1.0 / (s - np.conj(poles)[None, :])
    cols = [b1 + b2, 1j * (b1 - b2)]                 # Re A, Im A
    if lower:
        lw = -1.0 / w[:, None] ** 2
        cols += [lw, 1j * lw]
    if upper:
        one = np.ones((w.size, 1))
        cols += [one, 1j * one]
    B = np.hstack(cols)
    return B * kind_factor(w, kind)[:, None]


def lsfd(frequency_hz, frf, poles, kind, lower=True, upper=True) -> ResidueFit:
    """Least-squares residues and residual terms of all FRFs for given poles.

    Parameters
    ----------
    frequency_hz : ndarray (n_freq,)                        [Hz], all > 0
    frf : ndarray complex (n_freq, n_outputs, n_inputs)     measured FRFs of ``kind``
    poles : ndarray complex (n_modes,)                      upper-half-plane poles [rad/s]
    kind : str                                              FRF kind
    lower, upper : bool                                     fit the lower / upper residual

    Returns
    -------
    ResidueFit
    """
    f = np.asarray(frequency_hz, dtype=float)
    if np.any(f <= 0):
        raise FitError("LSFD needs frequency lines above 0 Hz", place="fit.band_hz")
    w = 2 * np.pi * f
    lam = np.asarray(poles, dtype=complex).ravel()
    H = np.asarray(frf, dtype=complex)
    nf, n_o, n_i = H.shape
    m = lam.size
    B = _basis(w, lam, kind, lower, upper)
    n_par = B.shape[1]
    if 2 * nf <= n_par:
        raise FitError(f"{nf} frequency lines cannot fit {m} modes and the residual terms",
                       place="fit.band_hz")
    Ab = np.vstack([B.real, B.imag])
    scale = np.linalg.norm(Ab, axis=0)
    scale[scale == 0] = 1.0
    Y = H.reshape(nf, n_o * n_i)
    Yb = np.vstack([Y.real, Y.imag])
    U, sv, Vt = np.linalg.svd(Ab / scale, full_matrices=False)
    keep = sv > sv[0] * max(Ab.shape) * np.finfo(float).eps
    inv_s = np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0)
    x = (Vt.T * inv_s) @ (U.T @ Yb)
    x = x / scale[:, None]
    Ginv = (Vt.T * inv_s ** 2) @ Vt / np.outer(scale, scale)      # (B^T B)^{-1} in the parameters' units
    synth = (B @ x).reshape(nf, n_o, n_i)
    A = (x[:m] + 1j * x[m:2 * m]).T.reshape(n_o, n_i, m)
    k = 2 * m
    LR = np.zeros((n_o, n_i), dtype=complex)
    UR = np.zeros((n_o, n_i), dtype=complex)
    if lower:
        LR = (x[k] + 1j * x[k + 1]).reshape(n_o, n_i)
        k += 2
    if upper:
        UR = (x[k] + 1j * x[k + 1]).reshape(n_o, n_i)
    e2 = np.abs(Y - synth.reshape(nf, -1)) ** 2                               # (nf, n_rhs)
    d = np.sqrt(np.maximum(np.diag(Ginv), 0.0))
    # residual variance of each FRF near each mode (lines within f_k +- max(3 zeta_k f_k, 5 df)): what
    # the data leave unexplained where the residue is determined (not the misfit of modes elsewhere)
    fk, zk = np.abs(lam) / (2 * np.pi), -lam.real / np.maximum(np.abs(lam), 1e-300)
    df = float(np.median(np.diff(f))) if nf > 1 else 0.0
    var = np.empty((m, n_o * n_i))
    for j in range(m):
        near = np.abs(f - fk[j]) <= max(3 * zk[j] * fk[j], 5 * df)
        var[j] = e2[near].sum(axis=0) / (2 * max(int(near.sum()), 1)) if near.any() else e2.sum(axis=0) / (2 * nf)
    se_A = ((np.sqrt(var) * d[:m, None]) + 1j * (np.sqrt(var) * d[m:2 * m, None])).T.reshape(n_o, n_i, m)
    return ResidueFit(f, lam, A, LR, UR, kind, synth, fit_error(H, synth, axis=0), se_A, x, Ginv,
                      bool(lower), bool(upper))


def remove_window_damping(poles, tau_s):
    """Poles without the damping of an exponential window exp(-t/tau): lambda + 1/tau [rad/s].

    ``tau_s`` = 0 means no window.  Raises FitError when a corrected pole would
    have negative damping (the window was not the one recorded).
    """
    lam = np.asarray(poles, dtype=complex)
    if not tau_s:
        return lam
    out = lam + 1.0 / float(tau_s)
    if np.any(out.real >= 0):
        f = np.abs(lam[out.real >= 0][0]) / (2 * np.pi)
        raise FitError(f"removing the exponential window's damping (1/tau = {1 / tau_s:.4g} 1/s) leaves the "
                       f"mode at {f:.2f} Hz with no damping; is exponential_window_tau_s right?",
                       place="attribute 'exponential_window_tau_s'")
    return out
