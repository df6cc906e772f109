"""What supports a candidate mode beyond step 7's thresholds: weak modes, duplicates, near misses.

Step 7 (:mod:`modalid.identify.evidence`) asks a candidate to explain a share
of the response where it lives.  Two lab set-ups break that test and one
breaks the rule "one column, one mode":

* **a mode weak at the reference** -- the accelerometer (or the shaker) sits
  near a node line of the mode, so every residue of the mode is 10-60 times
  smaller than its neighbours' and a stronger neighbour a few per cent away
  dominates its band in every FRF.  Its column of the diagram is long and
  vector-stable, removing it leaves a clear peak unexplained (high fit gain),
  and -- unlike a leakage or compensation pole, which models the skirt of the
  peak it helps to fit and so copies that peak's shape -- its residue vector
  has a shape of its own.  :func:`weak_mode` keeps such a candidate and says
  why (flag ``R``).
* **one mode fitted by two poles** -- FRFs that disagree on a frequency
  (a roving accelerometer's mass lowers the mode by a different amount in
  every FRF, a shaker run drifts) are fitted by two poles within each other's
  peak region with one shape.  :func:`duplicates` finds them: the
  better-supported pole is kept.  A close pair with independent shapes (a
  bending/torsion pair, two modes 10 % of their bandwidth apart seen by two
  references) stays two.
* **near misses** -- :func:`near_misses` names the kept modes that came within
  a factor of their thresholds, so a user knows which modes a little more
  noise would lose.

Notes
-----
Peak region of pole k: ``|f - f_k| <= h_k``, ``h_k = max(zeta_k f_k, 2 df)``
(:func:`modalid.identify.evidence.peak_halfwidth`, the half-power half-band).
Residue vector ``a_k``: the LSFD residues of the pole over every FRF
(n_outputs n_inputs).  MAC of a vector with the span of vectors ``B``:
``||P_B a||^2 / ||a||^2``, ``P_B`` the orthogonal projector on their span (the
MAC with the nearest combination; for one vector the ordinary MAC).

With fewer than 6 FRFs no shape can be told from another's (random vectors of
n components have a MAC of 1/n on average): no weak mode is kept.

A stronger neighbour of k is a pole j whose own term has more energy than
k's on k's peak lines and whose peak lies within ``neighbour_halfbands h_j`` of
f_k (a leakage pole sits in the skirt of the peak it fits).  The candidate is
no copy when the MAC of ``a_k`` with the span of its stronger neighbours'
vectors is below ``collinear_mac`` (0.9).

Weak at the reference: ``rho_k = mean_ij |r_ijk| / median_l mean_ij |r_ijl|``,
the mean modal residue of the mode relative to the median over the modes
(with one reference every residue of a mode carries its shape at the
reference).

References
----------
R. J. Allemang, "The modal assurance criterion -- twenty years of use and
abuse", Sound and Vibration 37 (2003) 14-23 (MAC above 0.9: one shape).
E. Reynders, J. Houbrechts, G. De Roeck, "Fully automated (operational) modal
analysis", MSSP 29 (2012) 228-250 (columns of the diagram, mode validation).
D. J. Ewins, *Modal Testing*, 2nd ed., Research Studies Press (2000), 3.13 and
6.4 (mass loading by transducers; a reference on a node misses the mode).
"""
from __future__ import annotations

import numpy as np

from modalid.identify.metrics import mac, mpc
from modalid.synth import modal_from_poles, synthesize_poles

LIVE_SIGMAS = 2.0         # a residue "lives" where it exceeds twice its LSFD standard error
WEAK_MIN_FRFS = 6         # a shape over fewer FRFs cannot be told from a neighbour's (random n-vectors: MAC 1/n)


def live_mpc(fit, k) -> float:
    """MPC of pole k's residues over the FRFs where they stand above the noise (|A| >= 2 se) [-].

    Low signal-to-noise lowers the MPC over every FRF: where the mode is at a node its residue is noise,
    of random phase.  With fewer than two such FRFs (or no standard errors) every FRF is used.
    """
    a = fit.residues[:, :, k].reshape(-1)
    if fit.residue_stderr is not None:
        se = np.abs(fit.residue_stderr[:, :, k].reshape(-1))
        live = np.abs(a) >= LIVE_SIGMAS * se
        if live.sum() >= 2:
            a = a[live]
    return float(mpc(a)[0])


def span_mac(a, B) -> float:
    """MAC of the vector ``a`` (n,) with the span of the columns of ``B`` (n, p) [-] (0 when p = 0)."""
    B = np.asarray(B, dtype=complex).reshape(a.size, -1)
    if B.shape[1] == 0 or not np.any(a):
        return 0.0
    Q, R = np.linalg.qr(B)
    keep = np.abs(np.diag(R)) > 1e-12 * np.max(np.abs(np.diag(R)))
    Q = Q[:, keep]
    p = Q.conj().T @ a
    return float(np.real(np.vdot(p, p)) / np.real(np.vdot(a, a)))


def stronger_neighbours(fit, k, near, halfwidth, rule) -> np.ndarray:
    """Indices of the poles whose own term outweighs pole k's on its peak lines ``near``, close to f_k."""
    f = fit.frequency_hz[near]
    fk, _ = modal_from_poles(fit.poles)
    n = fit.residues.shape[0] * fit.residues.shape[1]
    E = np.array([np.sum(np.abs(synthesize_poles(f, fit.poles[j:j + 1], fit.residues[:, :, j:j + 1],
                                                 fit.kind).reshape(-1, n)) ** 2) for j in range(fk.size)])
    close = np.abs(fk - fk[k]) <= rule.neighbour_halfbands * halfwidth
    out = (E > E[k]) & close
    out[k] = False
    return np.flatnonzero(out)


def weak_mode(fit, k, near, halfwidth, sizes, stats, rule):
    """Is candidate k, which failed only the contribution, a mode weak at the reference?

    Parameters
    ----------
    fit : ResidueFit             the LSFD of every candidate
    k : int                      the candidate
    near : ndarray of bool       its peak lines
    halfwidth : ndarray (n_modes,)  h_j of every pole [Hz]
    sizes : ndarray (n_modes,)   orders in each pole's cluster
    stats : dict                 its fit_gain, mpc, coherence
    rule : AutoRule

    Returns
    -------
    (bool, str)   kept, and why (or why not)
    """
    n_max = float(np.max(sizes))
    n_frf = fit.residues.shape[0] * fit.residues.shape[1]
    if n_frf < WEAK_MIN_FRFS:
        return False, f"{n_frf} FRFs cannot tell its shape from a neighbour's (at least {WEAK_MIN_FRFS})"
    if sizes[k] < rule.weak_min_orders * n_max:
        return False, f"column {int(sizes[k])} < {rule.weak_min_orders:g} x {int(n_max)} orders"
    if not stats["fit_gain"] >= rule.weak_min_gain:
        return False, f"fit gain {stats['fit_gain']:.1f} < {rule.weak_min_gain:g}"
    nb = stronger_neighbours(fit, k, near, halfwidth, rule)
    a = fit.residues[:, :, k].reshape(-1)
    B = fit.residues[:, :, nb].reshape(a.size, -1)
    copy = span_mac(a, B)
    fk, _ = modal_from_poles(fit.poles)
    who = ", ".join(f"{fk[j]:.2f}" for j in nb) or "none"
    if copy >= rule.collinear_mac:
        return False, f"its shape copies the stronger neighbour(s) at {who} Hz (MAC {copy:.2f})"
    return True, (f"column {int(sizes[k])} of {int(n_max)} orders, fit gain {stats['fit_gain']:.3g}, its own shape "
                  f"(MAC {copy:.2f} with the stronger neighbour(s) at {who} Hz)")


def reference_weakness(fit) -> np.ndarray:
    """rho_k: the mean modal residue of each pole over the median over the poles [-] (module notes)."""
    lam = np.asarray(fit.poles)
    r = np.abs(2 * lam.imag * fit.residues).reshape(-1, lam.size)
    level = r.mean(axis=0)
    med = float(np.median(level)) if level.size else 0.0
    return level / med if med > 0 else np.ones(lam.size)


def duplicates(fit, candidates, sizes, gains, df, rule):
    """Pairs of poles that are one mode: within each other's peak region, residue MACs >= collinear_mac.

    Returns
    -------
    list of (drop, keep, text), the nearest pair first; each pole at most once
    """
    fk, zk = modal_from_poles(fit.poles)
    h = np.maximum(zk * fk, 2 * df)                  # the peak region (modalid.identify.evidence.peak_halfwidth)
    n = fit.residues.shape[0] * fit.residues.shape[1]
    A = fit.residues.reshape(n, -1)
    idx = np.flatnonzero(candidates)
    pairs = []
    for ia, a in enumerate(idx):
        for b in idx[ia + 1:]:
            gap = abs(fk[a] - fk[b])
            if gap <= h[a] + h[b]:
                m = mac(A[:, a], A[:, b])
                if m >= rule.collinear_mac:
                    pairs.append((gap, a, b, m))
    out, used = [], set()
    for gap, a, b, m in sorted(pairs):
        if a in used or b in used:
            continue
        keep, drop = (a, b) if (sizes[a], gains[a]) >= (sizes[b], gains[b]) else (b, a)
        used |= {a, b}
        out.append((drop, keep, f"{fk[drop]:.2f} Hz is the mode at {fk[keep]:.2f} Hz fitted twice (residue MAC "
                                f"{m:.3f}, {gap:.2f} Hz apart their half-power bands overlap, {h[a] + h[b]:.2f} Hz): "
                                f"kept the better-supported pole ({int(sizes[keep])} orders, fit gain "
                                f"{gains[keep]:.3g}, against {int(sizes[drop])}, {gains[drop]:.3g})"))
    return out


def near_misses(fk, ev, sizes, need_c, rule) -> list[str]:
    """Notes on the kept modes that came within a factor of a threshold (2 for contribution and fit gain,
    0.1 for MPC and coherence, 1.5 for the column's length)."""
    need_n = max(rule.min_orders, rule.keep_fraction * float(np.max(sizes)))
    notes = []
    for k in range(fk.size):
        why = []
        if ev.weak is not None and ev.weak[k]:
            continue
        if ev.contribution[k] < 2 * need_c[k]:
            why.append(f"contribution {ev.contribution[k]:.3f}, threshold {need_c[k]:.3g}")
        if ev.fit_gain[k] < 3 * rule.min_gain:
            why.append(f"fit gain {ev.fit_gain[k]:.2f}, threshold {rule.min_gain:g}")
        if ev.mpc[k] < rule.min_mpc + 0.1:
            why.append(f"MPC {ev.mpc[k]:.2f}, threshold {rule.min_mpc:g}")
        if ev.coherence[k] < rule.min_coherence + 0.1:
            why.append(f"coherence {ev.coherence[k]:.2f}, threshold {rule.min_coherence:g}")
        if sizes[k] < 1.5 * need_n:
            why.append(f"column {int(sizes[k])} orders, threshold {need_n:g}")
        if why:
            notes.append(f"nearly lost: {fk[k]:.2f} Hz ({'; '.join(why)})")
    return notes
