"""String bed, the pure part: contact physics, law and e_BG fits, synthetic tests.

Pure functions on NumPy arrays and the frozen result objects of the fits.  The
lab-file readers and the orchestrator that turns the files into a
:class:`modalid.data.StringBed` are in :mod:`modalid.stringbed.fit` (which also
re-exports everything here); the default string bed in
:mod:`modalid.stringbed.default`; plots in :mod:`modalid.stringbed.plots`.

Physics (seed eqs. 1-2, head clamped so M_r -> infinity)
--------------------------------------------------------
For a test at inbound speed v [m/s] with rebound speed v' [m/s] and contact time
Tc [s], ball mass m_B [kg]:

* e_BG = v' / v
* K = pi^2 m_B / Tc^2            (half-sine contact of a linear spring)
* F_mean = m_B (1 + e_BG) v / Tc  (impulse over contact time)

and the law F_GB = f(K_GB) of :mod:`modalid.physics.laws` closes the system.  With
C = v (1 + e_BG) sqrt(m_B) / (pi sqrt(1 + m_B / M_r)), seed eq. 1 reads
F_mean = C sqrt(K); together with F_mean = f(K) this fixes K and hence
Tc = pi sqrt(m_B / (K (1 + m_B / M_r))).

Where the errors are
--------------------
The speeds are measured well (light gates / high-speed video, about 1 %);
the contact time is the noisy measurement.  Both K (proportional to Tc^-2) and
F_mean (to Tc^-1) derive from Tc, so a timing error moves a point of the
(K, F_mean) plane along the direction dF/F = dK/(2K) -- neither vertically nor
horizontally -- and an ordinary regression of F_mean on K (which treats K as
exact) is biased and misstates the uncertainty.  The law is therefore fitted
in the contact-time domain: the predicted Tc of each test (from its measured v
and e_BG and the law) is compared with the measured Tc, unweighted least
squares on the residuals Tc_model - Tc [s] (a timing error of fixed size,
e.g. the sampling interval).  That is the maximum-likelihood estimate for
Gaussian timing noise.  Static load-deflection tests are fitted in force (the
machine sets the deflection; the load cell reading carries the noise).  When
both are available, the two residual sets are joined, each divided by its own
residual standard deviation.

Standard errors are the linearised ones, s^2 (J^T J)^-1 with s^2 the residual
variance (n - p degrees of freedom), transformed from the internal log
parameters to the stored parameters.

References
----------
Y. Kawazoe, "Computer aided performance prediction and estimation system for a
tennis racket in terms of power and stability", eqs. 1-2.
Outliers: externally studentised residuals (e.g. N. R. Draper and H. Smith,
"Applied Regression Analysis", 3rd ed., Wiley 1998, ch. 8) with a
Bonferroni-type threshold.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
from scipy import optimize, special

from modalid.errors import FitError
from modalid.physics.contact import contact_constant, contact_stiffness, contact_time_of_law
from modalid.physics.laws import LAWS

#: smallest |studentised residual| flagged as an outlier (raised for large n, see outlier_threshold)
OUTLIER_Z = 3.5
#: lower bounds of law parameters (the fit works on log(param - lower))
_LOWER = {"exponent": 1.0}

# --------------------------------------------------------------------------- contact physics


def cor_quantities(inbound_m_per_s, rebound_m_per_s, contact_time_s, ball_mass_kg):
    """e_BG [-], K [N/m] and F_mean [N] of head-clamped COR tests.

    Notes
    -----
    e_BG = v' / v; K = pi^2 m_B / Tc^2; F_mean = m_B (1 + e_BG) v / Tc.
    NaN contact times give NaN K and F_mean.
    """
    v = np.asarray(inbound_m_per_s, dtype=float)
    e = np.asarray(rebound_m_per_s, dtype=float) / v
    Tc = np.asarray(contact_time_s, dtype=float)
    K = math.pi ** 2 * ball_mass_kg / Tc ** 2
    F = ball_mass_kg * (1.0 + e) * v / Tc
    return e, K, F


# --------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class LawFit:
    """A fitted restoring-force law with its uncertainty.

    Attributes
    ----------
    law : str
    params : dict             fitted parameters (names of :mod:`modalid.physics.laws`)
    standard_errors : dict    name -> standard error (same units)
    covariance : ndarray (p, p)  covariance of ``names``
    names : tuple of str
    domain : str              "contact_time_s", "force_n" or "combined" (residual domain)
    residuals : ndarray       model - data, in the domain's unit (combined: in sigmas)
    rms : float               residual standard deviation, sqrt(RSS / (n - p))
    n : int                   number of points
    """

    law: str
    params: dict
    standard_errors: dict
    covariance: np.ndarray
    names: tuple
    domain: str
    residuals: np.ndarray
    rms: float
    n: int

    @property
    def dof(self) -> int:
        return self.n - len(self.names)

    @property
    def correlation(self) -> np.ndarray:
        s = np.sqrt(np.diag(self.covariance))
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.covariance / np.outer(s, s)


@dataclass(frozen=True, eq=False)
class EbgFit:
    """e_BG(v) = intercept + slope v, fitted to the COR tests.

    Attributes
    ----------
    model : str               "constant" or "linear"
    intercept : float         [-]
    slope_s_per_m : float     [s/m] (0 for "constant")
    standard_errors : dict    e_bg_intercept, e_bg_slope_s_per_m (linear only)
    covariance : ndarray      of ``names``
    names : tuple of str
    residuals : ndarray       e_model - e per test
    rms : float               residual standard deviation [-]
    speed_min_m_per_s, speed_max_m_per_s : float  tested range [m/s]
    """

    model: str
    intercept: float
    slope_s_per_m: float
    standard_errors: dict
    covariance: np.ndarray
    names: tuple
    residuals: np.ndarray
    rms: float
    speed_min_m_per_s: float
    speed_max_m_per_s: float

    def __call__(self, speed_m_per_s):
        return self.intercept + self.slope_s_per_m * np.asarray(speed_m_per_s, dtype=float)

    def standard_error_at(self, speed_m_per_s):
        """Standard error of the fitted mean e_BG at speed(s) [m/s]."""
        v = np.asarray(speed_m_per_s, dtype=float)
        if self.model == "constant":
            return np.full(v.shape, math.sqrt(self.covariance[0, 0]))
        c = self.covariance
        return np.sqrt(c[0, 0] + 2 * v * c[0, 1] + v * v * c[1, 1])


@dataclass(frozen=True, eq=False)
class Disagreement:
    """How far the static and the dynamic law fits are apart.

    Attributes
    ----------
    z : dict                  parameter -> (dynamic - static) / sqrt(se_d^2 + se_s^2)
    chi2 : float              d^T (C_d + C_s)^-1 d
    dof : int                 number of parameters
    p_value : float           chi-square tail probability
    sigma : float             the two-sided normal equivalent of p_value
    speed_m_per_s : float     speed at which the contact times are compared [m/s]
    contact_time_dynamic_s, contact_time_static_s : float  [s]
    """

    z: dict
    chi2: float
    dof: int
    p_value: float
    sigma: float
    speed_m_per_s: float
    contact_time_dynamic_s: float
    contact_time_static_s: float

    @property
    def contact_time_relative(self) -> float:
        """(Tc_static - Tc_dynamic) / Tc_dynamic [-]."""
        return self.contact_time_static_s / self.contact_time_dynamic_s - 1.0


# --------------------------------------------------------------------------- least squares helpers


def _to_theta(law, params):
    return np.array([math.log(params[n] - _LOWER.get(n, 0.0)) for n in LAWS[law].params])


def _to_params(law, theta):
    return {n: float(np.exp(t) + _LOWER.get(n, 0.0)) for n, t in zip(LAWS[law].params, theta)}


def _solve(law, residual, starts, n_points, what):
    """Minimise ||residual(theta)|| from the best few starts; return (result, cov_theta, s2)."""
    names = LAWS[law].params
    p = len(names)
    if n_points <= p:
        raise FitError(f"{n_points} {what} cannot fit the {p} parameters of the {law} law with an uncertainty; "
                       f"at least {p + 1} are needed")
    scored = []
    with np.errstate(all="ignore"):
        for s in starts:
            th = _to_theta(law, s)
            r = residual(th)
            if np.all(np.isfinite(r)):
                scored.append((float(r @ r), th))
    if not scored:
        raise FitError(f"no usable starting point for the {law} law fit to the {what}")
    scored.sort(key=lambda t: t[0])
    best = None
    with np.errstate(all="ignore"):
        for _, th in scored[:3]:
            try:
                res = optimize.least_squares(residual, th, method="lm", x_scale="jac", xtol=1e-12, ftol=1e-12,
                                             gtol=1e-12, max_nfev=2000)
            except (ValueError, np.linalg.LinAlgError):
                continue
            if np.all(np.isfinite(res.fun)) and (best is None or res.cost < best.cost):
                best = res
    if best is None:
        raise FitError(f"the {law} law fit to the {what} did not converge")
    J = best.jac
    JTJ = J.T @ J
    if not np.all(np.isfinite(JTJ)) or np.linalg.cond(JTJ) > 1e14:
        at = ", ".join(f"{k} = {v:.3g}" for k, v in _to_params(law, best.x).items())
        raise FitError(f"the {law} law fit to the {what} is degenerate (it runs to {at}): the tests do not "
                       f"determine its parameters (test over a wider range of speeds or deflections, or look for "
                       f"a bad test or a unit mistake)")
    s2 = 2.0 * best.cost / (n_points - p)
    cov_theta = s2 * np.linalg.inv(JTJ)
    return best, cov_theta, s2


def _law_fit(law, theta, cov_theta, residuals, s2, domain):
    params = _to_params(law, theta)
    names = LAWS[law].params
    D = np.diag([params[n] - _LOWER.get(n, 0.0) for n in names])
    cov = D @ cov_theta @ D
    cov = 0.5 * (cov + cov.T)
    se = {n: float(math.sqrt(max(cov[i, i], 0.0))) for i, n in enumerate(names)}
    cov.setflags(write=False)
    r = np.asarray(residuals, dtype=float)
    r.setflags(write=False)
    return LawFit(law=law, params=params, standard_errors=se, covariance=cov, names=tuple(names), domain=domain,
                  residuals=r, rms=float(math.sqrt(s2)), n=int(r.size))


def _starts_from_force_stiffness(law, K, F):
    """Starting parameters from (K, F) pairs of the law's F(K) relation, plus a coarse grid."""
    K, F = np.asarray(K, float), np.asarray(F, float)
    starts = []
    if law == "exponential":
        if K.size >= 2 and np.ptp(K) > 0:
            slope, icpt = np.polyfit(K, F, 1)
            if slope > 0 and icpt < 0:
                starts.append({"alpha_n": -icpt, "beta_per_m": 1.0 / slope})
        for b in (20.0, 40.0, 60.0, 100.0, 200.0):
            a = max(float(np.median(K / b - F)), 1.0)
            starts.append({"alpha_n": a, "beta_per_m": b})
    elif law == "power":
        ok = (K > 0) & (F > 0)
        if ok.sum() >= 2 and np.ptp(np.log(K[ok])) > 0:
            s, c = np.polyfit(np.log(K[ok]), np.log(F[ok]), 1)
            if s > 1.0:
                p = s / (s - 1.0)
                starts.append({"k_n_per_m_p": math.exp((c + s * math.log(p)) / (1.0 - s)), "exponent": p})
        for p in (1.2, 1.5, 2.0, 3.0):
            # k chosen so that the law's force at the median stiffness matches the median force
            Km, Fm = float(np.median(K)), float(np.median(F))
            x = p * Fm / Km  # F = k x^p, K = p k x^(p-1) -> x = p F / K
            starts.append({"k_n_per_m_p": Fm / x ** p, "exponent": p})
    else:  # pragma: no cover - other registered laws: a neutral start
        starts.append({n: 1.0 + _LOWER.get(n, 0.0) for n in LAWS[law].params})
    return starts


def _starts_from_force_deflection(law, x, F):
    x, F = np.asarray(x, float), np.asarray(F, float)
    starts = []
    if law == "exponential":
        xm = float(np.max(x)) if np.max(x) > 0 else 1e-3
        for b in np.geomspace(0.3 / xm, 10.0 / xm, 25):
            basis = np.expm1(b * x)
            a = float(basis @ F / (basis @ basis)) if basis @ basis > 0 else 0.0
            if a > 0:
                starts.append({"alpha_n": a, "beta_per_m": float(b)})
    elif law == "power":
        ok = (x > 0) & (F > 0)
        if ok.sum() >= 2 and np.ptp(np.log(x[ok])) > 0:
            p, c = np.polyfit(np.log(x[ok]), np.log(F[ok]), 1)
            if p > 1.0:
                starts.append({"k_n_per_m_p": math.exp(c), "exponent": p})
        xm = float(np.max(x)) if np.max(x) > 0 else 1e-3
        for p in (1.2, 1.5, 2.0, 3.0):
            starts.append({"k_n_per_m_p": max(float(np.max(F)), 1.0) / xm ** p, "exponent": p})
    else:  # pragma: no cover
        starts.append({n: 1.0 + _LOWER.get(n, 0.0) for n in LAWS[law].params})
    return starts


# --------------------------------------------------------------------------- the fits


def _check_law(law):
    if law not in LAWS:
        raise FitError(f"unknown restoring-force law {law!r}; known: {', '.join(LAWS)}")


def fit_law_contact_times(law, speed_m_per_s, e_bg, contact_time_s, ball_mass_kg, start=None) -> LawFit:
    """Fit the law to head-clamped COR tests in the contact-time domain.

    Parameters
    ----------
    law : str
        ``"exponential"`` or ``"power"`` (any name in :data:`modalid.physics.laws.LAWS`).
    speed_m_per_s : array_like (n,)
        Inbound speeds v [m/s] (taken as exact).
    e_bg : array_like (n,)
        Measured e_BG of each test [-] (taken as exact: it fixes the impulse).
    contact_time_s : array_like (n,)
        Measured contact times Tc [s] (carry the error).
    ball_mass_kg : float
        m_B [kg].
    start : mapping, optional
        Starting parameters (otherwise from the (K, F_mean) pairs and a grid).

    Returns
    -------
    LawFit
        ``domain="contact_time_s"``; residuals Tc_model - Tc [s].

    Notes
    -----
    Minimises sum_i (Tc(v_i, e_i; theta) - Tc_i)^2 with Tc from
    :func:`modalid.physics.contact.contact_time_of_law` at M_r = infinity.  See the module docstring for why
    the contact time, not K or F_mean, carries the error.
    """
    _check_law(law)
    v = np.asarray(speed_m_per_s, float)
    e = np.asarray(e_bg, float)
    Tc = np.asarray(contact_time_s, float)
    C = contact_constant(v, e, ball_mass_kg)

    def residual(theta):
        K = contact_stiffness(C, law, _to_params(law, theta))
        return math.pi * np.sqrt(ball_mass_kg / K) - Tc

    _, K, F = cor_quantities(v, e * v, Tc, ball_mass_kg)
    starts = ([dict(start)] if start else []) + _starts_from_force_stiffness(law, K, F)
    res, cov_theta, s2 = _solve(law, residual, starts, v.size, "COR tests with a contact time")
    return _law_fit(law, res.x, cov_theta, res.fun, s2, "contact_time_s")


def fit_law_static(law, deflection_m, force_n, start=None) -> LawFit:
    """Fit the law F(x) to static load-deflection tests, residuals in force.

    Parameters
    ----------
    law : str
    deflection_m : array_like (n,)
        Deflections x [m] (set by the machine: taken as exact).
    force_n : array_like (n,)
        Forces F [N] (the load cell: carries the error).
    start : mapping, optional

    Returns
    -------
    LawFit
        ``domain="force_n"``; residuals F(x_i) - F_i [N].
    """
    _check_law(law)
    x = np.asarray(deflection_m, float)
    F = np.asarray(force_n, float)
    L = LAWS[law]

    def residual(theta):
        return L.force(x, **_to_params(law, theta)) - F

    starts = ([dict(start)] if start else []) + _starts_from_force_deflection(law, x, F)
    res, cov_theta, s2 = _solve(law, residual, starts, x.size, "static load-deflection points")
    return _law_fit(law, res.x, cov_theta, res.fun, s2, "force_n")


def fit_law_combined(law, dynamic: LawFit, static: LawFit, speed_m_per_s, e_bg, contact_time_s, ball_mass_kg,
                     deflection_m, force_n) -> LawFit:
    """Joint fit of COR contact times and static ball-on-strings points.

    Each residual set is divided by its own residual standard deviation
    (``dynamic.rms`` [s], ``static.rms`` [N]) from the separate fits, so the two
    kinds of test weigh by their own scatter.  The covariance is scaled by the
    joint reduced chi-square, so a disagreement between the two widens it.

    Returns
    -------
    LawFit
        ``domain="combined"``; residuals in units of each set's sigma (dynamic
        first, then static).
    """
    _check_law(law)
    v = np.asarray(speed_m_per_s, float)
    e = np.asarray(e_bg, float)
    Tc = np.asarray(contact_time_s, float)
    x = np.asarray(deflection_m, float)
    F = np.asarray(force_n, float)
    C = contact_constant(v, e, ball_mass_kg)
    L = LAWS[law]
    s_t = dynamic.rms if dynamic.rms > 0 else 1e-12
    s_f = static.rms if static.rms > 0 else 1e-12

    def residual(theta):
        p = _to_params(law, theta)
        rt = (math.pi * np.sqrt(ball_mass_kg / contact_stiffness(C, law, p)) - Tc) / s_t
        rf = (L.force(x, **p) - F) / s_f
        return np.concatenate([rt, rf])

    mid = {n: math.sqrt(dynamic.params[n] * static.params[n]) for n in dynamic.names}
    res, cov_theta, s2 = _solve(law, residual, [dynamic.params, static.params, mid], v.size + x.size,
                                "COR and static tests")
    return _law_fit(law, res.x, cov_theta, res.fun, s2, "combined")


def fit_e_bg(speed_m_per_s, e_bg, model="constant") -> EbgFit:
    """Fit e_BG(v): a constant (the mean) or a straight line in speed.

    Parameters
    ----------
    speed_m_per_s : array_like (n,)
        Inbound speeds v [m/s] (the regressor, taken as exact).
    e_bg : array_like (n,)
        Measured e_BG [-] (carry the error).
    model : {"constant", "linear"}

    Returns
    -------
    EbgFit

    Notes
    -----
    Ordinary least squares e_i = a + b v_i (b = 0 for "constant"); covariance
    s^2 (X^T X)^-1 with s^2 = RSS / (n - p).
    """
    v = np.asarray(speed_m_per_s, float)
    e = np.asarray(e_bg, float)
    n = v.size
    if model == "constant":
        X = np.ones((n, 1))
        names = ("e_bg_intercept",)
    elif model == "linear":
        X = np.column_stack([np.ones(n), v])
        names = ("e_bg_intercept", "e_bg_slope_s_per_m")
        if n >= 1 and np.ptp(v) <= 1e-9 * max(float(np.max(v)), 1.0):
            raise FitError("all COR tests are at one speed: a linear e_BG(v) needs a range of speeds "
                           "(use --e-bg-model constant)")
    else:
        raise FitError(f"unknown e_BG model {model!r}; known: constant, linear")
    p = X.shape[1]
    if n <= p:
        raise FitError(f"{n} COR test(s) cannot fit a {model} e_BG with an uncertainty; at least {p + 1} are needed")
    coef, *_ = np.linalg.lstsq(X, e, rcond=None)
    r = X @ coef - e
    s2 = float(r @ r) / (n - p)
    cov = s2 * np.linalg.inv(X.T @ X)
    cov.setflags(write=False)
    r.setflags(write=False)
    se = {nm: float(math.sqrt(cov[i, i])) for i, nm in enumerate(names)}
    return EbgFit(model=model, intercept=float(coef[0]), slope_s_per_m=float(coef[1]) if p == 2 else 0.0,
                  standard_errors=se, covariance=cov, names=names, residuals=r, rms=math.sqrt(s2),
                  speed_min_m_per_s=float(np.min(v)), speed_max_m_per_s=float(np.max(v)))


def studentized_residuals(residuals, n_params) -> np.ndarray:
    """Externally studentised residuals r_i / s_(i) (leverage neglected).

    s_(i)^2 = (RSS - r_i^2) / (n - p - 1) is the residual variance without test
    i, so one gross outlier does not hide itself by inflating the scale.  All
    zeros when n - p - 1 < 1 or the residuals vanish.
    """
    r = np.asarray(residuals, float)
    n = r.size
    dof = n - int(n_params) - 1
    if dof < 1:
        return np.zeros_like(r)
    rss = float(r @ r)
    s2 = (rss - r * r) / dof
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(s2 > 0, r / np.sqrt(np.where(s2 > 0, s2, 1.0)), 0.0)
    return z


def outlier_threshold(n, n_params=1) -> float:
    """|studentised residual| above which one of n residuals is flagged.

    max(3.5, t^-1(1 - 0.025 / n; n - p - 1)): the externally studentised
    residual of a clean Gaussian test follows Student's t with n - p - 1 degrees
    of freedom, so a clean data set of any size shows a false flag with a
    probability of about 5 % (Bonferroni).  Infinite when n - p - 1 < 1.
    """
    dof = int(n) - int(n_params) - 1
    if dof < 1:
        return math.inf
    return max(OUTLIER_Z, float(-special.stdtrit(dof, 0.025 / int(n))))


def flag_outliers(residuals, n_params) -> np.ndarray:
    """True where a studentised residual exceeds :func:`outlier_threshold` in size."""
    z = studentized_residuals(residuals, n_params)
    return np.abs(z) > outlier_threshold(z.size, n_params)


def _sigma_of_log_tail(log_q: float) -> float:
    """z with P(Z > z) = exp(log_q) for a standard normal Z, also where exp(log_q) underflows.

    Beyond what ``scipy.special.ndtri_exp`` resolves, the tail's asymptotic series
    z^2 = -2 ln q - ln(-2 ln q) - ln(2 pi) (Abramowitz & Stegun 26.2.23's limit).
    """
    if log_q == -math.inf:
        return math.inf
    z = float(-special.ndtri_exp(log_q))
    if math.isfinite(z):
        return z
    t = -2.0 * log_q
    return math.sqrt(t - math.log(t) - math.log(2.0 * math.pi))


def compare_laws(dynamic: LawFit, static: LawFit, speed_m_per_s, e_bg, ball_mass_kg) -> Disagreement:
    """How far apart the dynamic and the static fits of one law are.

    Parameters
    ----------
    dynamic, static : LawFit
        Fits of the same law to COR contact times and to static tests.
    speed_m_per_s, e_bg : float
        Where to compare the predicted contact times (e.g. the middle of the
        tested range and e_BG there).
    ball_mass_kg : float

    Notes
    -----
    chi2 = d^T (C_d + C_s)^-1 d with d the parameter difference; p from the
    chi-square law with p degrees of freedom.
    """
    if dynamic.law != static.law:
        raise FitError("the dynamic and static fits use different laws")
    names = dynamic.names
    d = np.array([dynamic.params[n] - static.params[n] for n in names])
    Cs = dynamic.covariance + static.covariance
    try:
        chi2 = float(d @ np.linalg.solve(Cs, d))
    except np.linalg.LinAlgError:
        chi2 = math.inf
    dof = len(names)
    p = float(special.chdtrc(dof, chi2))   # chi-square survival (scipy.stats.chi2.sf, without importing stats)
    # in log space, so that a p-value below the smallest double still gives a finite number of sigma
    log_p = (math.log(p) if p > 0 else -math.inf) if math.isfinite(chi2) else -math.inf
    if log_p == -math.inf and math.isfinite(chi2):      # the leading term of Q(a, y) for y >> a (a = dof/2)
        a, y = dof / 2.0, chi2 / 2.0
        log_p = (a - 1.0) * math.log(y) - y - math.lgamma(a)
    sigma = _sigma_of_log_tail(log_p - math.log(2.0))
    z = {}
    for i, n in enumerate(names):
        s = math.sqrt(Cs[i, i])
        z[n] = float(d[i] / s) if s > 0 else math.inf
    tc_d = float(contact_time_of_law(dynamic.law, dynamic.params, speed_m_per_s, e_bg, ball_mass_kg))
    tc_s = float(contact_time_of_law(static.law, static.params, speed_m_per_s, e_bg, ball_mass_kg))
    return Disagreement(z=z, chi2=chi2, dof=dof, p_value=p, sigma=sigma, speed_m_per_s=float(speed_m_per_s),
                        contact_time_dynamic_s=tc_d, contact_time_static_s=tc_s)


# --------------------------------------------------------------------------- synthetic tests


def synthesize_cor_tests(law, params, e_bg, speeds_m_per_s, ball_mass_kg=0.057, *, e_bg_noise=0.01,
                         contact_time_noise_s=5e-5, speed_noise=0.0, peak_force_noise=0.03, seed=0,
                         with_contact_time=True, with_peak_force=True) -> dict:
    """Realistic head-clamped COR tests from a known law and e_BG(v), with seeded noise.

    Parameters
    ----------
    law : str
        Law name (``"exponential"``, ``"power"``).
    params : mapping
        The law's parameters (``alpha_n``, ``beta_per_m`` / ``k_n_per_m_p``, ``exponent``).
    e_bg : float or (intercept, slope_s_per_m)
        True e_BG(v) = intercept + slope v.
    speeds_m_per_s : array_like (n,)
        True inbound speeds [m/s], one a test.
    ball_mass_kg : float
        m_B [kg].
    e_bg_noise : float
        Standard deviation of the test-to-test scatter of e_BG [-] (applied to
        the rebound speed).
    contact_time_noise_s : float
        Standard deviation of the contact-time measurement [s].
    speed_noise : float
        Relative standard deviation of the measured inbound speed [-] (the
        physics uses the true speed, the table the measured one).
    peak_force_noise : float
        Relative standard deviation of the peak force reading [-].
    seed : int
        Seed of ``numpy.random.default_rng``.
    with_contact_time, with_peak_force : bool
        Include these columns.

    Returns
    -------
    dict of str to ndarray
        Columns ``inbound_speed_m_per_s``, ``rebound_speed_m_per_s``
        [, ``contact_time_s``][, ``peak_force_n``] in the COR CSV order, ready
        for :func:`modalid.io.table.write_table`.

    Notes
    -----
    Each test's realised e_i = e_BG(v_i) + noise, v'_i = e_i v_i; the true contact
    time is :func:`modalid.physics.contact.contact_time_of_law` at M_r = infinity with that e_i; the peak force of
    the half-sine pulse is F_max = pi F_mean / 2 = pi m_B (1 + e_i) v_i / (2 Tc).
    """
    rng = np.random.default_rng(seed)
    v = np.asarray(speeds_m_per_s, float)
    a, b = (float(e_bg), 0.0) if np.ndim(e_bg) == 0 else (float(e_bg[0]), float(e_bg[1]))
    e = a + b * v + e_bg_noise * rng.standard_normal(v.size)
    e = np.clip(e, 0.05, 0.999)
    Tc_true = contact_time_of_law(law, dict(params), v, e, ball_mass_kg)
    Tc = Tc_true + contact_time_noise_s * rng.standard_normal(v.size)
    Fmax = math.pi * ball_mass_kg * (1 + e) * v / (2 * Tc_true)
    Fmax = Fmax * (1 + peak_force_noise * rng.standard_normal(v.size))
    v_meas = v * (1 + speed_noise * rng.standard_normal(v.size))
    vr_meas = e * v * (1 + speed_noise * rng.standard_normal(v.size))
    cols = {"inbound_speed_m_per_s": v_meas, "rebound_speed_m_per_s": vr_meas}
    if with_contact_time:
        cols["contact_time_s"] = Tc
    if with_peak_force:
        cols["peak_force_n"] = Fmax
    return cols


def synthesize_static_tests(law, params, deflections_m, specimen="ball_on_strings", *, force_noise_n=2.0,
                            seed=0) -> dict:
    """Static load-deflection tests from a known law, with seeded force noise.

    Parameters
    ----------
    law : str
    params : mapping
    deflections_m : array_like (n,)
        Deflections set by the machine [m].
    specimen : {"ball_on_strings", "ball"}
    force_noise_n : float
        Standard deviation of the load-cell reading [N].
    seed : int

    Returns
    -------
    dict of str to ndarray
        Columns ``force_n``, ``deflection_m``, ``specimen`` (the static CSV order);
        concatenate two such dicts column by column for both specimens.
    """
    rng = np.random.default_rng(seed)
    x = np.asarray(deflections_m, float)
    F = LAWS[law].force(x, **dict(params)) + force_noise_n * rng.standard_normal(x.size)
    return {"force_n": F, "deflection_m": x, "specimen": np.array([specimen] * x.size, dtype=object)}
