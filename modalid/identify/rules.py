"""The settings and results of the stabilisation and selection stages (frozen dataclasses).

See :mod:`modalid.identify.stabilization` for the rule the settings belong to.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from modalid.errors import FitError

STATUS = ("o", "f", "d", "v", "s")


@dataclass(frozen=True)
class Tolerances:
    """Stability tolerances (relative frequency, relative damping, 1 - MAC of the vector)."""

    frequency: float = 0.01
    damping: float = 0.05
    vector: float = 0.02

    def __post_init__(self):
        for n in ("frequency", "damping", "vector"):
            v = float(getattr(self, n))
            if not (0 < v < 1):
                raise FitError(f"tolerance must lie in (0, 1), got {v}", place=f"option --tol-{n}")
            object.__setattr__(self, n, v)


@dataclass(frozen=True)
class AutoRule:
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

    max_damping: float = 0.2
    cluster_distance: float = 0.02
    min_orders: int = 6
    keep_fraction: float = 0.1
    window: float = 0.05
    levels: tuple = ("s", "v")
    min_mpc: float = 0.6
    min_contribution: float = 0.05
    min_gain: float = 3.0
    min_coherence: float = 0.5
    weak_min_orders: float = 0.15
    weak_min_gain: float = 5.0
    collinear_mac: float = 0.9
    neighbour_halfbands: float = 10.0

    def __post_init__(self):
        checks = {   # field: (low, high, inclusive low, option)
            "max_damping": (0.0, 1.0, False, "--max-damping"),
            "cluster_distance": (0.0, 1.0, False, "--cluster-distance"),
            "keep_fraction": (0.0, 1.0, False, "--keep-fraction"),
            "window": (0.0, 1.0, False, "window"),
            "min_mpc": (0.0, 1.0, True, "--min-mpc"),
            "min_contribution": (0.0, 1.0, True, "--min-contribution"),
            "min_coherence": (0.0, 1.0, True, "--min-coherence"),
            "weak_min_orders": (0.0, 1.0, False, "weak_min_orders"),
            "collinear_mac": (0.0, 1.0, False, "collinear_mac"),
        }
        for name, (lo, hi, incl, opt) in checks.items():
            v = float(getattr(self, name))
            ok = (lo <= v if incl else lo < v) and v <= hi
            if not ok:
                raise FitError(f"must lie in {'[' if incl else '('}{lo:g}, {hi:g}], got {v:g}", place=f"option {opt}")
            object.__setattr__(self, name, v)
        g = float(self.min_gain)
        if not (np.isfinite(g) and g >= 1.0):
            raise FitError(f"must be a number >= 1, got {g:g}", place="option --min-gain")
        object.__setattr__(self, "min_gain", g)
        for name in ("weak_min_gain", "neighbour_halfbands"):
            v = float(getattr(self, name))
            if not (np.isfinite(v) and v >= 1.0):
                raise FitError(f"must be a number >= 1, got {v:g}", place=f"option {name}")
            object.__setattr__(self, name, v)
        if int(self.min_orders) != self.min_orders or self.min_orders < 1:
            raise FitError(f"must be a whole number >= 1, got {self.min_orders}", place="option --min-orders")
        object.__setattr__(self, "min_orders", int(self.min_orders))


@dataclass(frozen=True, eq=False)
class Diagram:
    """Stabilisation diagram: every pole of every order, flattened.

    Attributes
    ----------
    orders : ndarray (n_orders,)        model orders (pole pairs)
    order_index : ndarray of int (n,)   index into ``orders`` of each pole
    poles : ndarray complex (n,)        [rad/s]
    frequency_hz, damping_ratio : ndarray (n,)
    vectors : ndarray complex (n, n_vec)  unit-norm residue-shape vectors (0 when unknown)
    status : ndarray of str (n,)        "o", "f", "d", "v" or "s"
    tolerances : Tolerances
    """

    orders: Any
    order_index: Any
    poles: Any
    frequency_hz: Any
    damping_ratio: Any
    vectors: Any
    status: Any
    tolerances: Tolerances = field(default_factory=Tolerances)

    def stable(self, levels=("s",)) -> np.ndarray:
        return np.isin(self.status, levels)


@dataclass(frozen=True, eq=False)
class Selection:
    """Selected physical poles.

    Attributes
    ----------
    index : ndarray of int (n_modes,)   index into the diagram's flat arrays, by frequency
    clusters : tuple of ndarray         member indices of each selected cluster
    sizes : ndarray of int (n_modes,)   number of orders in each cluster
    all_clusters : tuple of ndarray     every cluster found (steps 1-4), kept or not
    mode : str                          "auto" or "manual"
    """

    index: Any
    clusters: tuple
    sizes: Any
    all_clusters: tuple
    mode: str
