"""Refinement of the selected poles by nonlinear least squares on the FRFs (variable projection).

The pLSCF poles solve a *linearised* problem (the denominator weights the
error), so their damping carries a bias that noise and close neighbours make
large for a lightly damped mode.  Given those poles as the start, the poles
that minimise the LSFD residual itself,

.. math:: \\min_{\\lambda} \\; \\| Y - B(\\lambda)\\, x(\\lambda) \\|^2, \\qquad
          x(\\lambda) = B(\\lambda)^+ Y,

(every FRF, residues and residual terms eliminated: variable projection) are
found by Levenberg-Marquardt steps with Kaufman's Jacobian
``J_j = -P_perp (dB/d theta_j) x`` (``theta`` the real and imaginary parts of the
poles, ``P_perp`` the projector on the orthogonal complement of the basis).
A step is taken only when it lowers the residual; the refinement is dropped
for the whole set when a pole would leave its peak (moving by more than half
its half-power band) or lose its damping.

References
----------
G. H. Golub, V. Pereyra, "Separable nonlinear least squares: the variable
projection method and its applications", Inverse Problems 19 (2003) R1-R26.
L. Kaufman, "A variable projection method for solving separable nonlinear
least squares problems", BIT 15 (1975) 49-57.
"""
from __future__ import annotations

import numpy as np

from modalid.identify.residues import _basis
from modalid.synth import kind_factor


def _solve(Ab, Yb):
    """(x, residual, Q) of the column-scaled least squares Ab x = Yb."""
    scale = np.linalg.norm(Ab, axis=0)
    scale[scale == 0] = 1.0
    U, sv, Vt = np.linalg.svd(Ab / scale, full_matrices=False)
    keep = sv > sv[0] * max(Ab.shape) * np.finfo(float).eps
    Q = U[:, keep]
    c = Q.T @ Yb
    x = (Vt[keep].T / sv[keep]) @ c / scale[:, None]
    return x, Yb - Q @ c, Q


def refine_poles(frequency_hz, frf, poles, kind, lower=True, upper=True, max_iter=8, rtol=1e-6, free=None):
    """Poles minimising the LSFD residual, started from ``poles`` (see the module notes).

    Parameters
    ----------
    frequency_hz : ndarray (n_freq,)                       [Hz]
    frf : ndarray complex (n_freq, n_outputs, n_inputs)    FRFs of ``kind``
    poles : ndarray complex (n_modes,)                     start [rad/s]
    kind : str
    lower, upper : bool                                    residual terms
    max_iter : int                                         most Levenberg-Marquardt steps
    rtol : float                                           stop when the residual falls by less
    free : ndarray of bool (n_modes,), optional            poles to refine (the others stay fixed)

    Returns
    -------
    ndarray complex (n_modes,)   refined poles (the start when no step helped)
    """
    f = np.asarray(frequency_hz, float)
    w = 2 * np.pi * f
    lam0 = np.asarray(poles, dtype=complex).ravel()
    m = lam0.size
    if m == 0:
        return lam0
    H = np.asarray(frf, dtype=complex)
    nf = H.shape[0]
    Y = H.reshape(nf, -1)
    Yb = np.vstack([Y.real, Y.imag])
    s = 1j * w[:, None]
    kf = kind_factor(w, kind)[:, None]

    def evaluate(lam):
        B = _basis(w, lam, kind, lower, upper)
        x, r, Q = _solve(np.vstack([B.real, B.imag]), Yb)
        return x, r, Q, float(np.sum(r * r))

    lam = lam0.copy()
    x, r, Q, rss = evaluate(lam)
    free = np.ones(m, dtype=bool) if free is None else np.asarray(free, dtype=bool)
    if not free.any():
        return lam0
    mu = 1e-3
    for _ in range(max_iter):
        JtJ, g = _normal_equations(lam, x, r, Q, s, kf, m, nf, free)
        improved = done = False
        for _ in range(6):
            step = np.zeros(2 * m)
            fi = np.flatnonzero(np.repeat(free, 2))
            step[fi] = np.linalg.solve(JtJ + mu * np.diag(np.diag(JtJ)), g)
            trial = lam + step[0::2] + 1j * step[1::2]
            if np.any(trial.real >= 0) or np.any(trial.imag <= 0):
                mu *= 10
                continue
            xt, rt, Qt, rss_t = evaluate(trial)
            if rss_t < rss:
                done = (rss - rss_t) <= rtol * rss
                lam, x, r, Q, rss = trial, xt, rt, Qt, rss_t
                mu = max(mu / 10, 1e-9)
                improved = True
                break
            mu *= 10
        if not improved or done:
            break
    # keep the refinement only when every pole stays in its peak with positive damping
    fk0 = np.abs(lam0)
    half = np.maximum(-lam0.real, 1e-12)                           # zeta w: half-power half-band [rad/s]
    if np.any(np.abs(np.abs(lam) - fk0) > 0.5 * half + 1e-9 * fk0) or np.any(lam.real >= 0) \
            or np.any(np.abs(lam.real / lam0.real - 1) > 0.75):
        return lam0
    return lam


def _normal_equations(lam, x, r, Q, s, kf, m, nf, free):
    """J^T J and J^T r of the projected Jacobian (Kaufman), from its rank-2 structure.

    The derivative of the model with respect to the real or imaginary part
    of pole k is ``u(f) p^T + v(f) q^T`` (``u, v`` frequency functions,
    ``p, q`` the pole's real and imaginary residues over the FRFs), so every
    inner product factors into a frequency product and an FRF product: the
    Jacobian (n_params x n_freq x n_FRFs) is never formed.
    """
    d1 = kf / (s - lam[None, :]) ** 2
    d2 = kf / (s - np.conj(lam)[None, :]) ** 2
    a, b = d1 + d2, 1j * (d1 - d2)                          # (nf, m)
    xr, xi = x[:m].T, x[m:2 * m].T                           # (n_rhs, m)
    ks = np.flatnonzero(free)
    # parameters: (sigma_k, omega_k) for the free poles; sigma: u=a, p=xr, v=b, q=xi; omega: u=b, p=xr, v=-a, q=xi
    U = np.empty((nf, 2 * ks.size), dtype=complex)
    V = np.empty_like(U)
    Pp = np.empty((xr.shape[0], 2 * ks.size))
    Pq = np.empty_like(Pp)
    U[:, 0::2], U[:, 1::2] = a[:, ks], b[:, ks]
    V[:, 0::2], V[:, 1::2] = b[:, ks], -a[:, ks]
    Pp[:, 0::2], Pp[:, 1::2] = xr[:, ks], xr[:, ks]
    Pq[:, 0::2], Pq[:, 1::2] = xi[:, ks], xi[:, ks]
    W = np.hstack([U, V])                                    # (nf, 2n)
    P = np.hstack([Pp, Pq])                                  # (n_rhs, 2n)
    n = U.shape[1]
    Pi = P.T @ P
    raw = np.real((W.conj().T @ W) * Pi)
    Qc = Q[:nf] + 1j * Q[nf:]
    al = np.real(Qc.conj().T @ W)                            # (rank, 2n)
    proj = (al.T @ al) * Pi
    full = raw - proj
    JtJ = full[:n, :n] + full[:n, n:] + full[n:, :n] + full[n:, n:]
    rc = r[:nf] + 1j * r[nf:]
    gw = np.real(np.sum((W.conj().T @ rc) * P.T, axis=1))  # (2n,)
    g = gw[:n] + gw[n:]
    return JtJ, g
