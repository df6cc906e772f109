"""Point tables: the measurement points of a racket or of any tested structure (id, x, y, region).

Sources
-------
* points CSV ``point,x_m,y_m,region`` (region = ``face`` or ``frame``), read with
  :func:`modalid.io.table.read_table` (line-numbered refusals);
* UFF datasets 15 / 2411 (nodes): node number -> point id, file x, y -> racket
  x, y [m] (converted with dataset 164); the region is not in a UFF file and is
  taken as ``face``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from modalid.data import REGIONS
from modalid.data.fields import frozen_array, frozen_strings
from modalid.errors import InputError, PhysicsWarning, ValidationError
from modalid.io.table import read_table
from modalid.io.uff import open_uff, read_nodes
from modalid.ranges import check_column, problem


@dataclass(frozen=True, eq=False)
class PointTable:
    """Measurement points.

    Attributes
    ----------
    point_id : tuple of str (n_points,)
    point_xy_m : ndarray (n_points, 2)   (x, y) [m], racket axes
    point_region : tuple of str          "face" | "frame"
    """

    point_id: Any
    point_xy_m: Any
    point_region: Any

    def __post_init__(self):
        ids = frozen_strings(self, "point_id")
        if len(set(ids)) != len(ids):
            dup = sorted({p for p in ids if ids.count(p) > 1})
            raise ValidationError(f"point id {dup[0]!r} appears twice", place="field 'point_id'")
        frozen_array(self, "point_xy_m", (len(ids), 2))
        reg = frozen_strings(self, "point_region", len(ids))
        bad = [r for r in reg if r not in REGIONS]
        if bad:
            raise ValidationError(f"region {bad[0]!r} is not one of {REGIONS}", place="field 'point_region'")

    def require(self, ids, file=None) -> "PointTable":
        """The table itself, after checking that every id in ``ids`` has coordinates."""
        have = set(self.point_id)
        missing = [p for p in ids if p not in have]
        if missing:
            raise InputError(f"no coordinates for point(s) {', '.join(missing[:8])}"
                             f"{' ...' if len(missing) > 8 else ''}: give --points POINTS.csv "
                             f"(columns point,x_m,y_m,region) or nodes (UFF 15/2411) in the file", file=file)
        return self


def read_points(path, racket: bool = True) -> PointTable:
    """Read a points CSV ``point,x_m,y_m,region``.

    Parameters
    ----------
    path : str or Path
    racket : bool      the points of a racket: a coordinate beyond a racket's range is refused (a table in
                       mm or cm); False (``modalid frf``, ``modalid fit``: any structure): warned in one line

    Returns
    -------
    PointTable

    Raises
    ------
    InputError  naming the file, the line and the column (bad number, unknown
                region, duplicate point id).
    """
    t = read_table(path, required=("point", "x_m", "y_m", "region"), text=("point", "region"))
    check_column(t, "x_m", "point_x_m", refuse=racket)
    check_column(t, "y_m", "point_y_m", refuse=racket)
    ids = [str(p).strip() for p in t["point"]]
    seen = {}
    for row, p in enumerate(ids):
        if not p:
            raise t.refuse(row, "point", "empty point id")
        if p in seen:
            raise t.refuse(row, "point", f"point {p!r} already given on line {int(t.line[seen[p]])}")
        seen[p] = row
    regions = [str(r).strip().lower() for r in t["region"]]
    for row, r in enumerate(regions):
        if r not in REGIONS:
            raise t.refuse(row, "region", f"region must be one of {', '.join(REGIONS)}, got {r!r}")
    return PointTable(ids, np.c_[t["x_m"], t["y_m"]], regions)


def points_from_nodes(nodes: dict, file=None) -> PointTable:
    """A point table from UFF nodes ``{node: (x, y, z) [m]}`` (region ``face``)."""
    ids = [str(n) for n in sorted(nodes)]
    xy = np.array([nodes[n][:2] for n in sorted(nodes)], float).reshape(-1, 2)
    far = [(i, k) for k, key in enumerate(("point_x_m", "point_y_m")) for i in range(len(xy)) if problem(key, xy[i, k])]
    if far:       # other structures may be larger: warned, not refused (a points table CSV is refused)
        import warnings
        i, k = far[0]
        warnings.warn(f"{file}: node {ids[i]}: {problem(('point_x_m', 'point_y_m')[k], xy[i, k])} (nodes in mm "
                      f"without a dataset 164? give --points POINTS.csv in metres)", PhysicsWarning, stacklevel=2)
    return PointTable(ids, xy, ["face"] * len(ids))


def read_uff_points(path) -> PointTable:
    """Point table from the nodes (datasets 15 / 2411) of a UFF file."""
    index = open_uff(path)
    nodes = read_nodes(index)
    if not nodes:
        raise InputError("no nodes (datasets 15 or 2411) in the file", file=path)
    return points_from_nodes(nodes, file=path)


def load_points(path) -> PointTable:
    """A points CSV or a UFF file with nodes, by content (UFF when not a CSV header)."""
    p = Path(path)
    if p.suffix.lower() in (".uff", ".unv", ".uf"):
        return read_uff_points(p)
    return read_points(p)
