"""The results of the stabilisation and selection stages (frozen dataclasses).

Their settings, :class:`~modalid.settings.fit.Tolerances` and :class:`~modalid.settings.fit.AutoRule`,
are declared with the fit settings (:mod:`modalid.settings.fit`) and re-exported here; this module
imports no numpy at import (``modalid fit --help`` reads the defaults).

See :mod:`modalid.identify.stabilization` for the rule the settings belong to.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from modalid.settings.fit import AutoRule, Tolerances  # noqa: F401  (declared with the fit settings)
from modalid.settings.names import STATUS  # noqa: F401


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

    def stable(self, levels=("s",)):
        """Boolean (n,) mask of the poles whose status is in ``levels``."""
        import numpy as np          # this module stays free of numpy at import: the fit's --help reads its defaults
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
