"""Bootstrap of a string-bed fit: resample the COR and static tests, refit, store the replicas.

Every COR shot and every static load point is an independent test, so the
string bed is refitted to N resamples of them -- with replacement, stratified
by kind of test (COR shots with a contact time, COR shots without, static
``ball_on_strings`` points, static ``ball`` points), each stratum keeping its
size -- with the same settings (law, e_BG model, law source, outlier rule) as
the nominal fit.  Every fitted number of the StringBed (:func:`modalid.data.replicas.fitted_numbers`:
the law's parameters, e_BG's intercept and slope, the ball's own law, and the
time domain's dynamic law when the fit gives one) is kept per replica in a
:class:`modalid.data.replicas.StringBedReplicas`.

The refit is any function ``fit(cor, static) -> StringBed`` of test arrays
(:class:`modalid.data.stringbed_tests.CorTests`, :class:`modalid.data.stringbed_tests.StaticTests`);
:func:`stringbed_refit` makes the one of :func:`modalid.stringbed.fit.identify_stringbed`
with the nominal settings, so a new law (or the dynamic law of the time domain)
is resampled the same way as soon as its fit returns it in the StringBed.

The time domain's dynamic law (``StringBed.dynamic``, fitted by integrating
every test: seconds a fit) is by default drawn from the covariance of its own
fit instead of refitted (``dynamic="covariance"``: log-normal draws of its
parameters with the fit's covariance; the resamples are refitted for the
seed's law only, a thousand times faster); ``dynamic="refit"`` refits it on
every resample with the nominal fit's family (``modalid stringbed
--bootstrap-timedomain-law``, ``[bootstrap] timedomain_law = "refit"``).

A resample whose refit fails (too few distinct tests for the law, an e_BG
leaving (0, 1]) is recorded as failed, not dropped silently.  Cases resampling
of a regression ("pairs" bootstrap, Efron & Tibshirani 1993, ch. 9) keeps each
test's speed with its rebound and contact time, so heteroscedastic scatter is
carried.  With n tests and p parameters the resampled fits scatter as
(n - p)/n of the unbiased variance (2/12 short for a two-parameter law of 12
contact times), so by default (``small_sample=True``) every replica's
deviation from the nominal is scaled by c = sqrt(n / (n - p)) t_{n-p}/z of the
fit it comes from (:func:`inflation`: the unbiased variance, and the Student
quantile of a 95 % interval; on a log scale for positive numbers,
theta_nom (theta*/theta_nom)^c, so a law stays a law), the parameter-level counterpart of the modified
residuals of Davison & Hinkley (1997) and of the hits' correction in
:mod:`modalid.identify.bootstrap`.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np

from modalid.errors import FitError, InputError, ToolkitError
from modalid.data.replicas import StringBedReplicas, fitted_numbers, percentile_interval, replica_seed
from modalid.data.stringbed_tests import CorTests, StaticTests
from modalid.stringbed.fit import identify_stringbed


@dataclass(frozen=True, eq=False)
class StringBedBootstrap:
    """What :func:`bootstrap_stringbed` did.

    Attributes
    ----------
    replicas : StringBedReplicas
    strata : dict name -> int     tests in every stratum resampled
    """

    replicas: StringBedReplicas
    strata: dict


from modalid.settings.names import DYNAMIC_MODES  # noqa: E402


def stringbed_refit(settings, nominal=None, dynamic: str = "refit") -> Callable:
    """``fit(cor, static) -> StringBed`` with the settings of a nominal :class:`StringBedFit` (``fit.settings``).

    When the nominal string bed carries the time domain's dynamic law, the
    refit keeps its family (elastic and hysteresis law, chosen once by the
    nominal fit's BIC): the same selection in every replica; with ``dynamic``
    other than "refit" the dynamic law is not refitted at all.
    """
    import inspect

    accepted = set(inspect.signature(identify_stringbed).parameters)
    kw = {k: v for k, v in dict(settings).items() if k in accepted and k not in ("cor", "static", "keep_tests")}
    dyn = getattr(nominal, "dynamic", None)
    if dynamic != "refit" and "timedomain_law" in accepted:
        kw["timedomain_law"] = False
    elif dyn is not None:
        if "timedomain_elastic" in accepted:
            kw["timedomain_elastic"] = dyn.elastic_law
        if "timedomain_damping" in accepted:
            kw["timedomain_damping"] = dyn.damping_law

    def fit(cor, static):
        return identify_stringbed(cor, static, keep_tests=False, **kw).stringbed
    return fit


def _take_cor(cor, idx):
    return CorTests(path=cor.path, line=cor.line[idx], inbound_speed_m_per_s=cor.inbound_speed_m_per_s[idx],
                    rebound_speed_m_per_s=cor.rebound_speed_m_per_s[idx], contact_time_s=cor.contact_time_s[idx],
                    peak_force_n=cor.peak_force_n[idx])


def _take_static(static, idx):
    return StaticTests(path=static.path, line=static.line[idx], force_n=static.force_n[idx],
                       deflection_m=static.deflection_m[idx], specimen=tuple(static.specimen[i] for i in idx))


def _strata(cor, static) -> dict:
    out = {"COR with contact time": ("cor", np.flatnonzero(cor.has_contact_time)),
           "COR without contact time": ("cor", np.flatnonzero(~cor.has_contact_time))}
    if static is not None:
        for spec in ("ball_on_strings", "ball"):
            out[f"static {spec}"] = ("static", np.flatnonzero(static.mask(spec)))
    return {k: v for k, v in out.items() if v[1].size}


#: the replicas' spread is calibrated for intervals of this two-sided level (the t-quantile factor of :func:`inflation`)
CALIBRATION_LEVEL = 0.95


def inflation(names, nominal, cor, static=None, settings=None, level=CALIBRATION_LEVEL) -> np.ndarray:
    """sqrt(n / (n - p)) t_{n-p} / z for every fitted number (n tests, p parameters of the fit it comes from).

    sqrt(n / (n - p)) makes the replicas' variance the unbiased one; the ratio of
    the Student t and normal quantiles at (1 + level)/2 makes their percentile
    interval the t-interval of a linear fit with an estimated variance (a 95 %
    interval from 12 tests is otherwise about 92 %): 1.12 for e_BG of 12 tests,
    1.04 for a two-parameter law of 27 tests.

    ``e_bg_*``: the COR tests, p = 1 (constant) or 2 (linear); ``params.*``: the
    tests the law was fitted to (contact times, static ``ball_on_strings``
    points or both, as ``settings['law_source']`` and the data say), p = the
    law's parameters; ``ball_params.*``: the static ``ball`` points; any other
    group (e.g. ``dynamic.*``): every COR test and static point, p = the group's
    numbers.  1 where n <= p + 1.
    """
    n_cor = len(cor)
    n_timed = int(cor.has_contact_time.sum())
    n_bos = int(static.mask("ball_on_strings").sum()) if static is not None else 0
    n_ball = int(static.mask("ball").sum()) if static is not None else 0
    src = (settings or {}).get("law_source", "auto")
    law_n = {"dynamic": n_timed, "static": n_bos}.get(src, n_timed + n_bos)
    groups: dict[str, int] = {}
    for name in names:
        g = name.split(".")[0] if "." in name else ("e_bg" if name.startswith("e_bg") else name)
        groups[g] = groups.get(g, 0) + 1
    out = np.ones(len(names))
    for k, name in enumerate(names):
        if name.startswith("e_bg"):
            n, p = n_cor, 1 if nominal.e_bg_model == "constant" else 2
        elif name.startswith("params."):
            n, p = law_n, groups["params"]
        elif name.startswith("ball_params."):
            n, p = n_ball, groups["ball_params"]
        else:
            n, p = n_cor + n_bos + n_ball, groups[name.split(".")[0]]
        if n > p + 1:
            from scipy import stats
            q = 0.5 * (1.0 + level)
            out[k] = float(np.sqrt(n / (n - p)) * stats.t.ppf(q, n - p) / stats.norm.ppf(q))
    return out


def bootstrap_stringbed(nominal, cor, static=None, fit: Callable | None = None, n_replicas: int = 200, *,
                        seed: int = 0, settings=None, small_sample: bool = True, dynamic: str = "covariance",
                        progress=None) -> StringBedBootstrap:
    """Replicas of a string bed by refitting resamples of its tests.

    Parameters
    ----------
    nominal : modalid.data.StringBed
        The fit of the tests themselves (which numbers are fitted, and the layout).
    cor : CorTests
    static : StaticTests, optional
    fit : callable (CorTests, StaticTests or None) -> StringBed, optional
        The refit; default :func:`stringbed_refit` of ``settings``.
    n_replicas : int
        N >= 2.
    seed : int
        Seed of the resampling.
    settings : dict, optional
        The nominal fit's settings (``StringBedFit.settings``), for the default refit.
    small_sample : bool
        Scale every replica's deviation from the nominal by :func:`inflation`.
    dynamic : {"covariance", "refit"}
        The time domain's dynamic law: drawn from its fit's covariance, or refitted
        on every resample (slow).
    progress : bool or None
        tqdm progress bar (None: on a terminal only).

    Returns
    -------
    StringBedBootstrap
    """
    from tqdm import tqdm

    if isinstance(n_replicas, bool) or not isinstance(n_replicas, (int, np.integer)) or n_replicas < 2:
        raise InputError(f"needs at least 2 replicas, got {n_replicas!r}", place="bootstrap.replicas")
    seed = replica_seed(seed)
    if dynamic not in DYNAMIC_MODES:
        raise InputError(f"must be one of {', '.join(DYNAMIC_MODES)}, got {dynamic!r}",
                         place="bootstrap.timedomain_law")
    if fit is None:
        fit = stringbed_refit(settings or {}, nominal, dynamic)
    names = tuple(fitted_numbers(nominal))
    drawn = tuple(n for n in names if n.startswith("dynamic.")) if dynamic == "covariance" else ()
    groups = _strata(cor, static)
    rng = np.random.default_rng(seed)
    R = int(n_replicas)
    values = np.full((R, len(names)), np.nan)
    failed = np.zeros(R, bool)
    reasons: dict[str, int] = {}
    for r in tqdm(range(R), desc=f"bootstrap string bed ({R} replicas)", unit="replica",
                  disable=None if progress is None else not progress, leave=False):
        pick = {"cor": [], "static": []}
        for _, (kind, idx) in groups.items():
            pick[kind].append(rng.choice(idx, size=idx.size, replace=True))
        c = _take_cor(cor, np.sort(np.concatenate(pick["cor"])))
        s = _take_static(static, np.sort(np.concatenate(pick["static"]))) if pick["static"] else None
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sb = fit(c, s)
        except ToolkitError as exc:
            failed[r] = True
            reasons[exc.problem[:80]] = reasons.get(exc.problem[:80], 0) + 1
            continue
        nums = fitted_numbers(sb)
        if any(n not in nums and n not in drawn for n in names):
            raise FitError("the refit of a resample returns a string bed of another form (a different law?)")
        values[r] = [nums.get(n, np.nan) for n in names]
    if failed.all():
        raise FitError(f"every one of the {R} refits failed (first reason: {next(iter(reasons))})",
                       file=cor.path, place="bootstrap.replicas")
    strata = {k: int(v[1].size) for k, v in groups.items()}
    info = {"strata": strata, "failed_reasons": reasons, "fit": dict(settings or {}),
            "small_sample_correction": bool(small_sample)}
    if drawn:
        cols = [names.index(n) for n in drawn]
        values[:, cols], info["dynamic_law"] = _dynamic_draws(nominal.dynamic, drawn, R, rng)
        values[failed] = np.nan
    elif getattr(nominal, "dynamic", None) is not None:
        info["dynamic_law"] = "refitted on every resample (the nominal family)"
    if small_sample:
        c = inflation(names, nominal, cor, static, settings)
        c[[names.index(n) for n in drawn]] = 1.0            # drawn from the covariance: no resampling deficit
        base = np.array([fitted_numbers(nominal)[n] for n in names])
        ok = ~failed
        positive = (base > 0) & np.all(values[ok] > 0, axis=0)        # scale positive numbers on a log scale
        with np.errstate(invalid="ignore", divide="ignore"):
            geo = base[None] * (values / np.where(positive, base, 1.0)[None]) ** c[None]
        values = np.where(positive[None], geo, base[None] + c[None] * (values - base[None]))
        info["inflation"] = dict(zip(names, map(float, c)))
    reps = StringBedReplicas(names=names, values=values, failed=failed, source="tests", seed=seed, settings=info)
    return StringBedBootstrap(reps, strata)


#: a dynamic law whose covariance gives a parameter a larger relative standard error is held at its fit
MAX_RELATIVE_SE = 1.0


def _dynamic_draws(dyn, drawn, n, rng) -> tuple:
    """(values (n, len(drawn)), words): log-normal draws of the dynamic law's parameters.

    log theta ~ N(log theta_hat, D^-1 C D^-1), D = diag(theta_hat) (the delta
    method).  A parameter whose relative standard error exceeds
    :data:`MAX_RELATIVE_SE` (the linearisation says nothing there) keeps its
    fitted value and the others are drawn from their marginal covariance;
    without a finite covariance every replica keeps the fitted law.  ``words``
    says which.
    """
    keys = [name.rsplit(".", 1)[1] for name in drawn]
    nominal = np.array([dyn.params[k] for k in keys])
    out = np.broadcast_to(nominal, (n, len(keys))).copy()
    names = list(dyn.covariance_names)
    held = "held at its fit in every replica ({}; refit it with --bootstrap-timedomain-law)"
    if dyn.covariance is None or not all(k in names for k in keys):
        return out, held.format("its fit has no covariance")
    idx = [names.index(k) for k in keys]
    with np.errstate(all="ignore"):
        C = np.asarray(dyn.covariance, float)[np.ix_(idx, idx)] / np.outer(nominal, nominal)
    C = 0.5 * (C + C.T)
    if not np.all(np.isfinite(C)):
        return out, held.format("its covariance is not finite")
    rel = np.sqrt(np.clip(np.diag(C), 0.0, None))
    keep = rel <= MAX_RELATIVE_SE
    if not keep.any():
        return out, held.format("its covariance leaves every parameter undetermined")
    w, V = np.linalg.eigh(C[np.ix_(keep, keep)])           # the determined parameters' marginal covariance
    L = V * np.sqrt(np.clip(w, 0.0, None))
    z = rng.standard_normal((n, int(keep.sum())))
    out[:, keep] = nominal[keep][None] * np.exp(z @ L.T)
    words = "drawn from the covariance of its fit (log-normal)"
    if not keep.all():
        bad = ", ".join(f"{k} ({r:.3g})" for k, r, ok in zip(keys, rel, keep) if not ok)
        words += (f"; held at the fit: {bad}, whose relative standard error exceeds {MAX_RELATIVE_SE:g} "
                  f"(refit with --bootstrap-timedomain-law)")
    return out, words


def format_stringbed_replicas(nominal, boot: StringBedBootstrap, confidence: float = 0.95) -> str:
    """Every fitted number with its percentile interval (printed by ``modalid stringbed --bootstrap``)."""
    r = boot.replicas
    lo, hi = percentile_interval(r.values, confidence)
    nums = fitted_numbers(nominal)
    strata = ", ".join(f"{n} {k}" for k, n in boot.strata.items())
    lines = [f"bootstrap: {r.n_replicas} replicas from resampled tests ({strata}); "
             f"{100 * confidence:g} % percentile intervals"
             + (f"; {int(r.failed.sum())} refit(s) failed" if r.failed.any() else "")]
    width = max(len(n) for n in r.names) if r.names else 4
    fixed = []
    for k, n in enumerate(r.names):
        col = r.values[~r.failed, k]
        if nums[n] == 0 and np.all(col == 0):
            fixed.append(n)           # a number the model holds at 0 (the slope of a constant e_BG)
            continue
        lines.append(f"  {n:<{width}}  {nums[n]:12.6g}  [{lo[k]:.6g}, {hi[k]:.6g}]")
    if fixed:
        lines.append(f"  ({', '.join(fixed)}: 0 in the model)")
    if "dynamic_law" in r.settings:
        lines.append(f"  the time domain's dynamic law: {r.settings['dynamic_law']}")
    return "\n".join(lines)
