"""Local refinement of selected poles by nonlinear least squares, batched over many FRF sets.

The bootstrap (:mod:`modalid.identify.bootstrap`) refits the same modes to tens
or hundreds of resampled FRF sets.  Rerunning the stabilisation diagram for each
would take seconds a replica; instead the poles the nominal fit selected are the
starting point of a local fit of the LSFD model of
:mod:`modalid.identify.residues` to every replica at once, the poles free.

Notes
-----
Model of every FRF c = (output, input) of kind d, on the band lines w:

    H_c(w) = (i w)^d [ sum_k A_ck / (i w - lambda_k) + conj(A_ck) / (i w - conj(lambda_k))
                       - LR_c / w^2 + UR_c ],     lambda_k = -a_k + i b_k,

linear in the residues and residual terms x (stacked real and imaginary
parts, one column of x per FRF), nonlinear in the 2m pole parameters
theta = (a, b).  Variable projection (Golub & Pereyra 1973): for given theta the
linear parameters are the least-squares solution x = A(theta)^+ y, and the
residual r(theta) = (I - A A^+) y is minimised over theta alone by
Levenberg-Marquardt, with Kaufman's (1975) Jacobian

    dr/dtheta_j = -(I - A A^+) (dA/dtheta_j) x,

where dA/da_k and dA/db_k touch the two columns of mode k only.  The problem
is solved for a stack of R FRF sets in one batch (QR of R matrices at once, no
Python loop over replicas).  Unweighted least squares on the accelerance, as
the LSFD of :func:`modalid.identify.pipeline.identify`.

References
----------
G. H. Golub, V. Pereyra, "The differentiation of pseudo-inverses and nonlinear
least squares problems whose variables separate", SIAM J. Numer. Anal. 10 (1973)
413-432.
L. Kaufman, "A variable projection method for solving separable nonlinear least
squares problems", BIT 15 (1975) 49-57.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from modalid.synth import kind_factor

MAX_ITER = 60
STEP_RTOL = 1e-9
#: a step that changes the cost by less than this (relative) ends the iteration: the noise floor
COST_RTOL = 1e-12


@dataclass(frozen=True, eq=False)
class Refined:
    """Poles refined on R FRF sets.

    Attributes
    ----------
    poles : ndarray complex (R, m)              [rad/s]
    residues : ndarray complex (R, n_outputs, n_inputs, m)   A of the receptance [m/(N s)]
    lower_residual, upper_residual : ndarray complex (R, n_outputs, n_inputs)
    synthesized : ndarray complex (R, n_freq, n_outputs, n_inputs)  the fitted FRFs (kind fitted)
    cost : ndarray (R,)                         sum of squared residuals
    dof : int                                   2 n_freq - n_linear - 2 m / n_frf (residual degrees of freedom per FRF)
    converged : ndarray of bool (R,)
    iterations : ndarray of int (R,)
    """

    poles: Any
    residues: Any
    lower_residual: Any
    upper_residual: Any
    synthesized: Any
    cost: Any
    dof: float
    converged: Any
    iterations: Any


def _columns(w, lam, kind, lower, upper):
    """Complex basis (R, nf, P) and the derivatives of the mode columns (4 arrays (R, nf, m))."""
    s = 1j * w[None, :, None]
    kf = kind_factor(w, kind)[None, :, None]
    e1 = 1.0 / (s - lam[:, None, :])
    e2 = 1.0 / (s - np.conj(lam)[:, None, :])
    b1, b2 = kf * e1, kf * e2
    cols = [b1 + b2, 1j * (b1 - b2)]
    R, nf = lam.shape[0], w.size
    if lower:
        lw = np.broadcast_to((-kf[..., 0] / w[None, :] ** 2)[..., None], (R, nf, 1))
        cols += [lw, 1j * lw]
    if upper:
        one = np.broadcast_to(kf, (R, nf, 1))
        cols += [one, 1j * one]
    B = np.concatenate(cols, axis=2)
    d1, d2 = kf * e1 * e1, kf * e2 * e2
    plus, minus = d1 + d2, d1 - d2
    # d(col_Re)/da, d(col_Re)/db, d(col_Im)/da, d(col_Im)/db  (lambda = -a + i b)
    return B, (-plus, 1j * minus, -1j * minus, -plus)


def _stack(z):
    """Complex (R, nf, ...) -> real (R, 2 nf, ...)."""
    return np.concatenate([z.real, z.imag], axis=1)


def _project(w, lam, kind, lower, upper, Y):
    """Linear solve for poles ``lam`` (R, m): (x, residual, cost, Q, derivatives)."""
    B, der = _columns(w, lam, kind, lower, upper)
    A = _stack(B)
    scale = np.linalg.norm(A, axis=1)                       # (R, P)
    scale[scale == 0] = 1.0
    Q, Rm = np.linalg.qr(A / scale[:, None, :])
    QtY = np.swapaxes(Q, 1, 2) @ Y
    x = np.linalg.solve(Rm, QtY) / scale[:, :, None]       # (R, P, C)
    E = Y - Q @ QtY
    cost = np.sum(E * E, axis=(1, 2))
    return x, E, cost, Q, der


def _normal_equations(Q, der, x, E, m):
    """J^T J (R, 2m, 2m) and J^T e (R, 2m) of the Kaufman Jacobian, without forming J.

    Notes
    -----
    Column j of J is -(I - Q Q^T) D_j with D_j = u_j p_j^T + v_j q_j^T (u, v the
    stacked derivatives of mode k's two basis columns, p, q the real and
    imaginary parts of its residues over the FRFs), so every inner product
    reduces to products of (2m x 2m) Gram matrices: <D_j, D_l> =
    (u_j.u_l)(p_j.p_l) + (u_j.v_l)(p_j.q_l) + (v_j.u_l)(q_j.p_l) + (v_j.v_l)(q_j.q_l),
    the same with Q^T u, Q^T v for the projected part, and <J_j, e> = -<D_j, e>
    because e = (I - Q Q^T) y.
    """
    dRa, dRb, dIa, dIb = der
    U = _stack(np.concatenate([dRa, dRb], axis=2))          # (R, 2nf, 2m)
    V = _stack(np.concatenate([dIa, dIb], axis=2))
    P = np.concatenate([x[:, :m, :], x[:, :m, :]], axis=1)  # (R, 2m, C): p_j, rows
    Qi = np.concatenate([x[:, m:2 * m, :], x[:, m:2 * m, :]], axis=1)
    Ut, Vt = np.swapaxes(U, 1, 2), np.swapaxes(V, 1, 2)
    PP, PQ = P @ np.swapaxes(P, 1, 2), P @ np.swapaxes(Qi, 1, 2)
    QQ = Qi @ np.swapaxes(Qi, 1, 2)
    QP = np.swapaxes(PQ, 1, 2)
    full = (Ut @ U) * PP + (Ut @ V) * PQ + (Vt @ U) * QP + (Vt @ V) * QQ
    Qt = np.swapaxes(Q, 1, 2)
    al, be = Qt @ U, Qt @ V                                  # (R, P, 2m)
    alt, bet = np.swapaxes(al, 1, 2), np.swapaxes(be, 1, 2)
    proj = (alt @ al) * PP + (alt @ be) * PQ + (bet @ al) * QP + (bet @ be) * QQ
    JtJ = full - proj
    Jte = -(np.sum((Ut @ E) * P, axis=2) + np.sum((Vt @ E) * Qi, axis=2))
    return JtJ, Jte


def refine_poles_batch(frequency_hz, frf, poles, kind, lower=True, upper=True, max_iter=MAX_ITER) -> Refined:
    """Refine ``poles`` on each of R FRF sets by variable-projection Levenberg-Marquardt.

    Parameters
    ----------
    frequency_hz : ndarray (n_freq,)                  band lines [Hz], > 0
    frf : ndarray complex (R, n_freq, n_outputs, n_inputs)  FRFs of ``kind``
    poles : ndarray complex (m,) or (R, m)            starting poles, upper half plane [rad/s]
    kind : str                                        FRF kind of ``frf`` (the basis carries (i w)^d)
    lower, upper : bool                               residual terms, as in :func:`modalid.identify.residues.lsfd`
    max_iter : int

    Returns
    -------
    Refined

    Notes
    -----
    See the module docstring.  A step that would give a pole without damping
    (a <= 0) or raise the cost is rejected and the damping parameter raised;
    iteration stops when a replica's relative step is below 1e-9 or its cost changes by less than
    1e-12 (relative).
    """
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    H = np.asarray(frf, dtype=complex)
    R, nf, no, ni = H.shape
    C = no * ni
    Y = _stack(H.reshape(R, nf, C))
    lam0 = np.broadcast_to(np.asarray(poles, dtype=complex), (R, np.shape(poles)[-1])).copy()
    m = lam0.shape[1]
    theta = np.concatenate([-lam0.real, lam0.imag], axis=1)          # (R, 2m): a, b

    def lam_of(t):
        return -t[:, :m] + 1j * t[:, m:]

    x, E, cost, Q, der = _project(w, lam_of(theta), kind, lower, upper, Y)
    mu = np.full(R, 1e-5)
    active = np.ones(R, bool)
    iters = np.zeros(R, int)
    failed = np.zeros(R, bool)
    eye = np.eye(2 * m)
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        JtJ, g = _normal_equations(Q[idx], tuple(d[idx] for d in der), x[idx], E[idx], m)
        diag = np.einsum("rjj->rj", JtJ)
        diag = np.where(diag > 0, diag, 1.0)
        M = JtJ + mu[idx, None, None] * diag[:, :, None] * eye[None]
        step = -np.linalg.solve(M, g[..., None])[..., 0]
        trial = theta[idx] + step
        ok_a = np.all(trial[:, :m] > 0, axis=1)
        trial = np.where(ok_a[:, None], trial, theta[idx])
        x2, E2, c2, Q2, der2 = _project(w, lam_of(trial), kind, lower, upper, Y[idx])
        before = cost[idx].copy()
        better = ok_a & (c2 <= before)
        b = idx[better]
        theta[b], x[b], E[b], cost[b], Q[b] = trial[better], x2[better], E2[better], c2[better], Q2[better]
        for d, d2 in zip(der, der2):
            d[b] = d2[better]
        mu[idx] = np.where(better, np.maximum(mu[idx] / 3.0, 1e-12), mu[idx] * 4.0)
        iters[idx] += 1
        rel = np.max(np.abs(step) / np.maximum(np.abs(theta[idx]), 1e-300), axis=1)
        small = (rel < STEP_RTOL) | (ok_a & (np.abs(before - c2) <= COST_RTOL * before))
        stuck = mu[idx] > 1e12
        active[idx[small | stuck]] = False
        failed[idx[stuck & ~small]] = True
    converged = ~active & ~failed
    lam = lam_of(theta)
    A = (x[:, :m, :] + 1j * x[:, m:2 * m, :]).transpose(0, 2, 1).reshape(R, no, ni, m)
    k = 2 * m
    LR = np.zeros((R, no, ni), complex)
    UR = np.zeros((R, no, ni), complex)
    if lower:
        LR = (x[:, k, :] + 1j * x[:, k + 1, :]).reshape(R, no, ni)
        k += 2
    if upper:
        UR = (x[:, k, :] + 1j * x[:, k + 1, :]).reshape(R, no, ni)
    B, _ = _columns(w, lam, kind, lower, upper)
    synth = (B @ x).reshape(R, nf, no, ni)
    n_lin = x.shape[1]
    dof = 2 * nf - n_lin - 2 * m / C
    return Refined(lam, A, LR, UR, synth, cost, float(dof), converged, iters)
