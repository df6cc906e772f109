"""The back half's lab files: impact points (``--points``) and rebound tests (``impact report``).

Both are CSV tables read through :func:`modalid.io.table.read_table` (a malformed file is refused in
one line naming the file, the line and the column) with the unit checks of docs/ranges.rst.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modalid.io.table import read_table
from modalid.ranges import check_column

#: the columns of a rebound-test CSV
REBOUND_COLUMNS = ("x_m", "y_m", "inbound_speed_m_per_s", "rebound_speed_m_per_s")


def read_impact_points(path) -> np.ndarray:
    """Read a points file (CSV with columns ``x_m,y_m``) -> (n, 2) [m].

    Malformed files are refused with one line naming the file, the line and
    the column (:func:`modalid.io.table.read_table`).
    """
    t = read_table(path, required=("x_m", "y_m"))
    check_column(t, "x_m", "point_x_m")
    check_column(t, "y_m", "point_y_m")
    return np.column_stack([t["x_m"], t["y_m"]])


@dataclass(frozen=True, eq=False)
class ReboundTests:
    """Rebound tests on a free racket at rest.

    Attributes
    ----------
    x_m, y_m : ndarray (n,)              impact points [m]
    inbound_speed_m_per_s : ndarray (n,)  ball speed toward the strings [m/s]
    rebound_speed_m_per_s : ndarray (n,)  ball speed after the impact [m/s]
    line : ndarray (n,) int               line of each test in its file
    path : str
    """

    x_m: np.ndarray
    y_m: np.ndarray
    inbound_speed_m_per_s: np.ndarray
    rebound_speed_m_per_s: np.ndarray
    line: np.ndarray
    path: str = ""

    def __len__(self) -> int:
        return len(self.x_m)

    @property
    def measured_rebound_power(self) -> np.ndarray:
        """e_measured = rebound / inbound speed [-]."""
        return self.rebound_speed_m_per_s / self.inbound_speed_m_per_s

    @property
    def points(self) -> np.ndarray:
        return np.column_stack([self.x_m, self.y_m])


def read_rebound_tests(path, props=None) -> ReboundTests:
    """Read a rebound-test CSV, refusing bad rows with their line.

    Parameters
    ----------
    path : str or Path
    props : modalid.data.Properties, optional
        When given, a test outside the head ellipse is refused.

    Raises
    ------
    InputError
        Missing columns, a bad cell, a non-positive inbound speed, a negative
        rebound speed, a rebound faster than the inbound ball (a racket at rest
        cannot give energy to the ball), a point off the face.
    """
    t = read_table(path, required=REBOUND_COLUMNS)
    for col, key in (("x_m", "point_x_m"), ("y_m", "point_y_m"), ("inbound_speed_m_per_s", None),
                     ("rebound_speed_m_per_s", None)):
        check_column(t, col, key)
    v, r = t["inbound_speed_m_per_s"], t["rebound_speed_m_per_s"]
    for i in range(len(t)):
        if not v[i] > 0:
            raise t.refuse(i, "inbound_speed_m_per_s", f"must be > 0 (a speed toward the strings), got {v[i]:g}")
        if r[i] < 0:
            raise t.refuse(i, "rebound_speed_m_per_s", f"must be >= 0 (speeds are magnitudes), got {r[i]:g}")
        if r[i] > v[i]:
            raise t.refuse(i, "rebound_speed_m_per_s",
                           f"{r[i]:g} m/s is above the inbound {v[i]:g} m/s: a racket at rest cannot give the "
                           f"ball energy")
        if props is not None and not props.on_face(t["x_m"][i], t["y_m"][i]):
            raise t.refuse(i, "x_m", f"({t['x_m'][i]:g}, {t['y_m'][i]:g}) m lies outside the head ellipse of "
                                     f"{props.name}")
    return ReboundTests(x_m=t["x_m"], y_m=t["y_m"], inbound_speed_m_per_s=v, rebound_speed_m_per_s=r,
                        line=t.line, path=t.path)
