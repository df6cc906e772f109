"""Resampling the hits of a hammer test: strata, bootstrap weights and the FRFs of weighted hits.

Step 1-3 of the bootstrap of :mod:`modalid.identify.bootstrap` (docs/uncertainty.rst):
the accepted hits of one input point that measured the same outputs form a
stratum; a replica draws as many hits as the stratum has, with replacement,
and re-estimates the FRFs from the per-hit spectra of the FRF set
(:class:`modalid.io.frf_set.HitSpectra`).
"""
from __future__ import annotations

import numpy as np

from modalid.frf.estimate import estimate


def strata(spectra) -> list[np.ndarray]:
    """Indices of the hits of every stratum: same input point, same outputs measured."""
    keys = {}
    for u in range(spectra.n_used):
        key = (int(spectra.input_index[u]), spectra.measured[u].tobytes())
        keys.setdefault(key, []).append(u)
    return [np.array(v, int) for v in keys.values()]


def resample_weights(groups, n_used: int, n_replicas: int, rng, small_sample: bool = True) -> np.ndarray:
    """Hit weights (n_replicas, n_used) of a stratified bootstrap.

    Parameters
    ----------
    groups : list of index arrays    the strata (:func:`strata`)
    n_used : int                     number of hits
    n_replicas : int
    rng : numpy.random.Generator
    small_sample : bool              scale the deviations by sqrt(n / (n - 1)) (module docstring, step 2)

    Returns
    -------
    ndarray (n_replicas, n_used)
        Weight of every hit in every replica; a stratum's weights add up to its
        number of hits.  A stratum of one hit gets weight 1 in every replica.
    """
    W = np.ones((n_replicas, n_used))
    for g in groups:
        n = g.size
        if n < 2:
            continue
        k = rng.multinomial(n, np.full(n, 1.0 / n), size=n_replicas).astype(float)
        if small_sample:
            k = 1.0 + np.sqrt(n / (n - 1.0)) * (k - 1.0)
        W[:, g] = k
    return W


def replica_frfs(frf_set, weights, lines) -> tuple:
    """FRFs and coherence of hit-weighted replicas on the given lines.

    Parameters
    ----------
    frf_set : FrfSet                 with ``spectra``
    weights : ndarray (R, n_used)    hit weights (:func:`resample_weights`)
    lines : index array              frequency lines to estimate

    Returns
    -------
    (H, coherence) : ndarray (R, n_lines, n_outputs, n_inputs)
        In the set's kind, with its estimator.  Weighted sums of auto spectra
        are floored at 1e-3 of the measured sums (an adjusted weight can be
        negative; a resample in which that would matter is far in the tail).
    """
    sp = frf_set.spectra
    F = sp.force[lines]                                    # (nf, nu)
    X = sp.response[lines]                                 # (nf, nu, no)
    meas = sp.measured.astype(float)                       # (nu, no)
    ni = len(frf_set.input_point_id)
    onehot = np.zeros((sp.n_used, ni))
    onehot[np.arange(sp.n_used), sp.input_index] = 1.0
    gff = (np.abs(F) ** 2)[:, :, None] * meas[None]        # (nf, nu, no)
    gxx = np.abs(X) ** 2
    gxf = X * np.conj(F)[:, :, None]
    W = np.asarray(weights, float)

    def sums(g, w):
        A = w[:, :, None] * onehot[None]                   # (R, nu, ni)
        gm = np.moveaxis(g, 1, -1)                         # (nf, no, nu)
        return np.einsum("foh,rhj->rfoj", gm, A, optimize=True)

    ones = np.ones((1, sp.n_used))
    Gff, Gxx, Gxf = sums(gff, W), sums(gxx, W), sums(gxf, W)
    Gff0, Gxx0 = sums(gff, ones), sums(gxx, ones)
    Gff = np.maximum(Gff, 1e-3 * Gff0)
    Gxx = np.maximum(Gxx, 1e-3 * Gxx0)
    return estimate(Gff, Gxx, Gxf, frf_set.estimator)
