"""Agreement of the runs of a combined fit at the points they share.

A fit of several runs (:mod:`modalid.frf.combine`) gives every point one shape
value per mode.  Whether the runs agree where they overlap is a check of the
test, not of the fit: a sensor moved between the runs, a mass-loading
accelerometer, a different support or temperature show up as runs that
disagree at the same points.  :func:`run_agreement` refits each run's residues
alone with the combined fit's poles (LSFD, the same basis: every selected pole
and the residual terms, on the lines of the band), makes each run's own shapes
(:func:`modalid.identify.scaling.real_shapes`, scaled from the run's own
driving points when it has any) and compares every pair of runs on the points
they share.

Notes
-----
For runs a and b sharing the points S, mode k:

- ``MAC_k = (phi_a^T phi_b)^2 / (phi_a^T phi_a phi_b^T phi_b)`` over S
  (Allemang & Brown 1982), given where S holds at least two points;
- whether a run *sees* mode k: the RMS of its modal residues ``Re r_oik``
  is at least ``SEEN_SNR`` (5) times their median standard error (a run whose
  references all sit on the mode's node has residues of noise, ratio ~1) and
  at least ``VISIBLE`` (1e-3) of the largest run's RMS: the agreement with a
  run that does not see a mode is not judged;
- the scale ratio ``s_k = |phi_a^T phi_b| / phi_b^T phi_b`` over S (1 when the
  two runs' mass normalisations agree), given where both runs are
  mass-normalised reliably by driving points of their own (nan otherwise: a
  run without a driving point, or with its driving point near a node of the
  mode, is scaled through the others).

References
----------
R. J. Allemang, D. L. Brown, "A correlation coefficient for modal vector
analysis", IMAC I (1982) 110-116.
D. J. Ewins, *Modal Testing*, 2nd ed., Research Studies Press (2000), 6.6.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from modalid.errors import PhysicsWarning
from modalid.identify.residues import lsfd, real_shapes
from modalid.identify.scaling import VISIBLE, modal_residues
from modalid.identify.threads import DEFAULT_BLAS_THREADS, blas_threads
from modalid.frf.combine import combine_runs
from modalid.identify.pipeline import as_accelerance, identify

SEEN_SNR = 5.0


@dataclass(frozen=True, eq=False)
class RunAgreement:
    """Each run's own shapes and the agreement of every pair of runs that share points.

    Attributes
    ----------
    names : tuple of str (n_runs,)          the runs' files
    point_id : tuple of tuple of str        per run, the points of its own shapes
    shape : tuple of ndarray                per run, (n_points of the run, n_modes) [1/sqrt(kg)] where scaled
    scaled : ndarray of bool (n_runs, n_modes)   the run's own driving points mass-normalise the mode reliably
    seen : ndarray of bool (n_runs, n_modes)     the run's residues of the mode stand out of their noise
    pairs : ndarray of int (n_pairs, 2)     runs (a, b) sharing at least one point
    shared : tuple of tuple of str          per pair, the points they share
    mac : ndarray (n_pairs, n_modes)        MAC over the shared points (nan: fewer than two)
    scale_ratio : ndarray (n_pairs, n_modes)  scale of run a over run b at the shared points (nan: not both scaled)
    """

    names: tuple
    point_id: tuple
    shape: tuple
    scaled: Any
    seen: Any
    pairs: Any
    shared: tuple
    mac: Any
    scale_ratio: Any

    def extras(self) -> dict:
        """``/modal`` extras: run_file, run_pair, run_pair_shared_points, run_pair_mac, run_pair_scale_ratio."""
        return {"run_file": (np.array(self.names, dtype=object), "none"),
                "run_mode_scaled": (np.asarray(self.scaled).astype(np.int8), "1"),
                "run_mode_seen": (np.asarray(self.seen).astype(np.int8), "1"),
                "run_pair": (np.asarray(self.pairs, dtype=np.int64).reshape(-1, 2), "1"),
                "run_pair_shared_points": (np.array([len(s) for s in self.shared], dtype=np.int64), "1"),
                "run_pair_mac": (np.asarray(self.mac, float), "1"),
                "run_pair_scale_ratio": (np.asarray(self.scale_ratio, float), "1")}

    def format(self) -> str:
        """The agreement as printed by ``modalid fit RUN1 RUN2 ...``."""
        if not len(self.pairs):
            return "runs: no two runs share a point"
        lines = ["agreement of the runs at their shared points (each run's own shapes; mode: MAC / scale ratio a:b, "
                 "'-' where fewer than two points are shared or a run has no reliable driving point of its own; "
                 "'not in RUN' where a run's references sit on the mode's node):"]
        for (a, b), pts, m, r in zip(self.pairs, self.shared, self.mac, self.scale_ratio):
            cells = []
            for k, (x, y) in enumerate(zip(m, r)):
                blind = [self.names[n] for n in (a, b) if not self.seen[n, k]]
                cells.append(f"{k + 1}: not in {' or '.join(blind)}" if blind else
                             f"{k + 1}: {'-' if np.isnan(x) else f'{x:.3f}'} / {'-' if np.isnan(y) else f'{y:.3f}'}")
            lines.append(f"  {self.names[a]} : {self.names[b]} ({len(pts)} shared point(s)): " + ", ".join(cells))
        return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class RunsFit:
    """One identification of several runs: the fit, the combined set and the runs' agreement.

    Attributes
    ----------
    ident : Identification       the fit of ``combined.frf_set``
    combined : CombinedRuns      from :func:`modalid.frf.combine.combine_runs`
    agreement : RunAgreement or None   None for a single run
    """

    ident: Any
    combined: Any
    agreement: Any = None

    def modal_model(self, modal=None):
        """The ``/modal`` group (``modal``, default the fit's) with the agreement's extras."""
        import dataclasses
        modal = self.ident.modal_model() if modal is None else modal
        if self.agreement is None:
            return modal
        return dataclasses.replace(modal, extras={**modal.extras, **self.agreement.extras()})

    def settings(self) -> dict:
        """Provenance settings: ``runs`` (each run's file, outputs, inputs, kind, transposed) and ``runs_matrix``."""
        if len(self.combined.runs) < 2:
            return {}
        return {"runs": [r.describe() for r in self.combined.runs], "runs_matrix": self.combined.describe()}

    def format(self) -> str:
        """The combined set's line, the mode table and the agreement, as ``modalid fit RUN1 RUN2`` prints them."""
        parts = [self.combined.describe()] if len(self.combined.runs) > 1 else []
        parts.append(self.ident.format_table())
        if self.agreement is not None:
            parts.append(self.agreement.format())
        return "\n".join(parts)


def identify_runs(frf_sets, band_hz, names=None, **identify_kw) -> RunsFit:
    """Fit several runs together: :func:`~modalid.frf.combine.combine_runs`, then
    :func:`~modalid.identify.pipeline.identify` (keywords ``identify_kw``), then :func:`run_agreement`.

    Parameters
    ----------
    frf_sets : sequence of FrfSet        the runs
    band_hz : FitSettings or (float, float)  the fit's settings (then no keywords), or the band [Hz]
    names : sequence of str, optional    the runs' files (bookkeeping, refusals, provenance)

    Returns
    -------
    RunsFit
    """
    combined = combine_runs(frf_sets, names)
    ident = identify(combined.frf_set, band_hz, **identify_kw)
    threads = (band_hz.threads if hasattr(band_hz, "threads")          # FitSettings (modalid.settings)
               else identify_kw.get("blas_threads_n", DEFAULT_BLAS_THREADS))
    agreement = run_agreement(ident, combined, blas_threads_n=threads) if len(combined.runs) > 1 else None
    return RunsFit(ident, combined, agreement)


def run_agreement(ident, combined, blas_threads_n: int | None = DEFAULT_BLAS_THREADS) -> RunAgreement:
    """Each run's shapes with the combined fit's poles and the agreement of the runs (module notes).

    Parameters
    ----------
    ident : Identification     the fit of ``combined.frf_set``
    combined : CombinedRuns    from :func:`modalid.frf.combine.combine_runs`
    blas_threads_n : int or None  BLAS threads (default 1, as :func:`~modalid.identify.pipeline.identify`:
                                  the matrices are small; None: the libraries' default)

    Returns
    -------
    RunAgreement
    """
    with blas_threads(blas_threads_n):
        return _run_agreement(ident, combined)


def _run_agreement(ident, combined) -> RunAgreement:
    rf = ident.residue_fit
    f = rf.frequency_hz
    basis = np.concatenate([np.asarray(ident.identified_poles, complex),
                            np.asarray(ident.out_of_band_identified_poles, complex).ravel()])
    m = ident.n_modes
    lower, upper = bool(ident.settings.get("lower_residual", True)), bool(ident.settings.get("upper_residual", True))
    ids, shapes, scaled = [], [], np.zeros((len(combined.runs), m), dtype=bool)
    seen = np.zeros((len(combined.runs), m), dtype=bool)
    rms = np.zeros((len(combined.runs), m))
    lines = np.isin(combined.frf_set.frequency_hz, f)      # every run holds the combined set's lines, in order
    for n, run in enumerate(combined.runs):
        s = run.frf_set
        Hw = as_accelerance(f, s.frf[lines], s.frf_kind)
        fit = lsfd(f, Hw, basis, "accelerance", lower=lower, upper=upper)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhysicsWarning)
            rm = real_shapes(fit.residues[:, :, :m], ident.poles, s.output_point_id, s.input_point_id,
                             residue_stderr=fit.residue_stderr[:, :, :m], warn=False)
        rr = modal_residues(fit.residues[:, :, :m], ident.poles).real.reshape(-1, m)
        se = (2 * np.abs(np.asarray(ident.poles).imag) * fit.residue_stderr[:, :, :m].imag).reshape(-1, m)
        rms[n] = np.sqrt(np.mean(rr ** 2, axis=0))
        seen[n] = rms[n] >= SEEN_SNR * np.maximum(np.median(se, axis=0), 1e-300)
        ids.append(tuple(rm.point_id))
        shapes.append(np.asarray(rm.shape))
        if rm.driving_points:           # mass-normalised by its own driving points, reliably (not near a node)
            scaled[n] = np.asarray(rm.mode_scaled, dtype=bool) & np.asarray(rm.scale_reliable, dtype=bool)
    seen &= rms >= VISIBLE * rms.max(axis=0, keepdims=True)     # noise-free data: round-off is no mode
    pairs, shared, macs, ratios = [], [], [], []
    for a in range(len(ids)):
        for b in range(a + 1, len(ids)):
            pts = [p for p in ids[a] if p in ids[b]]
            if not pts:
                continue
            pa = shapes[a][[ids[a].index(p) for p in pts]]
            pb = shapes[b][[ids[b].index(p) for p in pts]]
            dot = np.sum(pa * pb, axis=0)
            na, nb = np.sum(pa * pa, axis=0), np.sum(pb * pb, axis=0)
            with np.errstate(invalid="ignore", divide="ignore"):
                mac = np.where((na > 0) & (nb > 0), dot ** 2 / (na * nb), np.nan) if len(pts) >= 2 else np.full(m, np.nan)
                ratio = np.where(scaled[a] & scaled[b] & (nb > 0), np.abs(dot) / nb, np.nan)
            pairs.append((a, b))
            shared.append(tuple(pts))
            macs.append(mac)
            ratios.append(ratio)
    return RunAgreement(tuple(combined.names), tuple(ids), tuple(shapes), scaled, seen,
                        np.array(pairs, dtype=int).reshape(-1, 2), tuple(shared),
                        np.array(macs, float).reshape(-1, m), np.array(ratios, float).reshape(-1, m))
