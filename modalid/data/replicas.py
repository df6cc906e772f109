"""Bootstrap replicas of a fit: the frozen objects stored in ``/modal/replicas`` and ``/stringbed/replicas``.

A replica is the result of refitting the same model, with the same settings,
to a resample of the lab's repeated measurements (the accepted hits of every
point, the COR and static tests).  The spread of the replicas is the sampling
uncertainty of the fit; :func:`percentile_interval` turns it into intervals.
The resampling and refitting live in :mod:`modalid.identify.bootstrap` and
:mod:`modalid.stringbed.bootstrap`; the file layout in
:mod:`modalid.model.replicas`; the method and what it covers in
docs/uncertainty.rst.

Classes
-------
ModalReplicas      N replicas of the natural frequencies, damping ratios and shapes
StringBedReplicas  N replicas of every fitted number of a :class:`modalid.data.StringBed`
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from modalid.data.fields import frozen_array, frozen_strings
from modalid.errors import ValidationError

#: where the replicas came from
MODAL_SOURCES = ("hits", "fit-covariance")
SOURCE_WORDS = {"hits": "resampled hits (bootstrap of the accepted hits of every point)",
                "fit-covariance": "the covariance of the fit (parametric bootstrap of the fit residuals; "
                                  "the FRF set holds no per-hit spectra)",
                "tests": "resampled tests (bootstrap of the COR and static tests)"}


def percentile_interval(values, confidence: float = 0.95, axis: int = 0):
    """Percentile interval of replicas along ``axis`` (NaN replicas ignored).

    Parameters
    ----------
    values : array_like
        Replicas, the replica axis ``axis``.
    confidence : float
        Coverage of the interval, in (0, 1).

    Returns
    -------
    (lo, hi) : ndarray
        The (1 - c)/2 and (1 + c)/2 quantiles (linear interpolation between
        order statistics); NaN where every replica is NaN.

    Notes
    -----
    The percentile interval of Efron & Tibshirani (1993), ch. 13: for replicas
    theta*_1..N of an estimate, [theta*_(alpha/2), theta*_(1-alpha/2)].
    """
    import warnings

    c = check_confidence(confidence)
    v = np.asarray(values, dtype=float)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)        # an all-NaN column gives NaN on purpose
        lo = np.nanquantile(v, 0.5 * (1 - c), axis=axis)
        hi = np.nanquantile(v, 0.5 * (1 + c), axis=axis)
    return lo, hi


def check_confidence(confidence) -> float:
    """The confidence level as a float in (0, 1); ValidationError otherwise."""
    try:
        c = float(confidence)
    except (TypeError, ValueError):
        raise ValidationError(f"must be a number in (0, 1), got {confidence!r}", place="option --confidence") from None
    if not (math.isfinite(c) and 0 < c < 1):
        raise ValidationError(f"must lie in (0, 1) (e.g. 0.95), got {confidence!r}", place="option --confidence")
    return c


def replica_seed(seed) -> int:
    """A non-negative integer seed (ValidationError otherwise)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValidationError(f"must be a non-negative integer, got {seed!r}", place="option --bootstrap-seed")
    return int(seed)


@dataclass(frozen=True, eq=False)
class ModalReplicas:
    """N bootstrap replicas of the identified modes.

    Attributes
    ----------
    natural_frequency_hz : ndarray (n_replicas, n_modes)  [Hz]; NaN where the replica missed the mode
    damping_ratio : ndarray (n_replicas, n_modes)         [-]; NaN where missed
    mode_shape : ndarray (n_replicas, n_points, n_modes)  at the /modal points, in their order
                                                          [1/sqrt(kg)] (signs aligned with the
                                                          nominal shapes); NaN where missed
    matched : ndarray of bool (n_replicas, n_modes)       False: the replica missed that mode
    mac : ndarray (n_replicas, n_modes)                   MAC of the replica's shape with the nominal [-]
    center_natural_frequency_hz, center_damping_ratio : ndarray (n_modes,)
        The same refit applied to the measured (not resampled) data: the centre
        the replicas scatter about.
    source : str                "hits" or "fit-covariance" (:data:`SOURCE_WORDS`)
    refit : str                 "local" (poles refined from the nominal ones) or "full"
    seed : int                  seed of the resampling
    settings : dict             JSON-ready details (hits used, points held fixed, correction, ...)
    """

    natural_frequency_hz: Any
    damping_ratio: Any
    mode_shape: Any
    matched: Any
    mac: Any
    center_natural_frequency_hz: Any
    center_damping_ratio: Any
    source: str = "hits"
    refit: str = "local"
    seed: int = 0
    settings: Mapping = field(default_factory=dict)

    def __post_init__(self):
        f = frozen_array(self, "natural_frequency_hz", (None, None), finite=False)
        n, m = f.shape
        if n < 1:
            raise ValidationError("needs at least one replica", place="field 'natural_frequency_hz'")
        frozen_array(self, "damping_ratio", (n, m), finite=False)
        frozen_array(self, "mode_shape", (n, None, m), finite=False)
        frozen_array(self, "matched", (n, m), dtype=bool)
        frozen_array(self, "mac", (n, m), finite=False)
        frozen_array(self, "center_natural_frequency_hz", (m,), finite=False)
        frozen_array(self, "center_damping_ratio", (m,), finite=False)
        ok = self.matched
        for name in ("natural_frequency_hz", "damping_ratio"):
            a = getattr(self, name)
            if not np.all(np.isfinite(a[ok])):
                raise ValidationError("holds NaN or infinite values where the mode is matched", place=f"field '{name}'")
        if np.any(self.natural_frequency_hz[ok] <= 0):
            raise ValidationError("natural frequencies must be positive", place="field 'natural_frequency_hz'")
        z = self.damping_ratio[ok]
        if np.any(z < 0) or np.any(z >= 1):
            raise ValidationError("damping ratios must lie in [0, 1)", place="field 'damping_ratio'")
        if self.source not in MODAL_SOURCES:
            raise ValidationError(f"must be one of {MODAL_SOURCES}", place="field 'source'")
        if self.refit not in ("local", "full"):
            raise ValidationError("must be 'local' or 'full'", place="field 'refit'")
        object.__setattr__(self, "seed", int(self.seed))
        object.__setattr__(self, "settings", dict(self.settings))

    @property
    def n_replicas(self) -> int:
        return self.natural_frequency_hz.shape[0]

    @property
    def n_modes(self) -> int:
        return self.natural_frequency_hz.shape[1]

    @property
    def n_points(self) -> int:
        return self.mode_shape.shape[1]

    @property
    def missed(self) -> np.ndarray:
        """Replicas that missed each mode (n_modes,) [count]."""
        return (~self.matched).sum(axis=0)

    def check_against(self, modal) -> None:
        """ValidationError unless these replicas fit ``modal`` (same modes and points)."""
        if modal is None:
            raise ValidationError("replicas of modes without a /modal group", place="group /modal/replicas")
        if self.n_modes != modal.n_modes or self.n_points != len(modal.point_id):
            raise ValidationError(f"replicas have {self.n_modes} modes at {self.n_points} points, /modal "
                                  f"{modal.n_modes} at {len(modal.point_id)}", place="group /modal/replicas")

    def filled(self, modal) -> tuple:
        """(frequency, damping, shape) replicas with a missed mode replaced by the nominal one.

        Returns arrays (N, m), (N, m), (N, n_points, m) without NaN: the
        prediction chain needs a value for every mode in every replica.
        """
        ok = self.matched
        f = np.where(ok, self.natural_frequency_hz, modal.natural_frequency_hz[None, :])
        z = np.where(ok, self.damping_ratio, modal.damping_ratio[None, :])
        phi = np.where(ok[:, None, :], self.mode_shape, np.asarray(modal.mode_shape)[None, :, :])
        return f, z, phi

    def describe(self) -> str:
        words = SOURCE_WORDS.get(self.source, self.source)
        miss = self.missed
        text = f"{self.n_replicas} replicas from {words}, {self.refit} refit"
        if miss.any():
            text += "; missed: " + ", ".join(f"mode {k + 1} in {int(c)}" for k, c in enumerate(miss) if c)
        return text


# --------------------------------------------------------------------------- string bed

#: StringBed fields that are not fitted numbers (held at the nominal value in every replica)
_FIXED_FIELDS = {"speed_min_m_per_s", "speed_max_m_per_s", "ball_mass_kg", "standard_errors", "covariance",
                 "covariance_names", "tests", "quality", "source", "law", "e_bg_model", "ball_law",
                 "elastic_law", "damping_law"}


def fitted_numbers(obj, prefix: str = "") -> dict:
    """Every fitted number of a string bed, by dotted path (``params.alpha_n``, ``e_bg_intercept``, ...).

    Floats, mappings of floats and nested dataclasses (``dynamic.elastic_params.alpha_n``)
    are walked; the fields of :data:`_FIXED_FIELDS` are not fitted and left out.
    """
    out = {}
    for f in dataclasses.fields(obj):
        if f.name in _FIXED_FIELDS:
            continue
        v = getattr(obj, f.name)
        path = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(v):
            out.update(fitted_numbers(v, path + "."))
        elif isinstance(v, Mapping):
            for k, x in v.items():
                if isinstance(x, (int, float, np.floating)) and not isinstance(x, bool):
                    out[f"{path}.{k}"] = float(x)
        elif isinstance(v, (int, float, np.floating)) and not isinstance(v, bool):
            out[path] = float(v)
    return out


def with_numbers(obj, numbers: Mapping):
    """A copy of ``obj`` (a StringBed) with the numbers at the dotted paths replaced."""
    groups: dict[str, dict] = {}
    for path, v in numbers.items():
        head, _, rest = path.partition(".")
        groups.setdefault(head, {})[rest] = v
    kw = {}
    for head, sub in groups.items():
        cur = getattr(obj, head)
        if "" in sub:
            kw[head] = float(sub[""])
        elif dataclasses.is_dataclass(cur):
            kw[head] = with_numbers(cur, sub)
        elif isinstance(cur, Mapping):
            new = dict(cur)
            for k, v in sub.items():
                if k not in new:
                    raise ValidationError(f"{head} has no entry {k!r}", place="group /stringbed/replicas")
                new[k] = float(v)
            kw[head] = new
        else:
            raise ValidationError(f"{head}.{next(iter(sub))} is not a field of the string bed",
                                  place="group /stringbed/replicas")
    return dataclasses.replace(obj, **kw)


@dataclass(frozen=True, eq=False)
class StringBedReplicas:
    """N bootstrap replicas of a string bed's fitted numbers.

    Attributes
    ----------
    names : tuple of str        dotted paths of the fitted numbers (:func:`fitted_numbers`)
    values : ndarray (n_replicas, n_names)  NaN in a replica whose refit failed
    failed : ndarray of bool (n_replicas,)  the refit of that resample failed (too few distinct tests, ...)
    source : str                "tests"
    seed : int
    settings : dict             JSON-ready details (tests resampled, by kind; fit settings)
    """

    names: Any
    values: Any
    failed: Any
    source: str = "tests"
    seed: int = 0
    settings: Mapping = field(default_factory=dict)

    def __post_init__(self):
        names = frozen_strings(self, "names")
        v = frozen_array(self, "values", (None, len(names)), finite=False)
        if v.shape[0] < 1:
            raise ValidationError("needs at least one replica", place="field 'values'")
        frozen_array(self, "failed", (v.shape[0],), dtype=bool)
        if not np.all(np.isfinite(v[~self.failed])):
            raise ValidationError("holds NaN in a replica not marked failed", place="field 'values'")
        object.__setattr__(self, "seed", int(self.seed))
        object.__setattr__(self, "settings", dict(self.settings))

    @property
    def n_replicas(self) -> int:
        return self.values.shape[0]

    def column(self, name) -> np.ndarray:
        return self.values[:, list(self.names).index(name)]

    def check_against(self, stringbed) -> None:
        """ValidationError unless every name is a fitted number of ``stringbed``."""
        if stringbed is None:
            raise ValidationError("replicas of a string bed without a /stringbed group",
                                  place="group /stringbed/replicas")
        have = fitted_numbers(stringbed)
        bad = [n for n in self.names if n not in have]
        if bad:
            raise ValidationError(f"replica value {bad[0]!r} is not a fitted number of the string bed",
                                  place="group /stringbed/replicas")

    def stringbed(self, nominal, r: int):
        """Replica ``r`` as a :class:`modalid.data.StringBed` (the nominal one for a failed replica)."""
        if self.failed[r]:
            return nominal
        return with_numbers(nominal, dict(zip(self.names, self.values[r])))

    def describe(self) -> str:
        text = f"{self.n_replicas} replicas from {SOURCE_WORDS.get(self.source, self.source)}"
        nf = int(self.failed.sum())
        if nf:
            text += f"; {nf} refit(s) failed"
        return text
