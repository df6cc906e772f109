"""Pole estimation over a band: poly-reference LSCF (PolyMAX type) and LSCE.

Both estimators return a :class:`PoleSet`: for every model order the poles in
the band (e^{+i w t} convention, ``lambda = -zeta w_n + i w_d`` [rad/s], upper
half plane only) and one complex *vector* per pole (the estimated residue
vector ``kron(psi_k, L_k)`` over outputs x inputs), used by the stabilisation
check and by the clustering of :mod:`modalid.identify.stabilization`.

Model order
-----------
``max_order`` counts pole *pairs*, as sdypy-EMA's ``pol_order_high``: the
matrix-polynomial degree p runs up to ``ceil(2 max_order / n_inputs)``
(``p n_inputs`` poles); with one input only even degrees are evaluated.

Notes
-----
**pLSCF.** Right matrix-fraction model of every output row
``H_o(w) = B_o(z) A(z)^{-1}`` with ``z = exp(i w dt)``, ``dt = 1 / (L df)``
(the band is mapped onto at most the upper half of the unit circle),
``A(z) = sum_r z^r alpha_r`` (real n_i x n_i), ``B_o(z) = sum_r z^r beta_or``.
The linearised least-squares problem has, per output, the normal matrices
(Peeters et al. 2004)

    R[r, s]            = Re sum_k z_k^(s - r)
    S_o[r, (s, j)]     = -Re sum_k H_oj(k) z_k^(s - r)
    T_o[(r, i), (s, j)] = Re sum_k conj(H_oi(k)) H_oj(k) z_k^(s - r)

(block-Toeplitz: every entry is one lag of an exponential sum, computed once for
all lags with one FFT per series).  Eliminating the numerators gives the
reduced normal matrix ``M = sum_o (T_o - S_o^T R^{-1} S_o)``.  With the
Cholesky factor ``R = C C^T`` of the *maximum* order, ``G_o = C^{-1} S_o`` is
computed once, and because forward substitution is causal the reduced matrix of
order p is ``M_p = T[:Q, :Q] - sum_o G_o[:p+1, :Q]^T G_o[:p+1, :Q]``,
``Q = (p + 1) n_i``: it is updated order by order (new rows, new border), never
rebuilt per order and per FRF.  With ``alpha_p = I`` the denominator follows
from ``M_p``; poles are the eigenvalues of the block companion matrix (with one
reference: the roots, by Aberth iteration warm-started from the previous order,
checked, with the eigenvalues as fallback),
``lambda = ln(z) / dt``; participation factors ``L_k`` are the left null vectors
of ``A(z_k)``, mode shapes ``psi_k = B(z_k) v_k`` with ``v_k`` the right null
vector and ``beta_o = -R_p^{-1} S_o alpha``.  Each output row is scaled to unit
RMS first (a per-output weight), which does not move the poles.  The references
are the smaller side of the FRF matrix: with more inputs than outputs (a roving
hammer and one accelerometer) ``H^T`` is fitted, which has the same poles.

**LSCE.** Impulse responses ``h = irfft`` of the band (shifted to start at 0 Hz,
poles shifted back by ``i w_min``); the Hankel normal matrix
``C[a, b] = sum_o sum_t h_o(t + a) h_o(t + b)`` for the maximum order is built
once (first row by FFT correlation, the rest by the diagonal recursion) and
every order solves its leading block.  LSCE vectors come from a least-squares
fit of the residues of the poles that are stable in frequency and damping
(see :func:`modalid.identify.stabilization.stabilize`).

References
----------
B. Peeters, H. Van der Auweraer, P. Guillaume, J. Leuridan, "The PolyMAX
frequency-domain method: a new standard for modal parameter estimation?",
Shock and Vibration 11 (2004) 395-409.
P. Guillaume, P. Verboven, S. Vanlanduit, H. Van der Auweraer, B. Peeters,
"A poly-reference implementation of the least-squares complex frequency-domain
estimator", IMAC XXI (2003).
D. L. Brown, R. J. Allemang, R. Zimmerman, M. Mergeay, "Parameter estimation
techniques for modal analysis", SAE 790221 (1979).
"""
from __future__ import annotations

import math

import numpy as np

from modalid.errors import FitError
from modalid.identify.plscf import plscf_poles
from modalid.identify.poleset import (PoleSet, _degrees, _disable, _exp_sums, _keep, _row_scaled,  # noqa: F401
                                      _uniform_step, band_lines)
from modalid.identify.roots import aberth_roots  # noqa: F401  (re-exported)

from modalid.settings.names import POLE_METHODS as METHODS  # noqa: E402  (the keys of ESTIMATORS: tested)


# --------------------------------------------------------------------------- LSCE


def lsce_poles(frequency_hz, frf, band_hz, max_order=50, progress=None) -> PoleSet:
    """Least-squares complex exponential poles for model orders up to ``max_order``.

    Parameters and return as :func:`plscf_poles`; the vectors of the returned
    set are None (computed by :func:`modalid.identify.stabilization.stabilize` for the
    candidates only).  Every FRF counts as one row of the global Hankel system
    (single-reference form).
    """
    from tqdm import tqdm

    f_all = np.asarray(frequency_hz, dtype=float)
    idx = band_lines(f_all, band_hz)
    f = f_all[idx]
    df = _uniform_step(f)
    H = _row_scaled(np.asarray(frf, dtype=complex)[idx])
    nf, n_o, n_i = H.shape
    rows = np.moveaxis(H, 0, -1).reshape(n_o * n_i, nf)
    n_t = 2 * (nf - 1)
    h = np.fft.irfft(rows, n=n_t, axis=-1)           # band shifted to start at 0 Hz
    dt = 1.0 / (n_t * df)
    q_max = 2 * int(max_order)
    n_rows = n_t - q_max - 1
    if n_rows < 2 * q_max:
        raise FitError(f"band holds {nf} lines, too few for LSCE order {max_order}", place="fit.max_order")
    # C[a, b] = sum_o sum_{t < n_rows} h(t + a) h(t + b); first row by FFT correlation
    nfft = 1 << int(math.ceil(math.log2(n_t + q_max + 1)))
    Fh = np.fft.rfft(h, n=nfft, axis=-1)
    head = np.zeros_like(h)
    head[:, :n_rows] = h[:, :n_rows]
    Fw = np.fft.rfft(head, n=nfft, axis=-1)
    corr = np.fft.irfft(np.conj(Fw) * Fh, n=nfft, axis=-1)[:, :q_max + 1].sum(axis=0)   # C[0, d]
    q = q_max + 1
    # diagonal recursion C[a+1, b+1] = C[a, b] + h(n_rows + a) h(n_rows + b) - h(a) h(b)
    tail_idx = n_rows + np.arange(q)
    add = np.einsum("oa,ob->ab", h[:, tail_idx], h[:, tail_idx]) - np.einsum("oa,ob->ab", h[:, :q], h[:, :q])
    Cm = np.empty((q, q))
    Cm[0] = corr
    for a in range(1, q):
        Cm[a, a:] = Cm[a - 1, a - 1:q - 1] + add[a - 1, a - 1:q - 1]
    iu = np.tril_indices(q, -1)
    Cm[iu] = Cm.T[iu]
    w_low = 2 * np.pi * f[0]
    orders, poles_out = [], []
    for n in tqdm(range(1, int(max_order) + 1), desc="LSCE orders", disable=_disable(progress), leave=False):
        qq = 2 * n
        try:
            beta = np.linalg.solve(Cm[:qq, :qq], -Cm[:qq, qq])
        except np.linalg.LinAlgError:
            beta = np.linalg.lstsq(Cm[:qq, :qq], -Cm[:qq, qq], rcond=None)[0]
        z = np.roots(np.append(beta, 1.0)[::-1])
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = np.log(z.astype(complex)) / dt + 1j * w_low
        lam = lam[_keep(lam, band_hz)]
        lam = lam[np.argsort(lam.imag)]
        orders.append(n)
        poles_out.append(lam)
    return PoleSet("lsce", (float(band_hz[0]), float(band_hz[1])), np.asarray(orders), tuple(poles_out),
                   tuple(None for _ in orders), n_o, n_i, dt)


ESTIMATORS = {"plscf": plscf_poles, "lsce": lsce_poles}


def estimate_poles(method, frequency_hz, frf, band_hz, max_order=50, progress=None, measured=None) -> PoleSet:
    """Dispatch to the estimator named ``method`` (a key of :data:`ESTIMATORS`).

    ``measured`` (n_outputs, n_inputs) bool marks the FRFs measured when the
    matrix is incomplete (several runs, :mod:`modalid.frf.combine`): the
    poly-reference model needs every reference of an output row, so the poles
    are then those of the common-denominator model of every measured FRF (each
    FRF one row, one reference), and the vectors are put back on the matrix
    with zeros where no FRF was measured.
    """
    try:
        fn = ESTIMATORS[method]
    except KeyError:
        raise FitError(f"unknown method {method!r}; known: {', '.join(ESTIMATORS)}", place="fit.method") from None
    if measured is None or np.all(measured):
        return fn(frequency_hz, frf, band_hz, max_order=max_order, progress=progress)
    mask = np.asarray(measured, dtype=bool)
    H = np.asarray(frf)[:, mask][:, :, None]                     # (n_freq, n_measured, 1)
    ps = fn(frequency_hz, H, band_hz, max_order=max_order, progress=progress)
    flat = mask.ravel()

    def spread(v):
        if v is None:
            return None
        out = np.zeros((v.shape[0], flat.size), dtype=complex)
        out[:, flat] = v
        return out
    return PoleSet(ps.method, ps.band_hz, ps.orders, ps.poles, tuple(spread(v) for v in ps.vectors),
                   mask.shape[0], mask.shape[1], ps.sample_time_s)
