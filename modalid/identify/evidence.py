"""Step 7 of the automatic rule: what the data say about each selected pole, and band-edge flags.

A cluster that passed steps 1-6 of :mod:`modalid.identify.stabilization` (a
long, vector-stable column of the diagram with collinear vectors) is a mode
unless the fitted data show otherwise.  After the LSFD every pole ``k`` is
judged *where its mode lives*: in the FRFs that its own term dominates, not in
the sum over every FRF (a torsion mode is zero on the racket's long axis, and
summed over all FRFs its bending neighbour dominates its band).

Notes
-----
Near the pole, on the lines ``|f - f_k| <= h_k``, ``h_k = max(zeta_k f_k, 2 df)``
(the half-power half-band, at least two lines), for every FRF ``ij``:

- ``E_kij = sum |H_kij|^2``, the energy of the pole's own term
  ``H_k = A_k / (i w - lambda_k) + conj(A_k) / (i w - conj(lambda_k))`` (times ``(i w)^d``),
- ``E_ij = sum |H_ij|^2``, the measured energy,
- ``e_ij``, ``e'_ij`` the residual energies of the LSFD with and without the pole
  (the fit without it from the same normal equations:
  ``x' = x - N[:, S] N[S, S]^{-1} x[S]``, ``N = (B^T B)^{-1}``, ``S`` the pole's
  two real parameters),
- ``g_ij``, the mean coherence.

With the weights ``w_ij = E_kij / sum E_k`` (the pole's own shape) the pole
is a mode when all of

- MPC of its residues where the mode lives, over the FRFs where they exceed
  twice their standard error, ``>= min_mpc`` (a real mode is collinear; a pole
  fitting noise has random phases; at the nodes of a mode its residues are
  noise, and low signal-to-noise lowers the MPC over all FRFs:
  :func:`modalid.identify.support.live_mpc`),
- contribution ``c_k = sum w_ij min(E_kij / E_ij, 1) >= min_contribution n_max / n_k``
  (at most 0.5; ``n_k`` the orders of the pole's cluster, ``n_max`` those of
  the longest): a physical mode dominates the response at its own resonance
  where it lives -- a weak mode, the torsion next to a bending mode, a mode
  seen in a fifth of the FRFs give 0.2-1 -- while a pole that models the
  leakage of a sharp peak or a band edge explains ~1 %; the shorter its
  column of the diagram, the more a pole must explain (a long, stable column
  is a mode unless the data show otherwise; a column at the shortest length
  allowed is where poles of noise and leakage live); a pole failing only this
  test is still a mode, *weak at the reference*, when its column is long, its
  fit gain high and its shape its own (:func:`modalid.identify.support.weak_mode`),
- fit gain ``G_k = sum w_ij e'_ij / sum w_ij e_ij >= min_gain`` (removing a
  mode leaves its peak unexplained: ``G`` is its signal-to-noise ratio
  squared; a pole fitting the noise gains a few parameters' worth, ``G`` ~ 1-2),
- coherence ``sum w_ij g_ij >= min_coherence`` (a resonance is where the
  response is strong and the coherence high; noise poles sit at the
  antiresonances).

Band edges: poles are estimated and fitted on the band widened by a margin
(:func:`fit_band`); a pole outside the requested band is kept in the fit
(it absorbs the mode beyond the edge) but not reported; a reported mode whose
region ``f_k +- h_k`` crosses an edge of the requested band is flagged
(``cut_by_edge``): its damping and residues rest on part of its peak.

References
----------
B. Peeters, H. Van der Auweraer, P. Guillaume, J. Leuridan, "The PolyMAX
frequency-domain method: a new standard for modal parameter estimation?",
Shock and Vibration 11 (2004) 395-409.
E. Reynders, J. Houbrechts, G. De Roeck, "Fully automated (operational) modal
analysis", MSSP 29 (2012) 228-250.
R. S. Pappa, K. B. Elliott, A. Schenk, "Consistent-mode indicator for the
eigensystem realization algorithm", J. Guidance 16 (1993) 852-858.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from modalid.identify.support import live_mpc, weak_mode
from modalid.synth import modal_from_poles, synthesize_poles
from modalid.identify.residues import _basis


@dataclass(frozen=True, eq=False)
class Evidence:
    """Step 7 statistics of every fitted pole (n_modes,); nan where not judged (out of the band).

    ``weak``: kept although it failed the contribution (a mode weak at the reference,
    :func:`modalid.identify.support.weak_mode`), ``weak_reason`` why; ``need_contribution`` the
    contribution each pole had to reach.
    """

    contribution: Any
    fit_gain: Any
    mpc: Any
    coherence: Any
    keep: Any
    reason: tuple
    weak: Any = None
    weak_reason: tuple = ()
    need_contribution: Any = None

    def subset(self, keep) -> "Evidence":
        """The statistics of the poles where ``keep`` is True."""
        keep = np.asarray(keep, dtype=bool)
        pick = lambda a: None if a is None else np.asarray(a)[keep]  # noqa: E731
        texts = lambda t: tuple(np.asarray(t, dtype=object)[keep]) if len(t) else ()  # noqa: E731
        return Evidence(pick(self.contribution), pick(self.fit_gain), pick(self.mpc), pick(self.coherence),
                        pick(self.keep), texts(self.reason), pick(self.weak), texts(self.weak_reason),
                        pick(self.need_contribution))


def fit_band(band_hz, frequency_hz, margin):
    """The band the poles are estimated and fitted on: ``band_hz`` widened by ``margin`` (relative) each side,
    within the data's lines (at least 8 lines wider where the data allow)."""
    f = np.asarray(frequency_hz, float)
    f = f[f > 0]
    lo, hi = map(float, band_hz)
    if margin <= 0 or f.size < 2:
        return lo, hi
    df = float(np.median(np.diff(f)))
    lo_w = max(f[0], min(lo / (1 + margin), lo - 8 * df))
    hi_w = min(f[-1], max(hi * (1 + margin), hi + 8 * df))
    return (min(lo, lo_w), max(hi, hi_w))


def peak_halfwidth(poles, df):
    """h_k = max(zeta_k f_k, 2 df) [Hz]: the region of each pole's peak."""
    fk, zk = modal_from_poles(poles)
    return np.maximum(zk * fk, 2 * df)


def cut_by_edge(poles, band_hz, df):
    """True where the peak region f_k +- h_k of a pole crosses an edge of ``band_hz``."""
    fk, _ = modal_from_poles(poles)
    h = peak_halfwidth(poles, df)
    return (fk - h < band_hz[0]) | (fk + h > band_hz[1])


def mode_evidence(fit, frf, coherence, rule, judge=None, sizes=None) -> Evidence:
    """Step 7 (module notes) for the poles of an LSFD ``fit`` of ``frf`` (its kind), ``judge``: which to test.

    Parameters
    ----------
    fit : ResidueFit                LSFD with ``parameters`` and ``normal_inverse``
    frf : ndarray complex (n_freq, n_outputs, n_inputs)   the fitted FRFs (kind of ``fit``)
    coherence : ndarray (n_freq, n_outputs, n_inputs) or None
    rule : AutoRule                 thresholds min_mpc, min_contribution, min_gain, min_coherence
    judge : ndarray of bool (n_modes,), optional   poles to judge (default all)
    sizes : ndarray of int (n_modes,), optional    orders in each pole's cluster (default: all equal)

    Returns
    -------
    Evidence
    """

    f = fit.frequency_hz
    H = np.asarray(frf)
    nf, n_o, n_i = H.shape
    m = fit.poles.size
    judge = np.ones(m, dtype=bool) if judge is None else np.asarray(judge, dtype=bool)
    df = float(np.median(np.diff(f))) if f.size > 1 else 0.0
    fk, _ = modal_from_poles(fit.poles)
    half = peak_halfwidth(fit.poles, df)
    x, Ninv = fit.parameters, fit.normal_inverse
    sizes = np.ones(m) if sizes is None else np.asarray(sizes, dtype=float)
    need_c = np.minimum(rule.min_contribution * sizes.max() / np.maximum(sizes, 1), max(0.5, rule.min_contribution))
    out = {n: np.full(m, np.nan) for n in ("contribution", "fit_gain", "mpc", "coherence")}
    keep = np.ones(m, dtype=bool)
    weak = np.zeros(m, dtype=bool)
    reasons, weak_reasons = [""] * m, [""] * m
    for k in np.flatnonzero(judge):
        near = np.abs(f - fk[k]) <= half[k]
        if not near.any():
            near = np.zeros(nf, dtype=bool)
            near[np.argmin(np.abs(f - fk[k]))] = True
        Hn = H[near].reshape(-1, n_o * n_i)
        Hk = synthesize_poles(f[near], fit.poles[k:k + 1], fit.residues[:, :, k:k + 1], fit.kind).reshape(-1, n_o * n_i)
        Ek = np.sum(np.abs(Hk) ** 2, axis=0)
        E = np.sum(np.abs(Hn) ** 2, axis=0)
        w = Ek / Ek.sum() if Ek.sum() > 0 else np.full(Ek.size, 1.0 / Ek.size)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(E > 0, np.minimum(Ek / np.where(E > 0, E, 1.0), 1.0), 0.0)
        out["contribution"][k] = float(np.sum(w * ratio))
        e = Hn - fit.synthesized[near].reshape(-1, n_o * n_i)
        if x is not None and Ninv is not None:
            S = [k, m + k]
            dx = -Ninv[:, S] @ np.linalg.lstsq(Ninv[np.ix_(S, S)], x[S], rcond=None)[0]
            Bn = _basis(2 * np.pi * f[near], fit.poles, fit.kind, fit.lower, fit.upper)
            e_without = e - Bn @ dx
            rss, rss_without = np.sum(np.abs(e) ** 2, axis=0), np.sum(np.abs(e_without) ** 2, axis=0)
            den = float(np.sum(w * rss))
            out["fit_gain"][k] = float(np.sum(w * rss_without)) / den if den > 0 else np.inf
        out["mpc"][k] = live_mpc(fit, k)
        g = 1.0 if coherence is None else np.mean(np.asarray(coherence)[near].reshape(-1, n_o * n_i), axis=0)
        out["coherence"][k] = float(np.sum(w * g))
        why = []
        if out["mpc"][k] < rule.min_mpc:
            why.append(f"MPC {out['mpc'][k]:.2f} < {rule.min_mpc:g}")
        if out["contribution"][k] < need_c[k]:
            why.append(f"contribution {out['contribution'][k]:.3f} < {need_c[k]:.3g}")
        if out["fit_gain"][k] < rule.min_gain:
            why.append(f"fit gain {out['fit_gain'][k]:.2f} < {rule.min_gain:g}")
        if out["coherence"][k] < rule.min_coherence:
            why.append(f"coherence {out['coherence'][k]:.2f} < {rule.min_coherence:g}")
        if len(why) == 1 and why[0].startswith("contribution"):       # weak at the reference, or a copy?
            weak[k], text = weak_mode(fit, k, near, half, sizes, {n: out[n][k] for n in out}, rule)
            weak_reasons[k] = text
            why = [] if weak[k] else [f"{why[0]}, not kept as weak: {text}"]
        keep[k] = not why
        reasons[k] = "; ".join(why)
    return Evidence(out["contribution"], out["fit_gain"], out["mpc"], out["coherence"], keep, tuple(reasons),
                    weak, tuple(weak_reasons), need_c)
