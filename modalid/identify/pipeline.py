"""Modal identification of an FRF set: poles -> stabilisation -> selection -> residues -> modes.

:func:`identify` is a thin orchestrator over the pure stages of
:mod:`modalid.identify.poles`, :mod:`modalid.identify.stabilization`,
:mod:`modalid.identify.residues`, :mod:`modalid.identify.evidence`,
:mod:`modalid.identify.scaling` and :mod:`modalid.identify.metrics`; the frozen
:class:`Identification` it returns keeps every stage (pole set, diagram,
selection, LSFD fit, evidence, real modes, metrics) and converts to the
``/modal`` group with :meth:`Identification.modal_model`.

Notes
-----
Every fit (pLSCF / LSCE poles, LSFD residues) is made on the FRFs converted
to accelerance (:func:`as_accelerance`): the least squares are unweighted, and
the accelerance gives every resonance a comparable weight; the synthesised FRFs
and fit errors are reported in the measured kind.

Poles are estimated, judged and refined on the band widened by ``edge_margin``
(15 % each side, within the data: :func:`modalid.identify.evidence.fit_band`);
the residues reported are fitted on the lines of the requested band with every
selected pole in the basis; modes outside the requested band stay in the fit
and are not reported, modes
whose peak crosses an edge of the band are reported with a flag.  With
``modes="auto"`` the LSFD is followed by the data check of
:mod:`modalid.identify.evidence` (step 7 of the rule) and refitted without the
poles it rejects (docs/identification_selection.rst).

The exponential window's damping (``sigma_w = 1 / tau``) is removed from the
selected poles after the fit: poles and residues are fitted to the windowed
FRFs (the window leaves the residues unchanged), the natural frequencies and
damping ratios reported are those of ``lambda + sigma_w``.

Every stage runs on one BLAS thread by default (``blas_threads``,
:mod:`modalid.identify.threads`): its matrices are small.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from modalid.data import ModalModel
from modalid.errors import FitError
from modalid.data import FrfSet
from modalid.identify.evidence import Evidence, cut_by_edge, fit_band, mode_evidence
from modalid.identify.metrics import fit_error, mpc
from modalid.identify.poles import PoleSet, band_lines, estimate_poles
from modalid.identify.refine import refine_poles
from modalid.identify.residues import ResidueFit, lsfd, remove_window_damping
from modalid.identify.scaling import RealModes, real_shapes
from modalid.identify.support import duplicates, near_misses, reference_weakness
from modalid.identify.stabilization import Diagram, Selection, select_auto, select_manual, stabilize
from modalid.synth import kind_factor, modal_from_poles
from modalid.identify.threads import DEFAULT_BLAS_THREADS, blas_threads  # noqa: F401
from modalid.settings.fit import DEFAULT_EDGE_MARGIN, DEFAULT_MAX_ORDER, FitSettings  # noqa: F401
from modalid.identify.table import format_table, mode_table

MAX_PASSES = 6            # step 7 passes: rejections and merged duplicates, each followed by a refit
REFINE_SPREAD = 0.05      # refine a pole when its cluster's damping ratios spread by more (IQR / median)


@dataclass(frozen=True, eq=False)
class Identification:
    """Everything :func:`identify` computed, stage by stage.

    Attributes
    ----------
    frf_set : FrfSet                   the input
    band_hz : (float, float)
    settings : dict                    :meth:`FitSettings.to_dict` and what the fit found (fit_band_hz,
                                       driving_points, rejected, notes, ...): the provenance
    fit_settings : FitSettings         the settings of the fit
    pole_set : PoleSet                 poles of every order
    diagram : Diagram                  stabilisation diagram
    selection : Selection              selected clusters / poles
    identified_poles : ndarray complex (n_modes,)  poles of the (windowed) FRFs [rad/s]
    poles : ndarray complex (n_modes,) poles with the window's damping removed [rad/s]
    natural_frequency_hz, damping_ratio : ndarray (n_modes,)
    residue_fit : ResidueFit           LSFD (fitted on the widened band; reported modes, lines of the band)
    real_modes : RealModes             real shapes at the union of output and input points
    mpc : ndarray (n_modes,)           modal phase collinearity of the residues
    evidence : Evidence or None        step 7 statistics of the reported modes (None: manual selection)
    cut_by_edge : ndarray of bool (n_modes,)  peak region crosses an edge of the band
    out_of_band_poles : ndarray complex       poles fitted outside the band, not reported [rad/s] (the window's
                                              damping removed; those it would leave undamped left out)
    rejected : tuple of (frequency_hz, reason)  in-band poles step 7 removed
    measured_direction : str           "x", "y", "z" or "none" (from the FRF set)
    notes : tuple of str               modes kept weak at the reference, poles merged as one mode, modes nearly
                                       lost (:mod:`modalid.identify.support`)
    out_of_band_identified_poles : ndarray complex  every pole fitted outside the band, of the (windowed) FRFs
    """

    frf_set: FrfSet
    band_hz: tuple
    settings: Mapping
    pole_set: PoleSet
    diagram: Diagram
    selection: Selection
    identified_poles: Any
    poles: Any
    natural_frequency_hz: Any
    damping_ratio: Any
    residue_fit: ResidueFit
    real_modes: RealModes
    mpc: Any
    evidence: Any = None
    cut_by_edge: Any = None
    out_of_band_poles: Any = None
    rejected: tuple = ()
    out_of_band_identified_poles: Any = None
    measured_direction: str = "none"
    extras: Mapping = field(default_factory=dict)
    notes: tuple = ()
    fit_settings: FitSettings | None = None

    @property
    def n_modes(self) -> int:
        return int(self.natural_frequency_hz.size)

    @property
    def fit_error(self) -> np.ndarray:
        return self.residue_fit.fit_error

    def modal_model(self) -> ModalModel:
        """The ``/modal`` group: frequencies, damping, shapes at the points, fit extras."""
        s = self.frf_set
        table = {p: i for i, p in enumerate(s.point_id)}
        ids = [p for p in s.point_id if p in self.real_modes.point_id]
        rows = [self.real_modes.point_id.index(p) for p in ids]
        rf = self.residue_fit
        extras = {
            "residues": (rf.residues, "m/(N s)"),
            "modal_residues": (self.real_modes.modal_residues, "1/kg"),
            "lower_residual": (rf.lower_residual, "1/kg"),
            "upper_residual": (rf.upper_residual, "m/N"),
            "mpc": (self.mpc, "1"),
            "fit_error": (rf.fit_error, "1"),
            "mode_fit_error": (self.mode_fit_error, "1"),
            "output_point_id": (np.array(s.output_point_id, dtype=object), "none"),
            "input_point_id": (np.array(s.input_point_id, dtype=object), "none"),
            "identified_pole_rad_per_s": (self.identified_poles, "rad/s"),
            "cluster_size": (self.selection.sizes, "1"),
            "mode_mass_normalised": (self.real_modes.mode_scaled.astype(np.int8), "1"),
            "mode_scale_reliable": (np.asarray(self.real_modes.scale_reliable).astype(np.int8), "1"),
            "mode_scale_point": (np.array(self.real_modes.scale_points, dtype=object), "none"),
            "mode_cut_by_band_edge": (np.asarray(self.cut_by_edge).astype(np.int8), "1"),
            "out_of_band_pole_rad_per_s": (np.asarray(self.out_of_band_poles, dtype=complex), "rad/s"),
        }
        und = self.real_modes.undetermined
        if not s.complete:              # several runs, an incomplete matrix: which FRFs, which values rest on noise
            extras["frf_measured"] = (s.measured_mask.astype(np.int8), "1")
            if und is not None:
                extras["mode_point_undetermined"] = (np.asarray(und)[rows].astype(np.int8), "1")
        if self.evidence is not None:
            extras.update({"mode_contribution": (self.evidence.contribution, "1"),
                           "mode_fit_gain": (self.evidence.fit_gain, "1"),
                           "mode_coherence": (self.evidence.coherence, "1")})
            if self.evidence.weak is not None:
                extras["mode_weak_at_reference"] = (np.asarray(self.evidence.weak).astype(np.int8), "1")
        return ModalModel(natural_frequency_hz=self.natural_frequency_hz, damping_ratio=self.damping_ratio,
                          point_id=tuple(ids), point_xy_m=s.point_xy_m[[table[p] for p in ids]],
                          point_region=tuple(s.point_region[table[p]] for p in ids),
                          mode_shape=self.real_modes.shape[rows], mass_normalised=self.real_modes.mass_normalised,
                          extras=extras, measured_direction=self.measured_direction)

    @property
    def mode_fit_error(self) -> np.ndarray:
        """Fit error near each mode (n_modes,) [-]: all FRFs, lines within f_k +- max(3 zeta_k f_k, 2 df).

        ``sum |H - H_fit|^2 / sum |H|^2`` over those lines (with the identified,
        windowed, damping: the band the data resolve around the peak).
        """
        rf = self.residue_fit
        f = rf.frequency_hz
        df = float(np.median(np.diff(f))) if f.size > 1 else 0.0
        H = self.frf_set.frf[np.isin(self.frf_set.frequency_hz, f)]
        fk, zk = modal_from_poles(self.identified_poles)
        out = np.empty(fk.size)
        for k in range(fk.size):
            near = np.abs(f - fk[k]) <= max(3 * zk[k] * fk[k], 2 * df)
            num = np.sum(np.abs(H[near] - rf.synthesized[near]) ** 2)
            den = np.sum(np.abs(H[near]) ** 2)
            out[k] = num / den if den > 0 else np.nan
        return out

    def plot(self, what="stabilization", ax=None, **kw):
        """Draw one plot of :mod:`modalid.identify.plots`: "stabilization", "frf" (output=, input=),
        "auto_mac" or "shape" (k=); returns the axes."""
        from modalid.identify import plots as plot_fit
        fns = {"stabilization": plot_fit.plot_stabilization, "frf": plot_fit.plot_frf_fit,
               "auto_mac": plot_fit.plot_auto_mac, "shape": plot_fit.plot_mode_shape}
        if what not in fns:
            raise ValueError(f"unknown plot {what!r}; known: {', '.join(fns)}")
        if what == "shape":
            return fns[what](self, kw.pop("k", 0), ax=ax)
        return fns[what](self, ax=ax, **kw)

    def mode_flags(self) -> list[str]:
        """Per mode: "E" peak cut by a band edge, "R" weak at the reference (kept on its own shape), "S" no
        reliable driving point, "W" wrong-sign driving residue, "U" shape undetermined at some points (several
        runs: measured only against references near its node)."""
        rm = self.real_modes
        weak = self.evidence.weak if self.evidence is not None and self.evidence.weak is not None else None
        out = []
        for k in range(self.n_modes):
            fl = ("E" if self.cut_by_edge is not None and self.cut_by_edge[k] else "")
            fl += "R" if weak is not None and weak[k] else ""
            if rm.driving_points:
                fl += "S" if not rm.scale_reliable[k] and rm.mode_scaled[k] else ""
                fl += "W" if not rm.mode_scaled[k] else ""
            if rm.undetermined is not None and np.any(rm.undetermined[:, k]):
                fl += "U"
            out.append(fl)
        return out

    def mode_table(self) -> list[dict]:
        """One dict a mode: frequency_hz, damping_ratio, mpc, fit_error (near the mode), cluster_orders, flags."""
        return mode_table(self)

    def format_table(self) -> str:
        """The mode table as printed by ``modalid fit`` (and the campaign summary)."""
        return format_table(self)


def as_accelerance(frequency_hz, frf, kind):
    """FRFs of any kind converted to accelerance, ``H (i w)^(2 - d)`` (the weighting of the fits).

    The poles and residues do not depend on the kind, but the unweighted least
    squares of pLSCF, LSCE and LSFD do: a receptance spans ``(f_max/f_min)^2``
    more dynamic range than an accelerance, whose resonance peaks
    ``phi_i phi_j / (2 zeta)`` do not fall with frequency, so every mode is
    fitted with a comparable weight and the mass line below the band is a
    constant (not a ``1/w^2`` curve that poles near the lower band edge would
    otherwise try to follow).
    """
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    H = np.asarray(frf, dtype=complex)
    if kind == "accelerance":
        return H
    return H * (kind_factor(w, "accelerance") / kind_factor(w, kind))[:, None, None]


def identify(frf_set: FrfSet, settings: FitSettings | Any = None, *, progress=None, **keywords) -> Identification:
    """Identify the modes of an FRF set in a band.

    Parameters
    ----------
    frf_set : FrfSet
    settings : FitSettings             every setting of the fit (:mod:`modalid.settings.fit`): the band [Hz]
                                       whose modes are reported, the model order, the pole estimator, the
                                       modes (automatic or approximate frequencies), the stability tolerances,
                                       the selection rule, the driving points, the edge margin, the refinement,
                                       the sign flip, the LSFD residuals, the BLAS threads
    progress : bool or None            progress bar (None: on a terminal only)
    **keywords                         instead of ``settings``: the band as the second argument and the
                                       fields as keywords (``identify(s, (150, 700), max_order=40)``;
                                       the former keywords ``driving_points`` and ``blas_threads_n`` are
                                       accepted)

    Returns
    -------
    Identification  (``settings`` holds :meth:`FitSettings.to_dict` and what the fit found; ``fit_settings``
                    the settings object)

    Notes
    -----
    With ``settings.refine`` and ``modes="auto"``, the poles the diagram leaves unsettled (damping ratios of
    the cluster's orders spread by more than 5 %, interquartile range over median) whose half-power band spans
    at least two lines are refined by nonlinear least squares on the FRFs (:mod:`modalid.identify.refine`);
    not with a manual subset of the modes (its fit misses the others).  With ``settings.flip_response_sign``
    every FRF (and every per-hit response spectrum) is multiplied by -1 first; the identification's
    ``frf_set`` is the flipped set.
    """
    settings = fit_settings(settings, **keywords)
    with blas_threads(settings.threads):
        return _identify(flip_response(frf_set) if settings.flip_response_sign else frf_set, settings, progress)


def fit_settings(settings=None, **keywords) -> FitSettings:
    """``settings`` itself, or the :class:`FitSettings` of a band and keywords (the former call of :func:`identify`)."""
    if isinstance(settings, FitSettings):
        if keywords:
            raise TypeError(f"identify() takes either FitSettings or keywords, not both ({', '.join(keywords)})")
        return settings
    if "driving_points" in keywords:
        keywords["driving_point"] = keywords.pop("driving_points")
    if "blas_threads_n" in keywords:
        keywords["blas_threads"] = keywords.pop("blas_threads_n") or 0
    band = keywords.pop("band_hz", settings)
    if band is None:
        raise TypeError("identify() needs FitSettings (or the band)")
    if keywords.get("modes") is not None and not isinstance(keywords["modes"], str):
        keywords["modes"] = tuple(keywords["modes"])
    if keywords.get("driving_point") is not None:
        keywords["driving_point"] = tuple(keywords["driving_point"])
    return FitSettings(band_hz=tuple(band), **keywords)


def flip_response(frf_set: FrfSet) -> FrfSet:
    """The FRF set with every FRF, and every per-hit response spectrum the bootstrap resamples, times -1
    (the hammer and the accelerometer taken along opposite directions)."""
    spectra = frf_set.spectra
    if spectra is not None:
        spectra = dataclasses.replace(spectra, response=-spectra.response)
    return dataclasses.replace(frf_set, frf=-frf_set.frf, spectra=spectra)


def _identify(frf_set, settings: FitSettings, progress) -> Identification:
    band_hz, max_order, method, modes = settings.band_hz, settings.max_order, settings.method, settings.modes
    tolerances, rule, driving_points = settings.tolerances, settings.rule, settings.driving_point
    lower_residual, upper_residual = settings.lower_residual, settings.upper_residual
    edge_margin, refine = settings.edge_margin, settings.refine
    band = (float(band_hz[0]), float(band_hz[1]))
    band_lines(frf_set.frequency_hz, band)                      # refuses an empty or too narrow band
    wide = fit_band(band, frf_set.frequency_hz, edge_margin)
    idx = band_lines(frf_set.frequency_hz, wide)
    f = frf_set.frequency_hz[idx]
    H = frf_set.frf[idx]
    Hw = as_accelerance(f, H, frf_set.frf_kind)
    coh = frf_set.coherence[idx]
    ps = estimate_poles(method, f, Hw, wide, max_order=max_order, progress=progress, measured=frf_set.measured)
    diagram = stabilize(ps, tolerances, f, Hw, "accelerance")
    if isinstance(modes, str):
        sel = select_auto(diagram, rule)
    else:
        sel = select_manual(diagram, list(modes), rule)
    sel = _sorted(sel, diagram)
    lam_id = diagram.poles[sel.index]
    fk = modal_from_poles(lam_id)[0]
    inside = (fk >= band[0]) & (fk <= band[1]) if sel.mode == "auto" else np.ones(fk.size, dtype=bool)
    fit = lsfd(f, Hw, lam_id, "accelerance", lower=lower_residual, upper=upper_residual)
    df = float(np.median(np.diff(f))) if f.size > 1 else 0.0
    ev, rejected, merged = None, [], []
    if sel.mode == "auto":                      # step 7 of the rule: the data must show the mode, once
        sel, lam_id, fk, inside, fit, ev, rejected, merged = _judge(sel, lam_id, fk, inside, fit, f, Hw, coh, rule,
                                                                    df, band, lower_residual, upper_residual)
    if not inside.any():
        raise FitError(f"no stable mode inside the band {band[0]:g}..{band[1]:g} Hz (only outside it: "
                       f"{', '.join(f'{x:.1f}' for x in fk)} Hz)", place="fit.band_hz")
    if refine and sel.mode == "auto":           # every mode in the fit
        fz = modal_from_poles(lam_id)
        unsettled = np.array([_damping_spread(diagram, c) > REFINE_SPREAD for c in sel.clusters], dtype=bool)
        lam_r = refine_poles(f, Hw, lam_id, "accelerance", lower_residual, upper_residual,
                             free=(2 * fz[1] * fz[0] >= 2 * df) & unsettled)
        if np.any(lam_r != lam_id):
            lam_id = lam_r
            fit = lsfd(f, Hw, lam_id, "accelerance", lower=lower_residual, upper=upper_residual)
    # the poles beyond the edges, reported with the window's damping removed where that leaves them damped: one
    # that the margin fitted with less damping than the window's own is no mode to report, and must not stop the fit
    oob_windowed = lam_id[~inside]
    tau = frf_set.exponential_window_tau_s
    corrected = oob_windowed + 1.0 / tau if tau else oob_windowed
    out_of_band = corrected[corrected.real < 0]
    # the residues reported: on the lines of the requested band, every selected pole in the basis (those of the
    # margin absorb the modes beyond the edges); the poles, the data check and the refinement used the widened band
    lines = (f >= band[0] - 1e-9 * band[1]) & (f <= band[1] + 1e-9 * band[1])
    f, H, Hw = f[lines], H[lines], Hw[lines]
    fit = lsfd(f, Hw, lam_id, "accelerance", lower=lower_residual, upper=upper_residual)
    fit = _reported(fit, inside, frf_set, band, H if frf_set.frf_kind != "accelerance" else Hw, f)
    sel = _subset(sel, inside)
    lam_id = lam_id[inside]
    lam = remove_window_damping(lam_id, frf_set.exponential_window_tau_s)
    fn, zeta = modal_from_poles(lam)
    modes_real = real_shapes(fit.residues, lam, frf_set.output_point_id, frf_set.input_point_id,
                             driving_points=driving_points, residue_stderr=fit.residue_stderr,
                             measured=frf_set.measured)
    m = lam.size
    mp = mpc(fit.residues.reshape(-1, m))
    notes = _notes(ev, fit, fn, sel.sizes, rule, merged)
    found = dict(settings.to_dict(), fit_band_hz=list(wide), exponential_window_tau_s=frf_set.exponential_window_tau_s,
                 driving_points=list(modes_real.driving_points), frf_kind=frf_set.frf_kind,
                 rejected=[f"{x:.3f} Hz: {r}" for x, r in rejected], measured_direction=_direction(frf_set),
                 notes=list(notes))
    return Identification(frf_set, band, found, ps, diagram, sel, lam_id, lam, fn, zeta, fit, modes_real, mp,
                          evidence=ev, cut_by_edge=cut_by_edge(lam_id, band, df), out_of_band_poles=out_of_band,
                          out_of_band_identified_poles=oob_windowed,
                          rejected=tuple(rejected), measured_direction=_direction(frf_set), notes=tuple(notes),
                          fit_settings=settings)


def _judge(sel, lam_id, fk, inside, fit, f, Hw, coh, rule, df, band, lower_residual, upper_residual):
    """Step 7 passes: merge the poles that are one mode, reject what the data do not show, refit; the evidence
    of the reported candidates."""
    rejected, merged = [], []
    for _ in range(MAX_PASSES):
        ev = mode_evidence(fit, Hw, coh, rule, judge=inside, sizes=sel.sizes)
        # one physical mode, one pole (modalid.identify.support): merged before judging, as a mode fitted twice
        # leaves each of its poles little to explain
        pairs = duplicates(fit, inside, sel.sizes, ev.fit_gain, df, rule)
        drop = inside & ~ev.keep
        if pairs:
            drop = np.zeros(fk.size, dtype=bool)
            drop[[d for d, _, _ in pairs]] = True
            merged += [t for _, _, t in pairs]
        elif drop.any():
            rejected += [(float(x), r) for x, r, d in zip(fk, ev.reason, drop) if d]
        else:
            break
        keep = ~drop
        sel, lam_id, fk, inside = _subset(sel, keep), lam_id[keep], fk[keep], inside[keep]
        if not inside.any():
            raise FitError(f"no stable pole inside the band {band[0]:g}..{band[1]:g} Hz passes the data check "
                           f"(step 7: {rejected[0][1]} at {rejected[0][0]:.2f} Hz, ...); lower --min-contribution "
                           f"/ --min-gain or widen --band-hz", place="fit.band_hz")
        fit = lsfd(f, Hw, lam_id, "accelerance", lower=lower_residual, upper=upper_residual)
        ev = None
    if ev is None:                          # the last pass removed a pole: the statistics of the rest
        ev = mode_evidence(fit, Hw, coh, rule, judge=inside, sizes=sel.sizes)
    ev = ev.subset(inside)
    return sel, lam_id, fk, inside, fit, ev, rejected, merged


def _notes(ev, fit, fn, sizes, rule, merged) -> list[str]:
    """The notes of the mode table: weak modes kept and why, poles merged, modes nearly lost."""
    if ev is None:
        return []
    out = []
    rho = reference_weakness(fit)
    for k in np.flatnonzero(ev.weak):
        out.append(f"weak at the reference: {fn[k]:.2f} Hz: its residues are {rho[k]:.2g} of the modes' median; "
                   f"kept for {ev.weak_reason[k]}; add a reference or move it to scale it reliably")
    out += [f"one mode: {t}" for t in merged]
    return out + near_misses(fn, ev, sizes, ev.need_contribution, rule)


def _damping_spread(diagram: Diagram, c) -> float:
    """Interquartile range over the median of the damping ratios of a cluster's poles [-]."""
    z = diagram.damping_ratio[np.asarray(c)]
    q1, q3 = np.percentile(z, [25, 75])
    med = float(np.median(z))
    return float((q3 - q1) / med) if med > 0 else 0.0


def _direction(frf_set) -> str:
    return str(getattr(frf_set, "measured_direction", "none") or "none")


def _sorted(sel: Selection, diagram: Diagram) -> Selection:
    order = np.argsort(diagram.poles[sel.index].imag)
    if np.all(order == np.arange(order.size)):
        return sel
    return Selection(sel.index[order], tuple(sel.clusters[i] for i in order), sel.sizes[order], sel.all_clusters,
                     sel.mode)


def _subset(sel: Selection, keep) -> Selection:
    keep = np.asarray(keep, dtype=bool)
    return Selection(sel.index[keep], tuple(c for c, k in zip(sel.clusters, keep) if k), sel.sizes[keep],
                     sel.all_clusters, sel.mode)


def _reported(fit: ResidueFit, inside, frf_set, band, H_kind, f) -> ResidueFit:
    """The LSFD of the reported modes on the lines of the band, synthesis and errors in the measured kind.

    The synthesis keeps every fitted term (out-of-band poles and residuals
    included); residues are those of the reported modes.
    """
    lines = (f >= band[0] - 1e-9 * band[1]) & (f <= band[1] + 1e-9 * band[1])
    synth = fit.synthesized[lines]
    if frf_set.frf_kind != "accelerance":      # same parameters; synthesis and error in the measured kind
        w = 2 * np.pi * f[lines]
        synth = synth * (kind_factor(w, frf_set.frf_kind) / kind_factor(w, "accelerance"))[:, None, None]
    return dataclasses.replace(fit, frequency_hz=f[lines], poles=fit.poles[inside],
                               residues=fit.residues[:, :, inside], residue_stderr=fit.residue_stderr[:, :, inside],
                               kind=frf_set.frf_kind, synthesized=synth,
                               fit_error=fit_error(H_kind[lines], synth, axis=0), parameters=None, normal_inverse=None)
