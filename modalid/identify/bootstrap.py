"""Bootstrap of a modal fit: resample the accepted hits of every point, refit, store the replicas.

A hammer test hits every point several times.  The hits of one point are
independent repetitions of the same measurement, so the scatter of the
identified modes over resamples of them is the sampling uncertainty of the fit
(Efron & Tibshirani 1993; the bootstrap of modal parameters of Pintelon,
Guillaume & Schoukens 2007 and Reynders, Pintelon & De Roeck 2008 compare it with
the linearised covariance).  docs/uncertainty.rst describes the scheme; this
module implements it:

1. **Resample** (:func:`resample_weights`): in every stratum -- the accepted
   hits of one input point that measured the same outputs -- draw as many hits
   as it has, with replacement, independently for every stratum.  A stratum of
   one hit cannot be resampled and is held fixed (reported).
2. **Small-sample correction** (default on): with n hits the plain bootstrap's
   variance of a mean is (n - 1)/n of the unbiased one (2/3 for three hits,
   which would shrink a 95 % interval to about 89 %).  The deviation of every
   resampled sum from the measured one is scaled by sqrt(n / (n - 1)), the
   "adjusted" resampling of Davison & Hinkley (1997, sec. 3.3 / 6.2.3): replica
   r uses the hit weights w_h = 1 + c (k_h - 1), k_h the number of times hit h
   was drawn, c = sqrt(n / (n - 1)).
3. **Re-estimate the FRFs** of every replica from the per-hit spectra of the
   FRF set (:class:`modalid.io.frf_set.HitSpectra`) with the set's estimator
   (H1, H2 or Hv) on the fitted band: G_ff = sum_h w_h |F_h|^2, G_xf = sum_h
   w_h X_h conj(F_h), G_xx = sum_h w_h |X_h|^2.
4. **Refit with the same settings and the same mode selection**:
   ``refit="local"`` (default) refines the poles the nominal fit selected on
   every replica at once (:func:`modalid.identify.refine_batch.refine_poles_batch`, the LSFD
   model with the poles free, on the identification's widened band with its
   out-of-band poles in the basis, unreported as there) and takes residues and mass-normalised shapes as
   :func:`modalid.identify.pipeline.identify` does; ``refit="full"`` reruns the
   whole identification (stabilisation diagram and automatic selection) on
   every replica.
   With the local refit, the nominal modes stored with the replicas are the
   same refit of the measured data (the *centre*): the replicas describe the
   sampling spread of that estimator, and on the synthetic campaigns of the
   tests its spread is up to twice smaller than that of the pLSCF pole the
   selection picked (variable projection is a maximum-likelihood fit for
   white noise, the pLSCF pole a linearised one), so intervals about the pLSCF
   value would not hold the truth as often as they say.  The pLSCF/LSFD
   values are kept in the extras (``plscf_natural_frequency_hz``,
   ``plscf_damping_ratio``); they differ from the refined ones by the
   refinement's model error (a constant upper residual standing for the modes
   above the band, ...) and by the noise.  A noise-free campaign gives
   replicas equal to the nominal modes.
5. **Match** every replica's modes to the nominal ones by frequency and MAC,
   distance d = |f - f0| / f0 + (1 - MAC(phi, phi0)) <= :data:`MATCH_DISTANCE`
   (one-to-one, least total distance); a mode no replica mode matches -- or a
   refinement that did not converge, lost its damping or left the band -- is
   recorded as missed (``matched`` False, NaN values), never dropped silently.

Without per-hit spectra (UFF FRFs, FRF sets of schema v1), ``source =
"fit-covariance"``: the replicas are refits of the fitted FRFs plus complex
Gaussian noise of the residuals' variance (per FRF, averaged over a tenth of
the band's lines: :func:`_line_variance`), a parametric bootstrap whose spread
is, to first order, the covariance s^2 (J^T J)^-1 of the least-squares fit.
It takes whatever the model does not fit for noise -- so a model error
(modes outside the band, leakage) widens it -- and it has no hit-to-hit
variation to go by.
"""
from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from modalid.errors import FitError
from modalid.identify.bootstrap_refit import (MATCH_DISTANCE, _accelerance, _check_distance, _full,  # noqa: F401
                                              _line_variance, _local, _match)
from modalid.identify.pipeline import identify
from modalid.identify.poles import band_lines
from modalid.identify.refine_batch import refine_poles_batch
from modalid.identify.residues import real_shapes, remove_window_damping
from modalid.identify.resample import replica_frfs, resample_weights, strata  # noqa: F401  (re-exported)
from modalid.synth import modal_from_poles
from modalid.settings import BootstrapSettings
from modalid.data.replicas import ModalReplicas, percentile_interval, replica_seed
from modalid.data import ModalModel

#: complex values (replicas x lines x FRFs) refined together in one batch (memory ~ 40 x this x 8 bytes)
BATCH_VALUES = 400_000
from modalid.settings.names import REFITS  # noqa: E402



@dataclass(frozen=True, eq=False)
class FitSpec:
    """What the bootstrap needs of a nominal fit (from an Identification, or :func:`local_fit`).

    Attributes
    ----------
    frf_set : FrfSet
    band_hz : (float, float)
    identified_poles : ndarray complex (m,)  selected poles of the (windowed) FRFs [rad/s]
    nominal : ModalModel                    the nominal modes (their order, points and shapes)
    driving_points : tuple of str           points the shapes were scaled with
    mode_scaled : ndarray of bool (m,)      the nominal mode is mass-normalised
    settings : dict                         lower_residual, upper_residual, max_damping
    extra_poles : ndarray complex (k,)      poles of the (windowed) FRFs fitted beyond the band's edges and not
                                            reported [rad/s]: in the refit's basis, as in the identification's
    fit_band_hz : (float, float) or None    the identification's widened band, which the refit uses when
                                            there are ``extra_poles`` (None: ``band_hz``)
    """

    frf_set: Any
    band_hz: tuple
    identified_poles: Any
    nominal: Any
    driving_points: tuple
    mode_scaled: Any
    settings: dict
    extra_poles: Any = ()
    fit_band_hz: Any = None

    @property
    def basis_poles(self) -> np.ndarray:
        """The refit's starting poles: the reported ones first, then the out-of-band ones."""
        return np.concatenate([np.asarray(self.identified_poles, complex).ravel(),
                               np.asarray(self.extra_poles, complex).ravel()])

    @property
    def refit_band_hz(self) -> tuple:
        """The widened band when the identification fitted poles beyond the edges (they model its margins);
        the requested band otherwise (a margin without its poles would only add misfit to the refit)."""
        if self.fit_band_hz is not None and np.asarray(self.extra_poles).size:
            return tuple(self.fit_band_hz)
        return tuple(self.band_hz)

    @classmethod
    def of(cls, ident) -> "FitSpec":
        """The spec of an :class:`modalid.identify.pipeline.Identification` (or a FitSpec itself)."""
        if isinstance(ident, cls):
            return ident
        rm = ident.real_modes
        scaled = rm.mode_scaled if rm.mode_scaled is not None else np.full(ident.n_modes, bool(rm.driving_points))
        st = ident.settings
        extra = getattr(ident, "out_of_band_identified_poles", None)
        if extra is None:       # an identification without them: back from the reported poles to the windowed FRFs'
            extra = np.asarray(ident.out_of_band_poles if ident.out_of_band_poles is not None else (), complex)
            tau = ident.frf_set.exponential_window_tau_s
            if tau and extra.size:
                extra = extra - 1.0 / tau
        extra = np.asarray(extra, complex).ravel()
        return cls(ident.frf_set, tuple(ident.band_hz), np.asarray(ident.identified_poles), ident.modal_model(),
                   tuple(rm.driving_points), np.asarray(scaled, bool),
                   {"lower_residual": bool(st.get("lower_residual", True)),
                    "upper_residual": bool(st.get("upper_residual", True)),
                    "max_damping": float(st.get("max_damping", 0.2))},
                   extra_poles=extra, fit_band_hz=tuple(st.get("fit_band_hz", ident.band_hz)))


def local_fit(frf_set, band_hz, poles, driving_points=None, lower: bool = True, upper: bool = True,
              max_damping: float = 0.2) -> FitSpec:
    """A nominal fit by the local refinement itself: poles refined from ``poles`` on the measured FRFs.

    The modes (ordered as ``poles``) of the LSFD model with free poles
    (:func:`modalid.identify.refine_batch.refine_poles_batch`), shapes as
    :func:`modalid.identify.pipeline.identify` gives them; the nominal of a
    bootstrap whose every replica is the same refit (its centre then equals it).

    Raises
    ------
    FitError   the refinement does not converge.
    """
    lines = band_lines(frf_set.frequency_hz, band_hz)
    f = frf_set.frequency_hz[lines]
    H = _accelerance(f, frf_set.frf[lines][None], frf_set.frf_kind)
    ref = refine_poles_batch(f, H, poles, "accelerance", lower=lower, upper=upper)
    if not ref.converged[0]:
        raise FitError("the local refinement of the poles did not converge", place="bootstrap.replicas")
    lam = remove_window_damping(ref.poles[0], frf_set.exponential_window_tau_s)
    fn, z = modal_from_poles(lam)
    modes = real_shapes(ref.residues[0], lam, frf_set.output_point_id, frf_set.input_point_id,
                        driving_points=driving_points, measured=frf_set.measured)
    ids = [p for p in frf_set.point_id if p in modes.point_id]
    table = {p: i for i, p in enumerate(frf_set.point_id)}
    nominal = ModalModel(fn, z, tuple(ids), frf_set.point_xy_m[[table[p] for p in ids]],
                         tuple(frf_set.point_region[table[p]] for p in ids),
                         modes.shape[[modes.point_id.index(p) for p in ids]], modes.mass_normalised)
    return FitSpec(frf_set, tuple(map(float, band_hz)), ref.poles[0], nominal, tuple(modes.driving_points),
                   np.asarray(modes.mode_scaled, bool),
                   {"lower_residual": bool(lower), "upper_residual": bool(upper), "max_damping": float(max_damping)})


@dataclass(frozen=True, eq=False)
class ModalBootstrap:
    """What :func:`bootstrap_modes` did.

    Attributes
    ----------
    replicas : ModalReplicas        for the model file
    modal : ModalModel              the nominal modes the replicas belong with (the local refit of the
                                    measured data, or the identification's own for a full refit)
    n_hits : int                    accepted hits resampled (0 for ``fit-covariance``)
    n_strata : int                  strata (input point x outputs measured) resampled
    fixed_points : tuple of str     input points with a single accepted hit (held fixed)
    """

    replicas: ModalReplicas
    modal: Any = None
    n_hits: int = 0
    n_strata: int = 0
    fixed_points: tuple = ()


def bootstrap_modes(ident, n_replicas, *, seed: int = 0, refit: str = "local", small_sample: bool = True,
                    identify_fn: Callable | None = None, progress=None) -> ModalBootstrap:
    """Replicas of the modes of an identification, by resampling its hits.

    Parameters
    ----------
    ident : modalid.identify.pipeline.Identification or FitSpec
        The nominal fit (its FRF set, band, selected poles and settings).
    n_replicas : int or BootstrapSettings
        N, at least 2 (40 gives the 95 % interval's ends to a few per cent of its
        width; 200 and more for the tails); or the :class:`modalid.settings.BootstrapSettings`
        (its replicas, seed and refit, instead of the keywords).
    seed : int
        Seed of the resampling (the same seed gives the same replicas).
    refit : "local" or "full"
        Refine the selected poles (fast, default) or rerun the whole
        identification on every replica, with the nominal fit's settings
        (``ident.fit_settings``; the FRF set it resamples is already the
        sign-flipped one).
    small_sample : bool
        The sqrt(n / (n - 1)) correction of the resampled deviations.
    identify_fn : callable FrfSet -> Identification, optional
        The identification to rerun (``refit="full"``) when ``ident`` carries no
        settings (a :class:`FitSpec`).
    progress : bool or None
        tqdm progress bar (None: on a terminal only).

    Returns
    -------
    ModalBootstrap

    Raises
    ------
    FitError
        Fewer than 2 replicas, an unknown refit, a full refit without
        ``identify_fn``.
    """
    n_replicas, seed, refit, identify_fn = _arguments(ident, n_replicas, seed, refit, identify_fn)
    rng = np.random.default_rng(seed)
    spec = FitSpec.of(ident)
    s = spec.frf_set
    band = tuple(spec.band_hz)
    lines = band_lines(s.frequency_hz, spec.refit_band_hz)      # the identification's widened band
    f_band = s.frequency_hz[lines]
    nominal = spec.nominal
    phi0 = np.asarray(nominal.mode_shape)
    f0 = nominal.natural_frequency_hz
    max_damping = spec.settings["max_damping"]
    R = int(n_replicas)
    settings: dict[str, Any] = {"match_distance": MATCH_DISTANCE, "band_hz": list(band),
                                "refit_band_hz": list(spec.refit_band_hz), "out_of_band_poles": int(spec.basis_poles.size
                                                                                                  - nominal.n_modes),
                                "estimator": s.estimator, "small_sample_correction": bool(small_sample)}
    n_hits = n_strata = 0
    fixed: tuple = ()
    if s.spectra is not None and s.spectra.n_used:
        source = "hits"
        groups = strata(s.spectra)
        n_hits, n_strata = s.spectra.n_used, len(groups)
        fixed = tuple(sorted({s.input_point_id[int(s.spectra.input_index[g[0]])] for g in groups if g.size < 2}))
        W = resample_weights(groups, s.spectra.n_used, R, rng, small_sample)
        settings.update(hits_resampled=n_hits, strata=n_strata, points_held_fixed=list(fixed))

        def replicas_of(rows):
            return replica_frfs(s, W[rows], lines)
        Hc, _ = replica_frfs(s, np.ones((1, s.spectra.n_used)), lines)
    else:
        source = "fit-covariance"
        settings["small_sample_correction"] = False
        H0 = s.frf[lines][None]
        cref = refine_poles_batch(f_band, _accelerance(f_band, H0, s.frf_kind), spec.basis_poles, "accelerance",
                            lower=spec.settings["lower_residual"], upper=spec.settings["upper_residual"])
        fit = cref.synthesized[0]                                          # accelerance (nf, no, ni)
        resid = _accelerance(f_band, H0, s.frf_kind)[0] - fit
        sd = np.sqrt(_line_variance(resid, cref.dof) / 2.0)               # per line and FRF, each part
        noise = rng.normal(size=(R,) + fit.shape) + 1j * rng.normal(size=(R,) + fit.shape)
        Hrep = fit[None] + sd[None] * noise                               # accelerance
        to_kind = 1.0 / _accelerance(f_band, np.ones((1, f_band.size, 1, 1)), s.frf_kind)
        settings["residual_std_mean"] = float(np.mean(sd))

        def replicas_of(rows):
            Hr = Hrep[rows] * to_kind
            return Hr, np.ones(Hr.shape)
        Hc = H0
    fc, zc, pc, nominal = _centre(spec, f_band, _accelerance(f_band, Hc, s.frf_kind), nominal, band, refit, settings)
    f0, phi0 = nominal.natural_frequency_hz, np.asarray(nominal.mode_shape)
    fr, zr, phi, ok = _replica_fits(spec, f_band, s, replicas_of, R, nominal, band, max_damping, refit, identify_fn,
                                    progress)
    ok, macs = _check_distance(f0, phi0, np.where(ok, fr, f0[None]), np.where(ok[:, None, :], phi, phi0[None]), ok)
    fr = np.where(ok, fr, np.nan)
    zr = np.where(ok, zr, np.nan)
    phi = np.where(ok[:, None, :], phi, np.nan)
    reps = ModalReplicas(natural_frequency_hz=fr, damping_ratio=zr, mode_shape=phi, matched=ok,
                         mac=np.where(ok, macs, np.nan), center_natural_frequency_hz=fc, center_damping_ratio=zc,
                         source=source, refit=refit, seed=seed, settings=settings)
    return ModalBootstrap(reps, nominal, n_hits, n_strata, fixed)


def _centre(spec, f_band, Hc_acc, nominal, band, refit, settings):
    """The interval's centre: the local refit of the measured FRFs (``refit="local"``) or the identification's own.

    Returns (frequency, damping, shapes, the nominal modal model with the centre in it).
    """
    f0, phi0 = nominal.natural_frequency_hz, np.asarray(nominal.mode_shape)
    if refit != "local":
        settings["nominal"] = "the identification's own"
        return f0.copy(), nominal.damping_ratio.copy(), phi0.copy(), nominal
    fc, zc, pc, okc, _ = _local(spec, f_band, Hc_acc, phi0, band, 1.0)
    if not okc[0].all():
        bad = ", ".join(f"{f0[k]:.2f}" for k in np.flatnonzero(~okc[0]))
        raise FitError(f"the local refit of the measured FRFs loses the mode(s) at {bad} Hz (a pole without "
                       f"damping or outside the band); use --bootstrap-refit full", place="bootstrap.replicas")
    fc, zc, pc = fc[0], zc[0], pc[0]
    extras = {**nominal.extras, "plscf_natural_frequency_hz": (f0, "Hz"),
              "plscf_damping_ratio": (nominal.damping_ratio, "1")}
    nominal = dataclasses.replace(nominal, natural_frequency_hz=fc, damping_ratio=zc, mode_shape=pc, extras=extras)
    settings["nominal"] = "local refit of the measured FRFs (pLSCF/LSFD values in extras plscf_*)"
    return fc, zc, pc, nominal


def _replica_fits(spec, f_band, s, replicas_of, R, nominal, band, max_damping, refit, identify_fn, progress):
    """Frequencies, dampings, shapes and the matched mask of every replica (R, ...), local or full refits."""
    from tqdm import tqdm

    phi0 = np.asarray(nominal.mode_shape)
    if refit != "local":
        H, coh = replicas_of(np.arange(R))
        return _full(spec, f_band, H, coh, nominal, identify_fn, progress)
    fr = np.full((R, nominal.n_modes), np.nan)
    zr, ok = fr.copy(), np.zeros(fr.shape, bool)
    phi = np.full((R,) + phi0.shape, np.nan)
    step = max(1, min(R, BATCH_VALUES // max(1, f_band.size * s.frf.shape[1] * s.frf.shape[2])))
    chunks = [np.arange(a, min(a + step, R)) for a in range(0, R, step)]
    for rows in tqdm(chunks, desc=f"bootstrap ({R} replicas)", unit="chunk",
                     disable=None if progress is None else not progress, leave=False):
        H, _ = replicas_of(rows)
        f, z, p, o, _ = _local(spec, f_band, _accelerance(f_band, H, s.frf_kind), phi0, band, max_damping)
        fr[rows], zr[rows], phi[rows], ok[rows] = f, z, p, o
    return fr, zr, phi, ok


# --------------------------------------------------------------------------- reporting


def shape_scale(shapes, axis=-2):
    """The norm of a mode shape over the points, sqrt(sum_i phi_i^2) [1/sqrt(kg)]."""
    return np.sqrt(np.sum(np.asarray(shapes, float) ** 2, axis=axis))


def format_replicas(modal, boot: ModalBootstrap, confidence: float = 0.95) -> str:
    """The mode table with every quantity's percentile interval (printed by ``modalid fit --bootstrap``).

    ``modal`` is the nominal the replicas belong with (``boot.modal``).
    """
    r = boot.replicas
    lo_f, hi_f = percentile_interval(r.natural_frequency_hz, confidence)
    lo_z, hi_z = percentile_interval(r.damping_ratio, confidence)
    sc = shape_scale(r.mode_shape)
    lo_s, hi_s = percentile_interval(sc, confidence)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)          # a mode every replica missed: NaN
        mac_min = np.nanmin(r.mac, axis=0)
    pct = f"{100 * confidence:g} %"
    if r.source == "hits":
        head = (f"bootstrap: {r.n_replicas} replicas from resampled hits ({boot.n_hits} accepted hits in "
                f"{boot.n_strata} strata), {r.refit} refit; {pct} percentile intervals")
    else:
        head = (f"bootstrap: {r.n_replicas} replicas from the covariance of the fit (no per-hit spectra in the FRF "
                f"set: parametric bootstrap of the fit residuals), {r.refit} refit; {pct} percentile intervals")
    if r.refit == "local":
        head += "; the modes stored are the local refit of the measured FRFs (pLSCF values in /modal/extras)"
    lines = [head,
             f"{'mode':>4}  {'frequency_hz':>12}  {pct + ' interval':>21}  {'damping_ratio':>13}  "
             f"{pct + ' interval':>17}  {'shape scale':>11}  {pct + ' interval':>15}  {'MAC':>5}  {'missed':>6}"]
    scale0 = shape_scale(modal.mode_shape)
    for k in range(modal.n_modes):
        lines.append(f"{k + 1:>4}  {modal.natural_frequency_hz[k]:12.4f}  [{lo_f[k]:9.4f}, {hi_f[k]:9.4f}]  "
                     f"{modal.damping_ratio[k]:13.5f}  [{lo_z[k]:7.5f}, {hi_z[k]:7.5f}]  {scale0[k]:11.4f}  "
                     f"[{lo_s[k]:6.3f}, {hi_s[k]:6.3f}]  {mac_min[k]:5.3f}  {int(r.missed[k]):>6}")
    lines.append(f"(shape scale: sqrt(sum phi_i^2) over the {r.n_points} points [1/sqrt(kg)]; MAC: the lowest "
                 f"MAC of a replica's shape with the nominal one; missed: replicas without a match within "
                 f"|df|/f + 1 - MAC <= {MATCH_DISTANCE:g})")
    if boot.fixed_points:
        lines.append(f"held fixed (one accepted hit, no scatter to resample): point(s) {', '.join(boot.fixed_points)}")
    return "\n".join(lines)


def _arguments(ident, n_replicas, seed, refit, identify_fn):
    """(N, seed, refit, identify_fn) of :func:`bootstrap_modes`' arguments, checked; a full refit without
    ``identify_fn`` reruns the identification with its own settings."""
    if isinstance(n_replicas, BootstrapSettings):
        n_replicas, seed, refit = n_replicas.replicas, n_replicas.seed, n_replicas.refit
    if refit == "full" and identify_fn is None and getattr(ident, "fit_settings", None) is not None:
        identify_fn = _rerun(ident.fit_settings)
    if isinstance(n_replicas, bool) or not isinstance(n_replicas, (int, np.integer)) or n_replicas < 2:
        raise FitError(f"needs at least 2 replicas, got {n_replicas!r}", place="bootstrap.replicas")
    if refit not in REFITS:
        raise FitError(f"must be one of {', '.join(REFITS)}, got {refit!r}", place="bootstrap.refit")
    if refit == "full" and identify_fn is None:
        raise FitError("a full refit needs the identification to rerun (an Identification with its settings, or "
                       "identify_fn)", place="bootstrap.refit")
    return int(n_replicas), replica_seed(seed), refit, identify_fn


def _rerun(settings) -> Callable:
    """The identification of a replica's FRF set with the nominal settings (the set is already sign-flipped)."""
    again = settings.replace(flip_response_sign=False)

    def fn(frf_set):
        return identify(frf_set, again, progress=False)
    return fn
