"""String bed: COR and static lab tests -> :class:`modalid.data.StringBed`.

The public entry of the string-bed stage.  :func:`read_cor_tests` and
:func:`read_static_tests` read the lab CSVs (refusing bad rows by line);
:func:`identify_stringbed` runs every fit and keeps each stage in a frozen
:class:`StringBedFit`, whose ``stringbed`` goes into the racket model file.
The pure physics and fits (:func:`contact_time`, :func:`fit_law_contact_times`,
:func:`fit_law_static`, :func:`fit_e_bg`, :func:`synthesize_cor_tests`,
:func:`synthesize_static_tests`, ...) live in :mod:`modalid.stringbed.core` and
are re-exported here; :func:`default_stringbed` in
:mod:`modalid.stringbed.default`; plots in :mod:`modalid.stringbed.plots`.

Lab files (docs/formats.rst)
-------------------------------
COR tests, one row a shot on the head-clamped racket::

    inbound_speed_m_per_s,rebound_speed_m_per_s[,contact_time_s][,peak_force_n]

(an empty optional cell = not measured in that test).  Static tests::

    force_n,deflection_m,specimen      (specimen = ball | ball_on_strings)

How the fit goes
----------------
1. e_BG = v'/v of every test; e_BG(v) constant or linear by least squares
   (e_BG carries the error, the speed is the regressor).
2. The law of ball + strings from the tests with a contact time, fitted in the
   contact-time domain (the contact time carries the error: see
   :mod:`modalid.stringbed.core`); from static ``ball_on_strings`` points in
   force; both joined when both are given (``law_source="auto"``), with the
   disagreement between the separate fits reported.
3. The ball's own law from static ``ball`` points (stored as ``ball_law``), so
   the impact prediction can split the deformation into ball and strings.
4. Outliers: tests whose externally studentised residual exceeds
   max(3.5, t^-1(1 - 0.025/n; n - p - 1)) are flagged (about 5 % false flags
   per clean data set: a flag costs a look, a missed outlier a wrong model) (printed, stored in the tests
   table); they stay in the fit unless ``exclude_outliers=True``, which refits
   once without them.
"""
from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from modalid.data import StringBed
from modalid.errors import FitError, InputError, PhysicsWarning, ToolkitError, ValidationError
from modalid.data.stringbed_tests import SPECIMENS, CorTests, StaticTests
from modalid.physics.laws import LAWS
from modalid.stringbed.core import (  # noqa: F401  (re-exported: the public string-bed API)
    OUTLIER_Z, Disagreement, EbgFit, LawFit, compare_laws, cor_quantities,
    fit_e_bg, fit_law_combined, fit_law_contact_times, fit_law_static, flag_outliers, outlier_threshold, studentized_residuals, synthesize_cor_tests, synthesize_static_tests)
from modalid.stringbed.default import default_stringbed  # noqa: F401
from modalid.stringbed.dynamic import DAMPING_LAWS, ELASTIC_LAWS, DynamicFit, fit_dynamic_law

from modalid.settings.names import LAW_SOURCES  # noqa: E402,F401
from modalid.stringbed.summary import summary_lines
#: disagreement (in equivalent normal sigmas) above which a PhysicsWarning is given
DISAGREEMENT_SIGMA = 3.0


# --------------------------------------------------------------------------- result


@dataclass(frozen=True)
class Outlier:
    """A flagged test: where it is, what is off and whether it was excluded."""

    file: str
    line: int
    quantity: str          # "e_bg", "contact_time_s" or "force_n (ball_on_strings|ball)"
    value: float
    residual: float        # model - data, in the quantity's unit
    z: float               # studentised residual
    excluded: bool

    def describe(self) -> str:
        return (f"line {self.line}: {self.quantity} {self.value:.6g} off the fit by {-self.residual:+.3g} "
                f"(studentised {self.z:+.1f}); {'excluded from the fit' if self.excluded else 'kept in the fit'}")


@dataclass(frozen=True, eq=False)
class StringBedFit:
    """Every stage of a string-bed identification.

    Attributes
    ----------
    stringbed : StringBed        the model for the racket model file
    cor : CorTests
    static : StaticTests or None
    e_bg_fit : EbgFit
    dynamic_fit : LawFit or None   law from the COR contact times
    static_fit : LawFit or None    law from the static ball_on_strings points
    combined_fit : LawFit or None  joint fit (when both were given)
    ball_fit : LawFit or None      the ball's own law (static ball points)
    law_fit : LawFit               the fit stored (one of the above)
    law_source : str               "dynamic", "static" or "combined"
    disagreement : Disagreement or None  dynamic vs static
    outliers : tuple of Outlier
    settings : dict                the options used
    timedomain_fit : DynamicFit or None  the dynamic law of the time domain, fitted by
                                   integrating the tests (:mod:`modalid.stringbed.dynamic`)
    """

    stringbed: StringBed
    cor: CorTests
    static: StaticTests | None
    e_bg_fit: EbgFit
    dynamic_fit: LawFit | None
    static_fit: LawFit | None
    combined_fit: LawFit | None
    ball_fit: LawFit | None
    law_fit: LawFit
    law_source: str
    disagreement: Disagreement | None
    outliers: tuple
    settings: dict = field(default_factory=dict)
    timedomain_fit: DynamicFit | None = None

    def plot(self, what="e_bg", ax=None):
        """Draw one diagnostic of the fit (:mod:`modalid.stringbed.plots`): ``what`` = "e_bg",
        "force_stiffness", "static" or "timedomain_law" (this one on two axes); the Axes."""
        from modalid.stringbed import plots
        draw = {"e_bg": plots.plot_e_bg, "force_stiffness": plots.plot_force_stiffness, "static": plots.plot_static}
        if what == "timedomain_law":
            return plots.plot_timedomain_law(self, axes=ax)
        if what not in draw:
            raise ValueError(f"what must be one of {sorted(draw) + ['timedomain_law']}, got {what!r}")
        return draw[what](self, ax=ax)

    def fit_quality(self) -> dict:
        """JSON-ready numbers for the provenance group."""
        q = {"n_cor_tests": len(self.cor), "n_contact_times": int(self.cor.has_contact_time.sum()),
             "e_bg_residual_std": self.e_bg_fit.rms, "law_source": self.law_source,
             "outliers": [o.describe() for o in self.outliers]}
        if self.dynamic_fit:
            q["contact_time_residual_std_s"] = self.dynamic_fit.rms
        if self.static_fit:
            q["static_force_residual_std_n"] = self.static_fit.rms
        if self.ball_fit:
            q["ball_force_residual_std_n"] = self.ball_fit.rms
        if self.disagreement:
            d = self.disagreement
            q["static_vs_dynamic_sigma"] = d.sigma
            q["static_vs_dynamic_p_value"] = d.p_value
            q["static_vs_dynamic_contact_time_relative"] = d.contact_time_relative
        ratio = self.peak_force_ratio()
        if ratio is not None:
            q["peak_force_over_half_sine_median"] = ratio
        if self.timedomain_fit is not None:
            d = self.timedomain_fit.law
            q["timedomain_law"] = d.describe()
            q.update({f"timedomain_{k}": v for k, v in d.quality.items()})
        return q

    def peak_force_ratio(self) -> float | None:
        """Median measured peak force / half-sine pi F_mean / 2, or None without peak forces."""
        ok = self.cor.has_contact_time & np.isfinite(self.cor.peak_force_n)
        if not ok.any():
            return None
        _, _, F = cor_quantities(self.cor.inbound_speed_m_per_s[ok], self.cor.rebound_speed_m_per_s[ok],
                                 self.cor.contact_time_s[ok], self.stringbed.ball_mass_kg)
        return float(np.median(self.cor.peak_force_n[ok] / (math.pi * F / 2)))

    def summary(self) -> str:
        """The human summary the command prints."""
        return "\n".join(summary_lines(self))


# --------------------------------------------------------------------------- orchestrator


def _at(exc: ToolkitError, path):
    return exc.at(file=path)


def _outliers(path, lines, quantity, values, residuals, n_params, exclude):
    z = studentized_residuals(residuals, n_params)
    flag = np.abs(z) > outlier_threshold(z.size, n_params)
    rec = tuple(Outlier(file=str(path), line=int(lines[i]), quantity=quantity, value=float(values[i]),
                        residual=float(residuals[i]), z=float(z[i]), excluded=bool(exclude))
                for i in np.flatnonzero(flag))
    return flag, rec


def identify_stringbed(cor: CorTests, static: StaticTests | None = None, *, ball_mass_kg: float = 0.057,
                       law: str = "exponential", e_bg_model: str = "constant", law_source: str = "auto",
                       exclude_outliers: bool = False, keep_tests: bool = True, timedomain_law: bool = True,
                       timedomain_elastic: str = "auto", timedomain_damping: str = "auto") -> StringBedFit:
    """COR tests (and static tests) -> string-bed model, keeping every stage.

    Parameters
    ----------
    cor : CorTests
        From :func:`read_cor_tests`.
    static : StaticTests, optional
        From :func:`read_static_tests`.
    ball_mass_kg : float
        m_B of the tests [kg].
    law : {"exponential", "power"}
        Restoring-force law of ball + strings (and of the ball alone).
    e_bg_model : {"constant", "linear"}
    law_source : {"auto", "dynamic", "static", "combined"}
        Which fit of the law to store; "auto" joins dynamic and static when both
        are available, else takes the one there is.
    exclude_outliers : bool
        Refit once without the flagged tests (they are always flagged and listed).
    keep_tests : bool
        Store the test table (with the derived e_BG, K, F_mean and the flags) in
        ``StringBed.tests``.
    timedomain_law : bool
        Also fit the time domain's dynamic law by integrating the same tests
        (:func:`modalid.stringbed.dynamic.fit_dynamic_law`; tests excluded above
        stay excluded; static ball_on_strings points join unless
        ``law_source="dynamic"``), stored as ``StringBed.dynamic``.
    timedomain_elastic, timedomain_damping : str
        Its families ("auto": chosen by BIC).

    Returns
    -------
    StringBedFit

    Raises
    ------
    FitError
        Too few tests for a fit, no data for the law, a law that the tests do not
        determine, an e_BG(v) leaving (0, 1] inside the tested range.

    Warns
    -----
    PhysicsWarning
        Static and dynamic laws more than 3 sigma apart; a ball law that deflects
        more than ball + strings (the split would give negative string deformation).
    """
    if law not in LAWS:
        raise FitError(f"unknown law {law!r}; known: {', '.join(LAWS)}")
    if law_source not in LAW_SOURCES:
        raise FitError(f"unknown law source {law_source!r}; known: {', '.join(LAW_SOURCES)}")
    if not (math.isfinite(ball_mass_kg) and ball_mass_kg > 0):
        raise InputError(f"ball mass must be positive, got {ball_mass_kg}", place="stringbed.ball_mass_kg")
    m = float(ball_mass_kg)
    efit, excluded, outliers = _e_bg_step(cor, e_bg_model, exclude_outliers)
    ct = _contact_time_step(cor, law, m, law_source, exclude_outliers)
    excluded |= ct.excluded
    st = _static_step(static, law, law_source, exclude_outliers)
    outliers += ct.outliers + st.outliers
    ch = _law_step(cor, static, law, law_source, m, efit, ct, st)
    if st.ball is not None:
        _check_split(cor, static, law, m, st.ball, ch.chosen)
    sb = _stringbed(ch.chosen, efit, st.ball, m, cor, static, ch.source, excluded, ct.flag, e_flag_of(outliers, cor),
                    st.flag, keep_tests)
    tdf = None
    if timedomain_law:
        tdf = _timedomain_step(cor, static, law_source, m, excluded, st.use_bos, timedomain_elastic,
                               timedomain_damping)
        if tdf is not None:
            sb = dataclasses.replace(sb, dynamic=tdf.law)
    settings = {"ball_mass_kg": m, "law": law, "e_bg_model": e_bg_model, "law_source": law_source,
                "exclude_outliers": bool(exclude_outliers), "outlier_min_z": OUTLIER_Z,
                "timedomain_law": bool(timedomain_law), "timedomain_elastic": timedomain_elastic,
                "timedomain_damping": timedomain_damping}
    return StringBedFit(stringbed=sb, cor=cor, static=static, e_bg_fit=efit, dynamic_fit=ct.fit, static_fit=st.fit,
                        combined_fit=ch.combined, ball_fit=st.ball, law_fit=ch.chosen, law_source=ch.source,
                        disagreement=ch.disagreement, outliers=tuple(outliers), settings=settings, timedomain_fit=tdf)


def _e_bg_step(cor, e_bg_model, exclude):
    """1. e_BG(v), its outliers flagged (and excluded on request): (fit, excluded mask, outliers)."""
    v, e = cor.inbound_speed_m_per_s, cor.e_bg
    excluded = np.zeros(len(cor), bool)
    try:
        efit = fit_e_bg(v, e, e_bg_model)
        e_flag, rec = _outliers(cor.path, cor.line, "e_bg", e, efit.residuals, len(efit.names), exclude)
        if exclude and e_flag.any():
            excluded |= e_flag
            efit = fit_e_bg(v[~e_flag], e[~e_flag], e_bg_model)
    except FitError as exc:
        raise _at(exc, cor.path) from None
    return efit, excluded, list(rec)


@dataclass(frozen=True, eq=False)
class _ContactTimeStep:
    """2. The law from the contact times (Kawazoe eqs. 1-2), its outliers and the tests it used."""

    fit: LawFit | None
    flag: np.ndarray
    use: np.ndarray
    excluded: np.ndarray
    outliers: list


def _contact_time_step(cor, law, m, law_source, exclude) -> _ContactTimeStep:
    v, e, n = cor.inbound_speed_m_per_s, cor.e_bg, len(cor)
    timed = cor.has_contact_time
    dyn, flag, use, excluded, outliers = None, np.zeros(n, bool), timed.copy(), np.zeros(n, bool), []
    if timed.any() and law_source != "static":
        try:
            dyn = fit_law_contact_times(law, v[timed], e[timed], cor.contact_time_s[timed], m)
            f, rec = _outliers(cor.path, cor.line[timed], "contact_time_s", cor.contact_time_s[timed],
                               dyn.residuals, len(dyn.names), exclude)
            outliers += rec
            flag[np.flatnonzero(timed)[f]] = True
            if exclude and f.any():
                excluded |= flag
                use = timed & ~flag
                dyn = fit_law_contact_times(law, v[use], e[use], cor.contact_time_s[use], m, start=dyn.params)
        except FitError as exc:
            raise _at(exc, cor.path) from None
    return _ContactTimeStep(dyn, flag, use, excluded, outliers)


@dataclass(frozen=True, eq=False)
class _StaticStep:
    """3. The laws of the static tests: ball + strings and the ball alone, their outliers and used points."""

    fit: LawFit | None
    ball: LawFit | None
    flag: np.ndarray
    use_bos: np.ndarray | None
    outliers: list


def _static_step(static, law, law_source, exclude) -> _StaticStep:
    st = ball = use_bos = None
    flag = np.zeros(len(static) if static is not None else 0, bool)
    outliers = []
    for spec in (SPECIMENS if static is not None else ()):
        mk = static.mask(spec)
        if not mk.any() or (spec == "ball_on_strings" and law_source == "dynamic"):
            continue
        x, F = static.deflection_m[mk], static.force_n[mk]
        try:
            fit = fit_law_static(law, x, F)
            f, rec = _outliers(static.path, static.line[mk], f"force_n ({spec})", F, fit.residuals,
                               len(fit.names), exclude)
            outliers += rec
            flag[np.flatnonzero(mk)[f]] = True
            use = mk & ~(flag if exclude else np.zeros_like(flag))
            if exclude and f.any():
                fit = fit_law_static(law, static.deflection_m[use], static.force_n[use], start=fit.params)
        except FitError as exc:
            raise FitError(f"{spec} points: {exc.problem}", file=static.path) from None
        if spec == "ball":
            ball = fit
        else:
            st, use_bos = fit, use
    return _StaticStep(st, ball, flag, use_bos, outliers)


@dataclass(frozen=True, eq=False)
class _LawStep:
    """4. Which law is stored: its source, the combined fit and the static-vs-dynamic disagreement."""

    source: str
    chosen: LawFit
    combined: LawFit | None
    disagreement: Disagreement | None


def _law_step(cor, static, law, law_source, m, efit, ct: _ContactTimeStep, st: _StaticStep) -> _LawStep:
    dyn, sfit = ct.fit, st.fit
    if law_source == "auto":
        source = "combined" if (dyn and sfit) else "dynamic" if dyn else "static" if sfit else None
    else:
        source = law_source
    if source is None:
        raise FitError("no contact_time_s values in the COR tests and no static ball_on_strings points: the "
                       "restoring-force law cannot be fitted (add contact times, give --static, or use "
                       "'modalid stringbed --default')", file=cor.path)
    need = {"dynamic": dyn is not None, "static": sfit is not None, "combined": dyn is not None and sfit is not None}
    if not need[source]:
        what = {"dynamic": "contact_time_s values in the COR tests", "static": "static ball_on_strings points",
                "combined": "both contact times and static ball_on_strings points"}[source]
        raise FitError(f"law source '{source}' needs {what}", file=cor.path)
    comb = disagreement = None
    if dyn is not None and sfit is not None:
        v, e, use_t = cor.inbound_speed_m_per_s, cor.e_bg, ct.use
        try:
            comb = fit_law_combined(law, dyn, sfit, v[use_t], e[use_t], cor.contact_time_s[use_t], m,
                                    static.deflection_m[st.use_bos], static.force_n[st.use_bos])
        except FitError as exc:
            raise _at(exc, cor.path) from None
        mid = 0.5 * (efit.speed_min_m_per_s + efit.speed_max_m_per_s)
        disagreement = compare_laws(dyn, sfit, mid, float(efit(mid)), m)
        if disagreement.sigma > DISAGREEMENT_SIGMA:
            warnings.warn(f"the static and dynamic fits of the {law} law are {disagreement.sigma:.1f} sigma apart "
                          f"(contact time at {mid:.1f} m/s differs by "
                          f"{100 * disagreement.contact_time_relative:+.1f} %)"
                          f"; the stored law is the {source} fit", PhysicsWarning, stacklevel=3)
    chosen = {"dynamic": dyn, "static": sfit, "combined": comb}[source]
    return _LawStep(source, chosen, comb, disagreement)


def _check_split(cor, static, law, m, ball: LawFit, chosen: LawFit) -> None:
    """5. The ball alone must deflect less than ball + strings at every force of the tests (else a warning)."""
    timed = cor.has_contact_time
    v = cor.inbound_speed_m_per_s
    Fmax = []
    if timed.any():
        _, _, Fm = cor_quantities(v[timed], cor.rebound_speed_m_per_s[timed], cor.contact_time_s[timed], m)
        Fmax.append(float(np.max(Fm)) * math.pi / 2)
    if static is not None:
        Fmax.append(float(np.max(static.force_n)))
    Fgrid = np.linspace(0.0, max(Fmax), 200)[1:]
    xb = LAWS[law].deflection(Fgrid, **ball.params)
    xt = LAWS[law].deflection(Fgrid, **chosen.params)
    if np.any(xb >= xt):
        Fbad = float(Fgrid[np.argmax(xb >= xt)])
        warnings.warn(f"the ball's own law deflects as much as ball + strings from {Fbad:.0f} N on: splitting "
                      f"the deformation would give no string deformation there", PhysicsWarning, stacklevel=3)


def _timedomain_step(cor, static, law_source, m, excluded, use_bos, elastic, damping) -> DynamicFit | None:
    """6. The time domain's law, by integrating the same tests (excluded tests stay excluded)."""
    for name, val, known in (("time-domain elastic law", elastic, ELASTIC_LAWS),
                             ("time-domain hysteresis law", damping, DAMPING_LAWS)):
        if val != "auto" and val not in known:
            raise FitError(f"unknown {name} {val!r}; known: auto, {', '.join(known)}")
    use = ~excluded
    xs = fs = None
    if static is not None and law_source != "dynamic" and use_bos is not None and use_bos.any():
        xs, fs = static.deflection_m[use_bos], static.force_n[use_bos]
    if not (np.isfinite(cor.contact_time_s[use]).any() or xs is not None):
        return None
    what = f"integration of {int(use.sum())} COR test(s) in {cor.path}"
    if xs is not None:
        what += f" and {len(xs)} static point(s) in {static.path}"
    try:
        return fit_dynamic_law(cor.inbound_speed_m_per_s[use], cor.rebound_speed_m_per_s[use],
                               cor.contact_time_s[use], m, static_deflection_m=xs, static_force_n=fs,
                               elastic=elastic, damping=damping, source=what)
    except FitError as exc:
        raise FitError(f"time-domain law: {exc.problem}", file=cor.path) from None


def e_flag_of(outliers, cor: CorTests) -> np.ndarray:
    """Boolean per COR test: flagged as an e_BG outlier."""
    lines = {o.line for o in outliers if o.quantity == "e_bg"}
    return np.array([int(ln) in lines for ln in cor.line], dtype=bool)


def _stringbed(chosen: LawFit, efit: EbgFit, ball: LawFit | None, m, cor, static, source, excluded, tc_flag,
               e_flag, st_flag, keep_tests) -> StringBed:
    names = list(chosen.names) + list(efit.names)
    blocks = [chosen.covariance, efit.covariance]
    se = {**chosen.standard_errors, **efit.standard_errors}
    if ball is not None:
        names += [f"ball_{k}" for k in ball.names]
        blocks.append(ball.covariance)
        se.update({f"ball_{k}": v for k, v in ball.standard_errors.items()})
    size = sum(b.shape[0] for b in blocks)
    cov = np.zeros((size, size))
    i = 0
    for b in blocks:
        k = b.shape[0]
        cov[i:i + k, i:i + k] = b
        i += k
    tests = {}
    if keep_tests:
        e, K, F = cor_quantities(cor.inbound_speed_m_per_s, cor.rebound_speed_m_per_s, cor.contact_time_s, m)
        tests = {"line": np.asarray(cor.line), "inbound_speed_m_per_s": cor.inbound_speed_m_per_s,
                 "rebound_speed_m_per_s": cor.rebound_speed_m_per_s, "contact_time_s": cor.contact_time_s,
                 "peak_force_n": cor.peak_force_n, "e_bg": e, "stiffness_n_per_m": K, "mean_force_n": F,
                 "e_bg_outlier": e_flag, "contact_time_outlier": tc_flag, "excluded": excluded}
        if static is not None:
            tests.update({"static_line": np.asarray(static.line), "static_force_n": static.force_n,
                          "static_deflection_m": static.deflection_m,
                          "static_ball_specimen": static.mask("ball"), "static_outlier": st_flag})
    what = f"fit of {len(cor)} COR test(s) in {cor.path}"
    if static is not None:
        what += f" and {len(static)} static point(s) in {static.path}"
    try:
        return StringBed(law=chosen.law, params=chosen.params, e_bg_model=efit.model,
                         e_bg_intercept=efit.intercept, e_bg_slope_s_per_m=efit.slope_s_per_m,
                         speed_min_m_per_s=float(np.min(cor.inbound_speed_m_per_s)),
                         speed_max_m_per_s=float(np.max(cor.inbound_speed_m_per_s)), ball_mass_kg=m,
                         standard_errors=se, covariance=cov, covariance_names=tuple(names),
                         ball_law=ball.law if ball else None, ball_params=ball.params if ball else {},
                         source=f"{what}; law from the {source} fit", tests=tests)
    except ValidationError as exc:
        raise FitError(f"the fitted string bed is not physical: {exc.message}", file=cor.path) from None
