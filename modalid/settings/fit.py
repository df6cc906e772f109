"""Settings of the modal identification (``modalid fit``, ``campaign.toml [fit]``).

:class:`Tolerances` (stability of the diagram) and :class:`AutoRule` (the
automatic selection, docs/identification_selection.rst) are held by
:class:`FitSettings` and flattened into its options and keys.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal, Union

from modalid.errors import FitError, InputError
from modalid.settings.base import Settings, option
from modalid.settings.names import POLE_METHODS, STATUS

Method = Literal[POLE_METHODS]

#: highest model order in pole pairs (as sdypy-EMA's pol_order_high)
DEFAULT_MAX_ORDER = 100
#: widening of the fitted band beyond each edge, relative
DEFAULT_EDGE_MARGIN = 0.15
#: BLAS threads while fitting (:mod:`modalid.identify.threads`)
DEFAULT_BLAS_THREADS = 1


def _finite(name, value, error=FitError):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise error(f"must be a finite number, got {value!r}", place=f"fit.{name}")
    return float(value)


@dataclass(frozen=True)
class Tolerances(Settings):
    """Stability tolerances (relative frequency, relative damping, 1 - MAC of the vector)."""

    frequency: float = option(0.01, key="tol_frequency", metavar="TOL", help="frequency stability, relative")
    damping: float = option(0.05, key="tol_damping", metavar="TOL", help="damping stability, relative")
    vector: float = option(0.02, key="tol_vector", metavar="TOL", help="vector stability, 1 - MAC")

    SECTION: ClassVar[str] = "fit"

    def __post_init__(self):
        for n in ("frequency", "damping", "vector"):
            v = _finite(f"tol_{n}", getattr(self, n))
            if not (0 < v < 1):
                raise FitError(f"tolerance must lie in (0, 1), got {v:g}", place=f"fit.tol_{n}")
            object.__setattr__(self, n, v)


@dataclass(frozen=True)
class AutoRule(Settings):
    """Parameters of the automatic selection rule (:mod:`modalid.identify.stabilization`, steps 1-7).

    The last four belong to step 7's weak modes and duplicates (:mod:`modalid.identify.support`,
    docs/identification_selection.rst): a candidate that fails only the contribution is kept as a mode
    weak at the reference when its column spans ``weak_min_orders`` of the longest (0.15: 1.5 times
    the 0.1 step 5 asks of every candidate), its fit gain is at least ``weak_min_gain`` (5: an amplitude
    signal-to-noise ratio of about 2) and its residue vector is no copy of a stronger neighbour's
    within ``neighbour_halfbands`` (10) of that neighbour's half-power half-bands (MAC with their span
    below ``collinear_mac``, 0.9: Allemang 2003, above 0.9 two vectors are one shape); two reported
    poles within each other's peak region whose residue vectors have a MAC of ``collinear_mac`` or more
    are one mode.
    """

    max_damping: float = option(0.2, metavar="ZETA", help="largest damping ratio of a mode")
    cluster_distance: float = option(0.02, metavar="D", help="clustering cut of |df|/f + 1 - MAC")
    min_orders: int = option(6, metavar="N", help="fewest orders a physical mode spans")
    keep_fraction: float = option(0.1, metavar="F",
                                  help="a mode spans at least this fraction of the largest cluster's orders")
    window: float = option(0.05, key="modes_window", metavar="F",
                           help="with --modes F1,F2,...: the stable pole nearest each frequency must lie within "
                                "this fraction of it")
    levels: tuple = option(("s", "v"), kind="levels", metavar="s,v",
                           help="diagram statuses a physical mode's poles may have (s: stable in frequency, "
                                "damping and vector; v: in frequency and vector; d: in frequency and damping; "
                                "f: in frequency)")
    min_mpc: float = option(0.6, metavar="MPC", help="smallest modal phase collinearity of a mode's vectors")
    min_contribution: float = option(0.05, metavar="F",
                                     help="smallest share of the response near a mode that the mode explains, in "
                                          "the FRFs where it lives (weighted by its own shape; default 0.05 for "
                                          "the longest columns of the diagram, times longest / own length for "
                                          "shorter ones, at most 0.5)")
    min_gain: float = option(3.0, metavar="G",
                             help="smallest ratio of the fit error near a mode without it to the error with it, "
                                  "where it lives (a pole fitting noise gains ~1-2)")
    min_coherence: float = option(0.5, metavar="C", help="smallest mean coherence near a mode, where it lives")
    weak_min_orders: float = option(0.15, metavar="F",
                                    help="a candidate failing only --min-contribution is kept as a mode weak at "
                                         "the reference when its column spans this fraction of the longest "
                                         "(1.5 times the 0.1 of --keep-fraction)")
    weak_min_gain: float = option(5.0, metavar="G",
                                  help="... and its fit gain is at least this (an amplitude signal-to-noise ratio "
                                       "of about 2)")
    collinear_mac: float = option(0.9, metavar="MAC",
                                  help="two residue vectors with a MAC of this or more are one shape (Allemang "
                                       "2003): a weak candidate copying a stronger neighbour is no mode, and two "
                                       "reported poles within each other's peak region are one mode")
    neighbour_halfbands: float = option(10.0, metavar="N",
                                        help="a weak candidate is compared with the neighbours within this many "
                                             "of their half-power half-bands")

    SECTION: ClassVar[str] = "fit"
    _KEYS: ClassVar[dict] = {"window": "modes_window"}

    def __post_init__(self):
        checks = {   # field: (low, high, inclusive low)
            "max_damping": (0.0, 1.0, False), "cluster_distance": (0.0, 1.0, False),
            "keep_fraction": (0.0, 1.0, False), "window": (0.0, 1.0, False),
            "min_mpc": (0.0, 1.0, True), "min_contribution": (0.0, 1.0, True), "min_coherence": (0.0, 1.0, True),
            "weak_min_orders": (0.0, 1.0, False), "collinear_mac": (0.0, 1.0, False),
        }
        for name, (lo, hi, incl) in checks.items():
            key = self._KEYS.get(name, name)
            v = _finite(key, getattr(self, name))
            if not ((lo <= v if incl else lo < v) and v <= hi):
                raise FitError(f"must lie in {'[' if incl else '('}{lo:g}, {hi:g}], got {v:g}", place=f"fit.{key}")
            object.__setattr__(self, name, v)
        for name in ("min_gain", "weak_min_gain", "neighbour_halfbands"):
            g = _finite(name, getattr(self, name))
            if not g >= 1.0:
                raise FitError(f"must be a number >= 1, got {g:g}", place=f"fit.{name}")
            object.__setattr__(self, name, g)
        n = self.min_orders
        if isinstance(n, bool) or not isinstance(n, (int, float)) or int(n) != n or n < 1:
            raise FitError(f"must be a whole number >= 1, got {n}", place="fit.min_orders")
        object.__setattr__(self, "min_orders", int(n))
        levels = tuple(self.levels)
        if not levels or any(x not in STATUS for x in levels) or len(set(levels)) != len(levels):
            raise FitError(f"must be distinct statuses among {', '.join(STATUS)}, got {','.join(map(str, levels))}",
                           place="fit.levels")
        object.__setattr__(self, "levels", levels)


@dataclass(frozen=True)
class FitSettings(Settings, section="fit"):
    """Every setting of the modal identification (:func:`modalid.identify.pipeline.identify`).

    Attributes
    ----------
    band_hz : (float, float)          the band whose modes are reported [Hz]
    max_order : int                   highest model order (pole pairs)
    method : str                      pole estimator, one of :data:`modalid.settings.names.POLE_METHODS`
    modes : "auto" or tuple of float  automatic selection, or approximate frequencies [Hz]
    driving_point : tuple of str or None  points to scale the shapes with (None: every point both hit and
                                      measured)
    tolerances : Tolerances           stability tolerances
    rule : AutoRule                   automatic-selection rule
    edge_margin : float               widening of the fitted band beyond each edge, relative
    refine : bool                     refine the unsettled poles by nonlinear least squares
    flip_response_sign : bool         multiply every FRF by -1 before fitting
    lower_residual, upper_residual : bool  residual terms of the LSFD
    blas_threads : int                BLAS threads while fitting (0: the libraries' default)
    """

    band_hz: tuple = option(kind="band", metavar=("FMIN", "FMAX"), unit="Hz",
                            help="band to fit [Hz]: its modes are reported")
    max_order: int = option(DEFAULT_MAX_ORDER, metavar="N", help="highest model order in pole pairs")
    modes: Union[str, tuple] = option("auto", kind="modes", metavar="auto|F1,F2,...", unit="Hz",
                                      help="automatic selection or approximate frequencies [Hz] (repeat the "
                                           "option to add more)")
    method: Method = option("plscf", help="pole estimator")
    driving_point: Union[tuple, None] = option(None, kind="names", metavar="POINT",
                                               default_text="every point both hit and measured",
                                               help="point to scale the shapes with (repeat the option to add more)")
    tolerances: Tolerances = option(Tolerances, nested=True, help="stability tolerances")
    rule: AutoRule = option(AutoRule, nested=True, help="automatic selection rule")
    edge_margin: float = option(DEFAULT_EDGE_MARGIN, metavar="F",
                                help="fit the poles on the band widened by this fraction each side (within the "
                                     "data), so that modes just outside the band are fitted and not reported "
                                     f"(default {DEFAULT_EDGE_MARGIN:g}; 0: the band only)")
    refine: bool = option(True, flag="--no-refine", cli_value=False,
                          help="keep the pLSCF poles as selected (by default the poles whose cluster's damping "
                               "spreads by more than 5 % are refined by nonlinear least squares on the FRFs)")
    flip_response_sign: bool = option(False, cli_value=True,
                                      help="multiply every FRF by -1: the hammer and the accelerometer were taken "
                                           "along opposite directions (every driving-point residue negative)")
    lower_residual: bool = option(True, flag="--no-lower-residual", cli_value=False,
                                  help="fit the residues without the lower residual term (the mass line of the "
                                       "modes below the band)")
    upper_residual: bool = option(True, flag="--no-upper-residual", cli_value=False,
                                  help="fit the residues without the upper residual term (the stiffness line of "
                                       "the modes above the band)")
    blas_threads: int = option(DEFAULT_BLAS_THREADS, metavar="N",
                               help=f"BLAS threads while fitting (default {DEFAULT_BLAS_THREADS}: the matrices are "
                                    "small and threads only add overhead; 0: the libraries' default)")

    SECTION: ClassVar[str] = "fit"

    def __post_init__(self):
        band = self.band_hz
        if (not isinstance(band, (tuple, list)) or len(band) != 2
                or any(isinstance(b, bool) or not isinstance(b, (int, float)) for b in band)):
            raise InputError(f"must be two numbers FMIN FMAX in Hz, got {band!r}", place="fit.band_hz")
        band = (float(band[0]), float(band[1]))
        if not (math.isfinite(band[1]) and 0 <= band[0] < band[1]):
            raise InputError(f"needs 0 <= FMIN < FMAX, got {band[0]:g} {band[1]:g}", place="fit.band_hz")
        object.__setattr__(self, "band_hz", band)
        n = self.max_order
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise InputError(f"must be a whole number >= 1, got {n!r}", place="fit.max_order")
        if self.method not in POLE_METHODS:
            raise FitError(f"unknown method {self.method!r}; known: {', '.join(POLE_METHODS)}", place="fit.method")
        modes = self.modes
        if isinstance(modes, str):
            if modes != "auto":
                raise InputError(f"must be 'auto' or frequencies in Hz, got {modes!r}", place="fit.modes")
        else:
            modes = tuple(modes)
            if not modes or any(isinstance(m, bool) or not isinstance(m, (int, float)) or not math.isfinite(m)
                                or m <= 0 for m in modes):
                raise InputError(f"frequencies must be positive, got {','.join(map(str, modes)) or 'none'}",
                                 place="fit.modes")
            object.__setattr__(self, "modes", tuple(float(m) for m in modes))
        if self.driving_point is not None:
            pts = tuple(str(p).strip() for p in self.driving_point)
            if not pts or not all(pts):
                raise InputError("must name at least one point", place="fit.driving_point")
            object.__setattr__(self, "driving_point", pts)
        e = _finite("edge_margin", self.edge_margin)
        if not 0 <= e < 1:
            raise FitError(f"must lie in [0, 1), got {e:g}", place="fit.edge_margin")
        object.__setattr__(self, "edge_margin", e)
        t = self.blas_threads
        if isinstance(t, bool) or not isinstance(t, int) or t < 0:
            raise InputError(f"must be >= 0, got {t!r}", place="fit.blas_threads")
        for name in ("refine", "flip_response_sign", "lower_residual", "upper_residual"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"must be true or false, got {getattr(self, name)!r}", place=f"fit.{name}")

    @property
    def threads(self) -> int | None:
        """BLAS threads for :func:`modalid.identify.threads.blas_threads` (None: the libraries' default)."""
        return self.blas_threads or None
