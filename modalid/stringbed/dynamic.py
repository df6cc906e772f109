"""The dynamic string-bed law: fitted by integrating the ball against the clamped bed.

The seed's law (:mod:`modalid.stringbed.core`) is fitted through the seed's
relations K = pi^2 m_B / Tc^2 and F_mean = C sqrt(K) (eqs. 1-2), which treat the
pulse as the half sine of a linear spring.  That is right for the approximate
method, which uses the same relations, but a stiffening law fitted that way and
then integrated lasts about 1.6 times the measured contact time.  The time
domain integrates the law, so it gets its own law, fitted so that the
integration reproduces the tests.

The law (docs/stringbed_dynamic.rst)
------------------------------------
The ball (mass m_B) on the clamped bed, x the deformation of ball + strings::

    m_B x'' = -F,   F = max(0, F_el(x) + F_h(x, x', F_el))   while in contact,

with F_el a restoring-force law of :data:`modalid.physics.laws.LAWS` (``exponential``
alpha (e^{beta x} - 1) or ``power`` k x^p) and F_h a hysteresis term of
:data:`modalid.physics.laws.DAMPINGS`:

* ``hunt_crossley``  F_h = c F_el(x) x'                 (Hunt & Crossley 1975)
* ``kelvin_voigt``   F_h = d x'                          (the spring-dashpot of
  Goodwill & Haake's and Cross's ball models)
* ``power``          F_h = d (x / x_ref)^n x', x_ref = 10 mm  (Hunt & Crossley's
  lambda x^n x'; n = 0 is Kelvin-Voigt, n = p with a power spring is
  ``hunt_crossley``)
* ``hunt_crossley_force``  F_h = c F_ref (F_el(x) / F_ref)^n x', F_ref = 1 kN
  (n = 1 is ``hunt_crossley``, n = 0 Kelvin-Voigt with d = c F_ref)
* ``hunt_crossley_rate``  F_h = c F_el(x) sign(x') |x' / v_ref|^q, v_ref = 1 m/s
  (q = 1 is ``hunt_crossley``; q = 0 a rate-independent loop, loading on
  (1 + c) F_el and unloading on (1 - c) F_el, e^2 = (1 - c) / (1 + c)); like
  Hunt-Crossley its clamped COR does not depend on the mass, whatever q

The ball leaves when x returns to 0 or when F_el + F_h does (the strings cannot
pull the ball); a strain energy left in the bed at that moment is lost to the
ball (it is counted with the bed's loss).

The fit
-------
Residuals, one pair a COR test i (speed v_i, rebound v'_i, contact time Tc_i):
(e_int(v_i) - v'_i / v_i) / s_e and (Tc_int(v_i) / Tc_i - 1) / s_T, where
e_int, Tc_int come from integrating the law (:func:`modalid.physics.clamped.integrate_clamped`); static
ball-on-strings points add (F_el(x_j) - F_j) / s_F.  A test without a contact
time adds its e residual only.  The scales s_e, s_T, s_F start at 0.01,
1 % and 2 % of the largest static force; after a first fit of every candidate
family they are set to the residual standard deviations of the best candidate
(floored at 2e-4, 2e-4 and 0.1 % of the largest force), and the family
(elastic law x hysteresis law) with the lowest Bayesian information criterion
chi^2 + p ln(m) is refitted with them (families within 2 of it, which the COR
tests cannot tell apart, are told apart by the static tests when given: the one
whose F_el meets them best; Kass & Raftery 1995).  Parameters are fitted on a log scale
(p - 1 for a power exponent; the damping exponent n linearly in [0, 4]) by
trust-region least squares with a Jacobian from forward differences, all
perturbed parameter sets integrated in the batch of the residuals themselves
(:class:`modalid.stringbed.dynamic_problem.Problem`); the families' first fits stop at
a relative cost change of SCREEN_TOL, the chosen family's refit at 1e-10.  Covariance
s^2 (J^T J)^-1 with s^2 the weighted residual variance (m - p degrees of
freedom), mapped to the stored parameters.  More than MAX_TESTS tests (a
high-speed-camera campaign) are thinned to MAX_TESTS, evenly spread over the
speeds, with a note: a law of 4-5 parameters gains nothing from more but
narrower standard errors.

References
----------
K. H. Hunt, F. R. E. Crossley, "Coefficient of restitution interpreted as
damping in vibroimpact", J. Appl. Mech. 42 (1975) 440-445.
S. R. Goodwill, S. J. Haake, "Spring damper model of an impact between a
tennis ball and racket", Proc. IMechE C 215 (2001) 1331-1341.
R. Cross, "The bounce of a ball", Am. J. Phys. 67 (1999) 222-227.
Y. Kawazoe (seed), eqs. 1-2 (the relations the approximate method keeps).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from modalid.data import DynamicLaw
from modalid.errors import FitError
from modalid.physics.clamped import DEFAULT_STEPS, integrate_clamped
from modalid.physics.laws import DAMPINGS, LAWS
from modalid.stringbed.dynamic_problem import Family, Problem, covariance, evenly_by_speed, starts, step_sizes

from modalid.settings.names import DAMPING_LAWS, ELASTIC_LAWS  # noqa: E402,F401  (the keys of LAWS, DAMPINGS: tested)
from modalid.stringbed.core import fit_law_static
#: starting residual scales: e_BG [-], contact time [relative], static force [fraction of the largest]
SIGMA_START = (0.01, 0.01, 0.02)
#: floors of the residual scales (noise-free tests)
SIGMA_FLOOR = (2e-4, 2e-4, 1e-3)
#: BIC differences up to this are "not worth more than a bare mention" (Kass & Raftery 1995): families within it of
#: the best are told apart by the static tests, when there are any
BIC_TIE = 2.0
#: the most COR tests the law is integrated at: more (a high-speed-camera campaign) are thinned to this many, evenly
#: spread over the tested speeds; 4-5 parameters are then fixed far below the law's own misfit of the tests
MAX_TESTS = 200
#: tolerance of the families' first fits (the refit of the chosen one goes to 1e-10)
SCREEN_TOL = 1e-6
#: static points join the fit unless they raise the COR tests' chi-square beyond this upper-tail probability
STATIC_AGREEMENT_P = 0.0027


# --------------------------------------------------------------------------- result


@dataclass(frozen=True, eq=False)
class DynamicFit:
    """A fitted dynamic law and how its integration reproduces the tests.

    Attributes
    ----------
    law : modalid.data.DynamicLaw
    speed_m_per_s, e_bg, contact_time_s : ndarray (n,)
        The tests [m/s], [-], [s] (NaN where no contact time was measured).
    integrated_e_bg, integrated_contact_time_s, integrated_peak_force_n : ndarray (n,)
        The law integrated at each test's speed.
    static_deflection_m, static_force_n, integrated_static_force_n : ndarray (k,)
        Static ball-on-strings points and F_el there (empty without them).
    sigma : dict
        Residual scales used: ``e_bg``, ``contact_time_relative``, ``static_force_n``.
    candidates : tuple of dict
        Every family tried: ``family``, ``n_params``, ``chi2``, ``bic``, ``chosen``.
    n_integrations : int
        Batched integrations the fit took.
    notes : tuple of str
        What the fit decided that a user should know (static points left out).
    seconds : float
        Wall time of the fit [s].
    """

    law: DynamicLaw
    speed_m_per_s: np.ndarray
    e_bg: np.ndarray
    contact_time_s: np.ndarray
    integrated_e_bg: np.ndarray
    integrated_contact_time_s: np.ndarray
    integrated_peak_force_n: np.ndarray
    static_deflection_m: np.ndarray
    static_force_n: np.ndarray
    integrated_static_force_n: np.ndarray
    sigma: dict
    candidates: tuple
    n_integrations: int
    seconds: float
    notes: tuple = ()

    @property
    def e_bg_residual(self) -> np.ndarray:
        """Integrated - measured e_BG [-]."""
        return self.integrated_e_bg - self.e_bg

    @property
    def contact_time_relative_residual(self) -> np.ndarray:
        """Integrated / measured contact time - 1 [-] (NaN without a contact time)."""
        return self.integrated_contact_time_s / self.contact_time_s - 1.0


def _quality(e_res, t_res, f_res, n_tests) -> dict:
    t_ok = t_res[np.isfinite(t_res)]
    q = {"n_tests": float(n_tests), "n_contact_times": float(t_ok.size),
         "e_bg_rms": float(np.sqrt(np.mean(e_res ** 2))), "e_bg_max_abs": float(np.max(np.abs(e_res)))}
    if t_ok.size:
        q["contact_time_rms_relative"] = float(np.sqrt(np.mean(t_ok ** 2)))
        q["contact_time_max_relative"] = float(np.max(np.abs(t_ok)))
    if f_res.size:
        q["static_force_rms_n"] = float(np.sqrt(np.mean(f_res ** 2)))
    return q


# --------------------------------------------------------------------------- the fit


@dataclass(frozen=True, eq=False)
class _Tests:
    """The checked tests of one fit: COR tests (v, e, tc) and static points (xs, fs)."""

    v: np.ndarray
    e: np.ndarray
    tc: np.ndarray
    m: float
    xs: np.ndarray
    fs: np.ndarray
    steps: int
    seed_law: dict | None

    @property
    def timed(self) -> np.ndarray:
        return np.isfinite(self.tc)

    @property
    def n_timed(self) -> int:
        return int(self.timed.sum())

    @property
    def fmax(self) -> float:
        return float(np.max(np.abs(self.fs))) if self.fs.size else 1.0

    @property
    def cor_only(self) -> bool:
        """The integration must reproduce the contact times: static points only when too few are timed."""
        return self.n_timed >= 2


def _checked_tests(speed, rebound, contact_time, ball_mass_kg, static_deflection_m, static_force_n, steps,
                   seed_law) -> _Tests:
    v = np.asarray(speed, dtype=float).ravel()
    vr = np.asarray(rebound, dtype=float).ravel()
    tc = np.asarray(contact_time, dtype=float).ravel()
    if not (v.size == vr.size == tc.size) or v.size == 0:
        raise FitError("speeds, rebound speeds and contact times must be arrays of one length > 0")
    if not (np.all(v > 0) and np.all(vr > 0) and np.all(vr <= v)):
        raise FitError("COR tests need 0 < rebound speed <= inbound speed")
    xs = np.asarray(static_deflection_m if static_deflection_m is not None else [], dtype=float).ravel()
    fs = np.asarray(static_force_n if static_force_n is not None else [], dtype=float).ravel()
    if xs.size != fs.size:
        raise FitError("static deflections and forces differ in length")
    if not np.isfinite(tc).any() and xs.size < 2:
        raise FitError("the dynamic law needs contact times (contact_time_s) or static ball_on_strings points")
    return _Tests(v, vr / v, tc, float(ball_mass_kg), xs, fs, int(steps), seed_law)


def _thinned(T: _Tests, notes) -> _Tests:
    """At most MAX_TESTS of the tests, timed and untimed ones in proportion, each set evenly by speed."""
    n = T.v.size
    if n <= MAX_TESTS:
        return T
    timed = T.timed
    k_t = int(round(MAX_TESTS * timed.sum() / n))
    pick = np.sort(np.concatenate([np.flatnonzero(timed)[evenly_by_speed(T.v[timed], k_t)],
                                   np.flatnonzero(~timed)[evenly_by_speed(T.v[~timed], MAX_TESTS - k_t)]]))
    notes.append(f"integrated at {pick.size} of the {n} COR tests, evenly spread over the tested speeds "
                 f"{T.v.min():.1f}-{T.v.max():.1f} m/s: a law of 4-5 parameters is fixed by {pick.size}, more would "
                 f"only narrow its standard errors (those of the {pick.size} tests)")
    return _Tests(T.v[pick], T.e[pick], T.tc[pick], T.m, T.xs, T.fs, T.steps, T.seed_law)


def _families(elastic, damping):
    els = ELASTIC_LAWS if elastic == "auto" else (elastic,)
    dms = DAMPING_LAWS if damping == "auto" else (damping,)
    for name, known, what in ((els, LAWS, "restoring-force"), (dms, DAMPINGS, "hysteresis")):
        bad = [x for x in name if x not in known]
        if bad:
            raise FitError(f"unknown {what} law {bad[0]!r}; known: {', '.join(known)}")
    return [Family(a_, b_) for a_ in els for b_ in dms]


class _Counter:
    """Batched integrations a fit took."""

    def __init__(self):
        self.n = 0


def _fit_families(T, families, xs, fs, sigma, count):
    """Every family fitted from its grid of starts: {family: (problem, solution)} (failures left out)."""
    out = {}
    for fam in families:
        if T.v.size + T.n_timed + xs.size <= len(fam.names):
            continue
        st = starts(fam, T.v, T.e, T.tc, T.m, xs, fs, T.seed_law)
        h = step_sizes(fam, st[0], T.v, T.tc, T.m, T.steps)
        prob = Problem(fam, T.v, T.e, T.tc, T.m, xs, fs, h, sigma, T.steps)
        try:
            sol = prob.solve(st, SCREEN_TOL)
        except (ValueError, np.linalg.LinAlgError, FitError):
            count.n += prob.calls
            continue
        count.n += prob.calls
        out[fam] = (prob, sol)
    return out


def _split(T, prob, sol):
    """Unweighted residuals of a solution: e [-], contact time [relative], static force [N]."""
    r, n, k = sol.fun, T.v.size, T.n_timed
    return r[:n] * prob.sigma[0], r[n:n + k] * prob.sigma[1], r[n + k:] * prob.sigma[2]


def _scales(T, re, rt, rf):
    return (max(float(np.sqrt(np.mean(re ** 2))), SIGMA_FLOOR[0]),
            max(float(np.sqrt(np.mean(rt ** 2))) if rt.size else SIGMA_FLOOR[1], SIGMA_FLOOR[1]),
            max(float(np.sqrt(np.mean(rf ** 2))) if rf.size else SIGMA_FLOOR[2] * T.fmax, SIGMA_FLOOR[2] * T.fmax))


def _candidates(T, fits, n_res):
    """The residual scales of the best family and every family's chi^2 and BIC at those scales."""
    best = min(fits, key=lambda f_: float(fits[f_][1].fun @ fits[f_][1].fun))
    sig = _scales(T, *_split(T, *fits[best]))
    cands = []
    for fam, (prob, sol) in fits.items():
        re, rt, rf = _split(T, prob, sol)
        chi2 = float(np.sum((re / sig[0]) ** 2) + np.sum((rt / sig[1]) ** 2) + np.sum((rf / sig[2]) ** 2))
        k = len(fam.names)
        cands.append({"family": f"{fam.elastic} + {fam.damping}", "n_params": k, "chi2": chi2,
                      "bic": chi2 + k * math.log(n_res), "_fam": fam})
    return sig, cands


def _choose(T, fits, cands, notes):
    """The family of lowest BIC; among those within BIC_TIE of it, the one whose F_el meets the static tests best."""
    chosen = min(cands, key=lambda c: c["bic"])
    if not (T.cor_only and T.xs.size >= 2):
        return chosen
    # families the COR tests cannot tell apart (BIC within BIC_TIE of the best) differ in how the law carries over
    # to other masses; the static tests are independent evidence on the restoring force
    tied = [c for c in cands if c["bic"] <= chosen["bic"] + BIC_TIE]
    if len(tied) < 2:
        return chosen
    for c in tied:
        ep_, _ = c["_fam"].split(c["_fam"].values(fits[c["_fam"]][1].x))
        with np.errstate(all="ignore"):
            r_ = LAWS[c["_fam"].elastic].force(T.xs, **ep_) - T.fs
        c["static_rms_n"] = math.sqrt(float(r_ @ r_) / T.xs.size) if np.all(np.isfinite(r_)) else math.inf
    pick = min(tied, key=lambda c: (c["static_rms_n"], c["bic"]))
    if pick is not chosen and math.isfinite(pick["static_rms_n"]):
        notes.append(f"{pick['family']} chosen over {chosen['family']} (BIC {pick['bic'] - chosen['bic']:+.1f}, "
                     f"within {BIC_TIE:g}: the COR tests do not tell them apart): its restoring force meets "
                     f"the static tests at {pick['static_rms_n']:.1f} N rms, against "
                     f"{chosen['static_rms_n']:.1f} N")
        return pick
    return chosen


def _refit(T, fam, prob0, xs, fs, sigma, theta, count):
    """One family refitted from theta with new residual scales (step sizes from the integrated contact times)."""
    ep0, dp0 = fam.split(fam.values(theta))
    r0 = integrate_clamped(fam.elastic, ep0, fam.damping, dp0, T.v, T.m, steps=T.steps)
    count.n += 1
    h = np.where(np.isfinite(r0["contact_time_s"]), r0["contact_time_s"], prob0.h * T.steps) / T.steps
    prob = Problem(fam, T.v, T.e, T.tc, T.m, xs, fs, h, sigma, T.steps)
    sol = prob.solve([theta])
    count.n += prob.calls
    return prob, sol


def _join_static(T, fam, prob0, prob, sol, sig, count, notes):
    """The static points join the refit when they agree with the integrated COR tests (chi^2 test)."""
    from scipy import special

    try:
        s_f = max(fit_law_static(fam.elastic, T.xs, T.fs).rms, SIGMA_FLOOR[2] * T.fmax)
    except FitError:
        s_f = SIGMA_START[2] * T.fmax
    chi_cor = float(sol.fun @ sol.fun)
    pj, sj = _refit(T, fam, prob0, T.xs, T.fs, (sig[0], sig[1], s_f), sol.x, count)
    re, rt, _ = _split(T, pj, sj)
    chi_joint = float(np.sum((re / sig[0]) ** 2) + np.sum((rt / sig[1]) ** 2))
    limit = float(special.chdtri(len(fam.names), STATIC_AGREEMENT_P))
    if chi_joint - chi_cor <= limit:
        return pj, sj, True
    notes.append(f"the {T.xs.size} static ball_on_strings point(s) disagree with the integrated COR tests "
                 f"(joining them raises the tests' chi-square by {chi_joint - chi_cor:.1f}, above "
                 f"{limit:.1f}): the time-domain law is fitted to the COR tests alone (a string bed is "
                 f"stiffer in an impact than under a static load)")
    return prob, sol, False


def fit_dynamic_law(speed_m_per_s, rebound_speed_m_per_s, contact_time_s, ball_mass_kg, *, static_deflection_m=None,
                    static_force_n=None, elastic="auto", damping="auto", steps=DEFAULT_STEPS, source="fit",
                    seed_law=None) -> DynamicFit:
    """Fit the dynamic string-bed law to COR tests (and static tests) by integrating them.

    A pure function of arrays (the bootstrap calls it on resampled tests).

    Parameters
    ----------
    speed_m_per_s, rebound_speed_m_per_s : array_like (n,)
        Inbound and rebound speeds of the head-clamped COR tests [m/s].
    contact_time_s : array_like (n,)
        Measured contact times [s]; NaN where not measured.
    ball_mass_kg : float
        m_B [kg].
    static_deflection_m, static_force_n : array_like (k,), optional
        Static ball-on-strings points [m], [N] (they constrain F_el).
    elastic : {"auto", "exponential", "power"}
        Restoring-force law; "auto" tries both.
    damping : {"auto", "hunt_crossley", "kelvin_voigt", "power", "hunt_crossley_rate", "hunt_crossley_force"}
        Hysteresis law; "auto" tries all five.
    steps : int
        RK4 steps per contact time.
    source : str
        Text stored in the law.
    seed_law : dict, optional
        Elastic parameters to start from when there are neither contact times nor
        static points (no fit of F_el is then possible: refused).

    Returns
    -------
    DynamicFit

    Raises
    ------
    FitError
        Fewer tests than parameters, no contact time and no static points, a
        family whose integration does not reproduce the tests at all.

    Notes
    -----
    See the module docstring: BIC selection over the families, residual scales
    from the best candidate, covariance from the Jacobian of the integrated
    residuals.  The steps: the families on the tests (:func:`_fit_families`), the
    scales and the choice (:func:`_candidates`, :func:`_choose`), the refit with
    those scales (:func:`_refit`), the static points when they agree
    (:func:`_join_static`), the result (:func:`_result`).
    """
    t0 = time.perf_counter()
    T = _checked_tests(speed_m_per_s, rebound_speed_m_per_s, contact_time_s, ball_mass_kg, static_deflection_m,
                       static_force_n, steps, seed_law)
    families = _families(elastic, damping)
    count, notes, none = _Counter(), [], np.zeros(0)
    T = _thinned(T, notes)
    # 1. the families on the COR tests alone when they have contact times (the integration must reproduce them);
    #    the static points only when there are too few contact times to fix the restoring force
    sx, sf = (none, none) if T.cor_only else (T.xs, T.fs)
    fits = _fit_families(T, families, sx, sf, (SIGMA_START[0], SIGMA_START[1], SIGMA_START[2] * T.fmax), count)
    if not fits:
        raise FitError(f"{T.v.size} COR test(s) cannot fit a dynamic law (need more tests than its parameters)")
    n_res = T.v.size + T.n_timed + sx.size
    sig, cands = _candidates(T, fits, n_res)
    fam = _choose(T, fits, cands, notes)["_fam"]
    prob0, sol0 = fits[fam]
    # 2. refit with the residual scales of the best candidate; 3. the static points join when they agree
    prob, sol = _refit(T, fam, prob0, sx, sf, sig, sol0.x, count)
    used_static = sx.size > 0
    if T.cor_only and T.xs.size >= 2:
        prob, sol, used_static = _join_static(T, fam, prob0, prob, sol, sig, count, notes)
        n_res += T.xs.size if used_static else 0
    return _result(T, fam, prob, sol, n_res, sig, used_static, cands, count, notes, source, t0)


def _result(T, fam, prob, sol, n_res, sig, used_static, cands, count, notes, source, t0) -> DynamicFit:
    """The fitted law with its covariance, integrated once more at the tests' speeds."""
    cov = covariance(prob, sol, n_res)
    vals = {k: float(val) for k, val in fam.values(sol.x).items()}
    ep, dp = fam.split(vals)
    final = integrate_clamped(fam.elastic, ep, fam.damping, dp, T.v, T.m, steps=T.steps)
    count.n += 1
    e_int, tc_int = final["cor"], final["contact_time_s"]
    if not np.all(np.isfinite(e_int)) or not np.all(np.isfinite(tc_int)):
        raise FitError(f"the fitted {fam.elastic} + {fam.damping} law does not separate at every tested speed")
    xs, fs = T.xs, T.fs
    f_int = LAWS[fam.elastic].force(xs, **ep) if xs.size else np.zeros(0)
    quality = _quality(e_int - T.e, tc_int / T.tc - 1.0, f_int - fs, T.v.size)
    quality.update({"sigma_e_bg": sig[0], "sigma_contact_time_relative": sig[1],
                    "static_points_used": float(xs.size if used_static else 0)})
    names = fam.names
    se = {k: float(math.sqrt(max(cov[j, j], 0.0))) for j, k in enumerate(names)}
    law = DynamicLaw(elastic_law=fam.elastic, elastic_params=ep, damping_law=fam.damping, damping_params=dp,
                     ball_mass_kg=T.m, standard_errors=se, covariance=cov, covariance_names=names, source=source,
                     quality=quality)
    for c in cands:
        c["chosen"] = c["_fam"] == fam
        del c["_fam"]
    return DynamicFit(law=law, speed_m_per_s=T.v, e_bg=T.e, contact_time_s=T.tc, integrated_e_bg=e_int,
                      integrated_contact_time_s=tc_int, integrated_peak_force_n=final["peak_force_n"],
                      static_deflection_m=xs, static_force_n=fs, integrated_static_force_n=f_int,
                      sigma={"e_bg": sig[0], "contact_time_relative": sig[1],
                             "static_force_n": float(prob.sigma[2]) if used_static else math.nan},
                      candidates=tuple(sorted(cands, key=lambda c: c["bic"])), n_integrations=count.n,
                      seconds=time.perf_counter() - t0, notes=tuple(notes))


def clamped_law_check(law: DynamicLaw, speed_m_per_s, ball_mass_kg=None, steps=DEFAULT_STEPS) -> dict:
    """The dynamic law integrated on the clamped bed at the given speeds
    (:func:`modalid.physics.clamped.integrate_clamped`)."""
    m = law.ball_mass_kg if ball_mass_kg is None else float(ball_mass_kg)
    return integrate_clamped(law.elastic_law, law.elastic_params, law.damping_law, law.damping_params,
                             speed_m_per_s, m, steps=steps)
