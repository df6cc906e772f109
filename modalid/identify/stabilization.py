"""Stabilisation diagram and the selection of physical poles.

Stability (against the previous model order)
--------------------------------------------
A pole of order n is compared with the poles of the previous order whose
frequency lies within ``frequency`` (relative); of those, the one with the
highest vector MAC is its match.  Status codes (the letters of the diagram):

- ``o`` no match within the frequency tolerance (new pole),
- ``f`` stable in frequency, ``|f - f'| / f' <= frequency`` (default 1 %),
- ``d`` also stable in damping, ``|zeta - zeta'| / zeta' <= damping`` (default 5 %),
- ``v`` stable in frequency and vector, ``1 - MAC(v, v') <= vector`` (default 2 %),
- ``s`` stable in all three.

The vector is the residue-shape vector of :mod:`modalid.identify.poles` (the mode
shape at the outputs times the participation factor at the inputs); for
LSCE it is fitted by LSFD for the poles that are stable in frequency and
damping (on at most 1024 lines).

Automatic selection (the documented rule, :class:`AutoRule`)
------------------------------------------------------------
1. Take the poles stable in frequency and vector (status ``s`` or ``v``,
   ``rule.levels``) with damping ratio below ``max_damping``.  The damping is
   the noisiest estimate of a lightly damped mode (a 0.3 % mode wanders by more
   than the 5 % tolerance from order to order under 2 % noise), so it does not
   decide membership; the reported damping is the cluster's median.
2. Sort them by frequency; a relative gap above ``cluster_distance`` between
   neighbours starts a new group (single linkage in frequency).
3. Within a group, average-linkage clustering with the distance
   ``d = |f_a - f_b| / max(f_a, f_b) + (1 - MAC(v_a, v_b))`` cut at
   ``cluster_distance`` (default 0.02): two modes a few per cent apart or
   closer, with different shapes, fall into different clusters.
   3b. Clusters that share (almost) no order and lie within the half-power
   half-bandwidth of each other are one pole whose vector drifted (a close
   neighbour appearing at higher orders): they are merged
   (:func:`merge_fragments`).
4. A cluster keeps at most one pole per order (the one nearest to the cluster's
   median frequency); its size is its number of orders.
5. A cluster is a physical mode when its size is at least
   ``max(min_orders, keep_fraction * largest size)`` (defaults 6 and 0.1: a
   5 %-damped mode among 0.2 % ones stabilises in only ~15 of 100 orders) and
   the median MPC of its vectors is at least ``min_mpc`` (0.6: the poles that
   model a band edge or the noise have random-phase vectors, MPC ~0.1).
6. Its representative pole is the member nearest to the cluster's median
   frequency and damping (relative distances added).
7. (:mod:`modalid.identify.evidence`, after the LSFD) the data must show the
   mode where it lives: the MPC of its residues, the share of the response its
   own term explains in the FRFs its shape dominates (``min_contribution``),
   what the fit loses without it (``min_gain``) and the coherence there
   (``min_coherence``); poles outside the requested band stay in the fit and
   are not reported (docs/identification_selection.rst).

Manual selection takes, for every approximate frequency, the cluster (steps
1-4, size at least ``min_orders``) with the nearest median frequency within
``window`` (relative, default 5 %); two frequencies may not name the same one.

References
----------
F. Magalhaes, A. Cunha, E. Caetano, "Online automatic identification of the
modal parameters of a long span arch bridge", MSSP 23 (2009) 316-329
(distance f + MAC, hierarchical clustering).
E. Reynders, J. Houbrechts, G. De Roeck, "Fully automated (operational) modal
analysis", MSSP 29 (2012) 228-250.
"""
from __future__ import annotations

import numpy as np

from modalid.errors import FitError
from modalid.identify.clustering import average_linkage, clusters, merge_fragments  # noqa: F401  (re-exported)
from modalid.identify.metrics import mpc
from modalid.identify.rules import STATUS, AutoRule, Diagram, Selection, Tolerances  # noqa: F401  (re-exported)
from modalid.identify.residues import lsfd


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > 0, v / np.where(n > 0, n, 1), 0)


def stabilize(pole_set, tolerances: Tolerances = Tolerances(), frequency_hz=None, frf=None, kind=None) -> Diagram:
    """Classify every pole of a :class:`modalid.identify.poles.PoleSet` against the previous order.

    ``frequency_hz``, ``frf`` and ``kind`` are needed only when the pole set has no
    vectors (LSCE): they are then fitted for the frequency-and-damping stable poles.
    """
    tol = tolerances
    n_vec = pole_set.n_outputs * pole_set.n_inputs
    have_vec = pole_set.vectors[0] is not None if pole_set.vectors else True
    per_order = []
    prev = None
    for i, lam in enumerate(pole_set.poles):
        f = np.abs(lam) / (2 * np.pi)
        z = -lam.real / np.abs(lam)
        vec = _unit(pole_set.vectors[i]) if have_vec else np.zeros((lam.size, n_vec), dtype=complex)
        st = np.full(lam.size, "o", dtype="<U1")
        match = np.full(lam.size, -1)
        if prev is not None and prev[0].size and lam.size:
            pf, pz, pv = prev
            rel = np.abs(f[:, None] - pf[None, :]) / pf[None, :]
            near = rel <= tol.frequency
            M = np.abs(vec.conj() @ pv.T) ** 2 if have_vec else np.where(near, 1 - rel, 0)
            score = np.where(near, M - 1e-9 * rel, -np.inf)
            j = np.argmax(score, axis=1)
            hit = np.isfinite(score[np.arange(lam.size), j])
            match[hit] = j[hit]
            for k in np.flatnonzero(hit):
                jj = j[k]
                dz = abs(z[k] - pz[jj]) / pz[jj] <= tol.damping
                dv = have_vec and (1 - M[k, jj]) <= tol.vector
                st[k] = "s" if (dz and dv) else "d" if dz else "v" if dv else "f"
        per_order.append((lam, f, z, vec, st, match))
        prev = (f, z, vec)
    if not have_vec:
        per_order = _lsce_vectors(per_order, tol, frequency_hz, frf, kind, n_vec)
    idx = np.concatenate([np.full(p[0].size, i) for i, p in enumerate(per_order)]).astype(int)
    cat = lambda j, dt=None: np.concatenate([p[j] for p in per_order]) if per_order else np.zeros(0, dt)  # noqa: E731
    vecs = np.vstack([p[3] for p in per_order]) if per_order else np.zeros((0, n_vec), complex)
    return Diagram(np.asarray(pole_set.orders), idx, cat(0, complex), cat(1, float), cat(2, float), vecs,
                   cat(4, "<U1"), tol)


def _lsce_vectors(per_order, tol, frequency_hz, frf, kind, n_vec):
    """Fit vectors of the f+d-stable poles by LSFD and upgrade their status to v / s."""

    if frf is None:
        return per_order
    f_all = np.asarray(frequency_hz)
    H = np.asarray(frf)
    step = max(1, int(np.ceil(f_all.size / 1024)))
    f_d, H_d = f_all[::step], H[::step]
    out = []
    prev_vec = None
    for lam, f, z, vec, st, match in per_order:
        cand = np.flatnonzero(st == "d")
        vec = vec.copy()
        if cand.size and 2 * f_d.size > 2 * cand.size + 4:
            fit = lsfd(f_d, H_d, lam[cand], kind)
            vec[cand] = _unit(fit.residues.reshape(n_vec, -1).T)
        st = st.copy()
        if prev_vec is not None:
            for k in np.flatnonzero(match >= 0):
                ok_v = (1 - abs(np.vdot(vec[k], prev_vec[match[k]])) ** 2) <= tol.vector and np.any(vec[k])
                if ok_v:
                    st[k] = "s" if st[k] == "d" else "v" if st[k] == "f" else st[k]
        out.append((lam, f, z, vec, st, match))
        prev_vec = vec
    return out


def _representative(diagram, c):
    fm = np.median(diagram.frequency_hz[c])
    zm = np.median(diagram.damping_ratio[c])
    d = np.abs(diagram.frequency_hz[c] - fm) / fm + np.abs(diagram.damping_ratio[c] - zm) / max(zm, 1e-12)
    return int(c[np.argmin(d)])


def cluster_mpc(diagram: Diagram, c) -> float:
    """Median modal phase collinearity of the vectors of a cluster (1 when the vectors are unknown)."""
    v = diagram.vectors[np.asarray(c)]
    if not np.any(v):
        return 1.0
    return float(np.median(mpc(v.T)))


def select_auto(diagram: Diagram, rule: AutoRule = AutoRule()) -> Selection:
    """Physical poles by the automatic rule (module docstring, steps 1-6)."""
    cl = clusters(diagram, rule)
    if not cl:
        raise FitError("no pole is stable in frequency, damping and vector; raise --max-order, widen the "
                       "tolerances or check the band", place="fit.modes")
    sizes = np.array([c.size for c in cl])
    need = max(rule.min_orders, rule.keep_fraction * sizes.max())
    long_enough = [c for c in cl if c.size >= need]
    if not long_enough:
        raise FitError(f"no cluster of stable poles spans {need:g} orders; raise --max-order or lower "
                       f"--min-orders / --keep-fraction", place="fit.modes")
    kept = [c for c in long_enough if cluster_mpc(diagram, c) >= rule.min_mpc]
    if not kept:
        best = max(cluster_mpc(diagram, c) for c in long_enough)
        raise FitError(f"no cluster of stable poles has a median MPC of {rule.min_mpc:g} (the best has "
                       f"{best:.3f}); lower --min-mpc or check the FRFs", place="fit.min_mpc")
    idx = np.array([_representative(diagram, c) for c in kept])
    return Selection(idx, tuple(kept), np.array([c.size for c in kept]), tuple(cl), "auto")


def select_manual(diagram: Diagram, approx_hz, rule: AutoRule = AutoRule()) -> Selection:
    """One physical pole near each approximate frequency [Hz] (module docstring)."""
    cl = [c for c in clusters(diagram, rule) if c.size >= rule.min_orders]
    med = np.array([np.median(diagram.frequency_hz[c]) for c in cl])
    chosen = []
    for F in approx_hz:
        F = float(F)
        if not cl:
            raise FitError(f"no stable pole within {rule.window:.0%} of {F:g} Hz", place="fit.modes")
        j = int(np.argmin(np.abs(med - F)))
        if abs(med[j] - F) > rule.window * F:
            raise FitError(f"no stable pole within {rule.window:.0%} of {F:g} Hz (nearest cluster at "
                           f"{med[j]:.2f} Hz)", place="fit.modes")
        if j in chosen:
            raise FitError(f"{F:g} Hz names the same mode ({med[j]:.2f} Hz) as another frequency",
                           place="fit.modes")
        chosen.append(j)
    order = sorted(chosen, key=lambda j: med[j])
    kept = [cl[j] for j in order]
    idx = np.array([_representative(diagram, c) for c in kept], dtype=int)
    return Selection(idx, tuple(kept), np.array([c.size for c in kept], dtype=int), tuple(cl), "manual")
