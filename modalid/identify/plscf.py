"""Poly-reference LSCF (PolyMAX-type) poles of every model order; see :mod:`modalid.identify.poles`.

Cost
----
Per order the work is a handful of dense products on matrices of the order's
size, arranged so that the large matrix ``G = C^{-1} S`` (``P n_o`` x ``P n_i``)
is read only once for all orders:

- the *border* of the reduced normal matrix (the columns an order adds,
  ``sum_{r <= p} G_r^T G_r[:, new]``) for every order at once, by a few
  column-chunked products of ``G^T`` with a copy of ``G`` whose rows beyond
  each column's order are zeroed (a masked product);
- the rows an order adds on the old block, a rank-``(step n_o)`` update;
- the denominator by a Cholesky solve (the reduced matrix is a Schur
  complement of a normal matrix: symmetric positive semi-definite; LU when
  Cholesky fails);
- the roots by warm-started Aberth iteration (:mod:`modalid.identify.roots`);
- the numerators ``beta_o = R_p^{-1} X_o`` with ``X = -S_p alpha`` from the
  block-Toeplitz structure of ``S`` (one product of the small lag table with
  a Hankel matrix of ``alpha``), not from ``G``.

Every product is small (hundreds of rows), so BLAS threads do not pay:
:func:`modalid.identify.pipeline.identify` runs it on one BLAS thread
(:mod:`modalid.identify.threads`).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack as _lapack

from modalid.errors import FitError
from modalid.identify.poleset import (PoleSet, _degrees, _disable, _exp_sums, _keep, _row_scaled, _uniform_step,
                                      band_lines)
from modalid.identify.roots import aberth_roots


def plscf_poles(frequency_hz, frf, band_hz, max_order=50, progress=None) -> PoleSet:
    """Poly-reference LSCF (PolyMAX-type) poles for model orders up to ``max_order``.

    Parameters
    ----------
    frequency_hz : ndarray (n_freq,)
        Uniformly spaced frequency lines [Hz].
    frf : ndarray complex (n_freq, n_outputs, n_inputs)
        FRFs of any kind (the kind does not change the poles).
    band_hz : (float, float)
        Band to fit [Hz].
    max_order : int
        Highest model order in pole pairs (see :mod:`modalid.identify.poles`).
    progress : bool or None
        tqdm progress bar on stderr (None: only on a terminal).

    Returns
    -------
    PoleSet
    """
    from tqdm import tqdm

    f_all = np.asarray(frequency_hz, dtype=float)
    H_all = np.asarray(frf, dtype=complex)
    idx = band_lines(f_all, band_hz)
    f = f_all[idx]
    df = _uniform_step(f)
    H = H_all[idx]
    transposed = H.shape[2] > H.shape[1]
    if transposed:                                  # references = the smaller side (poles of H^T = poles of H)
        H = np.transpose(H, (0, 2, 1))
    H = _row_scaled(H)                              # (nf, n_o, n_i)
    nf, n_o, n_i = H.shape
    degrees = _degrees(max_order, n_i)
    p_max = int(degrees[-1])
    P = p_max + 1
    L = max(int(math.ceil(2 * f[-1] / df)) + 1, 2 * P + 1)
    dt = 1.0 / (L * df)
    if 2 * nf < P * 1.05:
        raise FitError(f"band holds {nf} lines, too few for model order {max_order} "
                       f"(need more than {P // 2})", place="fit.max_order")

    M, G, K, sig, Cinv = _reduced_normal_equations(H, f, df, L, degrees)   # M: updated in place per order

    orders, poles_out, vectors_out = [], [], []
    prev_roots = None
    rows_done = 0
    Q_prev = 0
    for p in tqdm(degrees, desc="pLSCF orders", disable=_disable(progress), leave=False):
        p = int(p)
        Q = (p + 1) * n_i
        if Q_prev:                                   # rows this order adds, on the old block
            new = G[rows_done * n_o:(p + 1) * n_o, :Q_prev]
            M[:Q_prev, :Q_prev] -= new.T @ new
        M[:Q, Q_prev:Q] -= K[:Q, Q_prev:Q]           # the border (all rows up to this order)
        M[Q_prev:Q, :Q_prev] -= K[:Q_prev, Q_prev:Q].T
        rows_done, Q_prev = p + 1, Q
        a = p * n_i
        alpha = np.vstack([_spd_solve(M[:a, :a], -M[:a, a:Q]), np.eye(n_i)])   # (Q, n_i) = [alpha_0; ..; alpha_p]
        z = None
        if n_i == 1 and prev_roots is not None and prev_roots.size == a - 2:
            z = aberth_roots(alpha[:, 0], np.concatenate([prev_roots, [0.5j, -0.5j]]))
        if z is None:
            z = np.linalg.eigvals(_companion(alpha, p, n_i))
        prev_roots = z
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = np.log(z.astype(complex)) / dt
        ok = _keep(lam, band_hz)
        lam, z = lam[ok], z[ok]
        order_sort = np.argsort(lam.imag)
        lam, z = lam[order_sort], z[order_sort]
        vec = (_plscf_vectors(z, alpha, sig, Cinv, p, p_max, n_i, n_o) if lam.size
               else np.zeros((0, n_o * n_i), dtype=complex))
        if transposed:
            vec = vec.reshape(-1, n_o, n_i).transpose(0, 2, 1).reshape(-1, n_o * n_i)
        orders.append(p * n_i / 2)
        poles_out.append(lam)
        vectors_out.append(vec)
    orders = np.asarray(orders)
    if np.all(orders == np.round(orders)):
        orders = orders.astype(int)
    n_out, n_in = (n_i, n_o) if transposed else (n_o, n_i)
    return PoleSet("plscf", (float(band_hz[0]), float(band_hz[1])), orders, tuple(poles_out), tuple(vectors_out),
                   n_out, n_in, dt)


def _reduced_normal_equations(H, f, df, L, degrees):
    """The normal equations of the common-denominator LSCF with the numerators eliminated.

    Returns ``(M, G, K, sig, Cinv)``: ``M`` = T (the (P n_i)^2 matrix of FRF products), from which
    the caller subtracts ``G^T G`` order by order; ``G`` the causal factor ``C^{-1} S``, ``K`` its
    border products, ``sig`` the FRF exponential sums, ``Cinv`` the inverse Cholesky factor of R.
    """
    nf, n_o, n_i = H.shape
    p_max = int(degrees[-1])
    P = p_max + 1
    lags = np.arange(-p_max, p_max + 1)             # lag m = s - r, index m + p_max
    Hk = np.moveaxis(H, 0, -1)                      # (n_o, n_i, nf)
    rho = _exp_sums(np.ones((1, nf)), f, df, L, lags)[0].real
    sig = _exp_sums(Hk.reshape(n_o * n_i, nf), f, df, L, lags).real.reshape(n_o, n_i, lags.size)
    tau_series = (np.conj(Hk)[:, :, None, :] * Hk[:, None, :, :]).sum(axis=0)  # (n_i, n_i, nf)
    tau = _exp_sums(tau_series.reshape(n_i * n_i, nf), f, df, L, lags).real.reshape(n_i, n_i, lags.size)

    rs = np.arange(P)
    lagidx = (rs[None, :] - rs[:, None]) + p_max    # [r, s] -> index of lag s - r
    R = rho[lagidx]
    T = np.transpose(tau[:, :, lagidx], (2, 0, 3, 1)).reshape(P * n_i, P * n_i)    # [(r,i), (s,j)]
    try:
        C = np.linalg.cholesky(R)
    except np.linalg.LinAlgError:
        R = R + np.eye(P) * 1e-12 * np.trace(R) / P
        C = np.linalg.cholesky(R)
    Cinv = sla.solve_triangular(C, np.eye(P), lower=True, check_finite=False)
    G = _causal_factor(Cinv, sig, n_o, n_i)                    # (P n_o, P n_i), row r n_o + o
    K = _border_products(G, degrees, n_o, n_i)
    return T, G, K, sig, Cinv


def _causal_factor(Cinv, sig, n_o, n_i, n_chunks=8):
    """G = C^{-1} S for every output, as (P n_o, P n_i) with row r n_o + o = row r of G_o.

    ``S_o[r, (s, j)] = -sig[o, j, s - r]``.  ``C^{-1}`` is lower triangular,
    so row chunk ``[r0, r1)`` of G needs only the rows ``< r1`` of S: a few
    products with the explicit inverse (the triangular solve with 10^4
    right-hand sides runs at a quarter of the speed of a product).
    """
    P = Cinv.shape[0]
    # S[r, o, s, j] = -sig[o, j, p_max - r + s] (p_max = P - 1): window r of the reversed lag axis, one copying pass
    win = np.lib.stride_tricks.sliding_window_view(sig, P, axis=-1)[:, :, ::-1]   # [o, j, r, s]
    S = np.empty((P, n_o, P, n_i))
    np.negative(win.transpose(2, 0, 3, 1), out=S)
    S = S.reshape(P, n_o * P * n_i)                                                 # [r, (o, s, j)]
    G = np.empty_like(S)
    edges = np.unique(np.linspace(0, P, min(n_chunks, P) + 1).round().astype(int))
    for r0, r1 in zip(edges[:-1], edges[1:]):
        np.matmul(Cinv[r0:r1, :r1], S[:r1], out=G[r0:r1])
    return G.reshape(P * n_o, P * n_i)


def _border_products(G, degrees, n_o, n_i, n_chunks=12):
    """K[a, b] = sum over the rows of the orders up to b's order of G[:, a] G[:, b] (a < Q of that order).

    Column b of the reduced matrix first appears at the lowest degree ``p``
    with ``(p + 1) n_i > b``; its border needs the rows ``r <= p``.  The
    columns are taken in chunks of consecutive degrees: one product
    ``G[:rows, :b1]^T Gm`` a chunk, ``Gm`` the chunk's columns with the rows
    beyond each column's degree zeroed.
    """
    PQ = G.shape[1]
    K = np.empty((PQ, PQ))
    Qs = (np.asarray(degrees) + 1) * n_i
    first = np.r_[0, Qs[:-1]]
    bounds = np.unique(np.linspace(0, len(degrees), min(n_chunks, len(degrees)) + 1).round().astype(int))
    for k0, k1 in zip(bounds[:-1], bounds[1:]):
        b0, b1 = int(first[k0]), int(Qs[k1 - 1])
        rows = (int(degrees[k1 - 1]) + 1) * n_o
        Gm = G[:rows, b0:b1].copy()
        for k in range(k0, k1 - 1):
            Gm[(int(degrees[k]) + 1) * n_o:, first[k] - b0:Qs[k] - b0] = 0.0
        K[:b1, b0:b1] = G[:rows, :b1].T @ Gm
    return K


def _spd_solve(A, B):
    """Solve A X = B for a symmetric positive (semi-)definite A: Cholesky, else LU, else least squares."""
    if A.shape[0] == 0:
        return np.zeros(B.shape)
    _, x, info = _lapack.dposv(A, B, lower=1)
    if info == 0 and np.all(np.isfinite(x)):
        return x
    try:
        return np.linalg.solve(A, B)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(A, B, rcond=None)[0]


def _companion(alpha, p, n_i):
    """Block companion matrix of A(z) = sum z^r alpha_r with alpha_p = I (its eigenvalues are the roots)."""
    a = p * n_i
    comp = np.zeros((a, a))
    if p > 1:
        comp[:-n_i, n_i:] = np.eye(a - n_i)
    comp[-n_i:, :] = -np.hstack([alpha[r * n_i:(r + 1) * n_i].T for r in range(p)])
    return comp


def _plscf_vectors(z, alpha, sig, Cinv, p, p_max, n_i, n_o):
    """Residue-shape vectors kron(psi_k, L_k) of the poles z (see :mod:`modalid.identify.poles`).

    The numerators are ``beta_o = -R_p^{-1} S_o,p alpha``; with the block
    Toeplitz ``S_o[r, (s, j)] = -sig[o, j, s - r]``,
    ``X[o, (r, i)] = -(S_o alpha)[r, i] = sum_j sum_m sig[o, j, m] alpha_{r+m}[j, i]``
    is one product of the lag table (n_o x n_i (2p+1)) with a Hankel matrix of
    alpha, and ``beta = R_p^{-1} X = C_p^{-T} C_p^{-1} X`` with the leading block
    of the inverse Cholesky factor.
    """
    A3 = alpha.reshape(p + 1, n_i, n_i)                                   # [s, j, i]
    Apad = np.zeros((3 * p + 1, n_i, n_i))
    Apad[p:2 * p + 1] = A3
    W = np.lib.stride_tricks.sliding_window_view(Apad, p + 1, axis=0)    # [m + p, j, i, r] = alpha_{r+m}[j, i]
    hank = W.transpose(1, 0, 3, 2).reshape(n_i * (2 * p + 1), (p + 1) * n_i)
    lagtab = sig[:, :, p_max - p:p_max + p + 1].reshape(n_o, n_i * (2 * p + 1))
    X = lagtab @ hank                                                      # (n_o, (p+1) n_i)
    Xr = X.reshape(n_o, p + 1, n_i).transpose(1, 0, 2).reshape(p + 1, n_o * n_i)
    Ci = Cinv[:p + 1, :p + 1]
    beta = Ci.T @ (Ci @ Xr)                                               # (p+1, n_o n_i)
    V = _powers(z, p + 1)                                                 # (n_k, p+1): z_k^r
    if n_i == 1:
        lvec = np.ones((z.size, 1), dtype=complex)
        rvec = lvec
    else:
        Az = (V @ alpha.reshape(p + 1, n_i * n_i)).reshape(z.size, n_i, n_i)   # A(z_k)
        U, s, Vh = np.linalg.svd(Az)
        rvec = np.conj(Vh[:, -1, :])                                      # A v = s_min u
        lvec = np.conj(U[:, :, -1])                                       # L^T A = s_min v^H
    Bz = (V.real @ beta + 1j * (V.imag @ beta)).reshape(z.size, n_o, n_i)   # B(z_k), two real products
    psi = np.einsum("koi,ki->ko", Bz, rvec)
    return (psi[:, :, None] * lvec[:, None, :]).reshape(z.size, n_o * n_i)


def _powers(z, n, block=32):
    """(len(z), n) powers z^0 .. z^(n-1): the first block by a running product, then block by block."""
    b = min(n, block)
    V = np.empty((z.size, n), dtype=complex)
    V[:, :b] = np.vander(z, b, increasing=True)
    zb = V[:, b - 1] * z
    for j0 in range(b, n, b):
        j1 = min(n, j0 + b)
        np.multiply(V[:, j0 - b:j1 - b], zb[:, None], out=V[:, j0:j1])
    return V
