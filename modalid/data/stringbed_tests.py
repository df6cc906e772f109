"""The string bed's lab tests as data: ball-on-clamped-strings COR tests and static load-deflection tests (SI).

Read by :mod:`modalid.io.stringbed_tests`, fitted by :mod:`modalid.stringbed`, resampled by its bootstrap.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modalid.errors import ValidationError

#: the specimens of a static test: the ball alone, or the ball pressed on the strings
SPECIMENS = ("ball", "ball_on_strings")


def _frozen(a, dtype=float):
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class CorTests:
    """Ball-on-clamped-strings COR tests (SI), one entry a test.

    Attributes
    ----------
    path : str                 file the tests came from
    line : ndarray of int      line of each test in the file
    inbound_speed_m_per_s, rebound_speed_m_per_s : ndarray  [m/s]
    contact_time_s : ndarray   [s], NaN where not measured
    peak_force_n : ndarray     [N], NaN where not measured
    """

    path: str
    line: np.ndarray
    inbound_speed_m_per_s: np.ndarray
    rebound_speed_m_per_s: np.ndarray
    contact_time_s: np.ndarray
    peak_force_n: np.ndarray

    def __post_init__(self):
        n = len(self.inbound_speed_m_per_s)
        object.__setattr__(self, "line", _frozen(self.line, int))
        for name in ("inbound_speed_m_per_s", "rebound_speed_m_per_s", "contact_time_s", "peak_force_n"):
            a = _frozen(getattr(self, name))
            if a.shape != (n,):
                raise ValidationError(f"has shape {a.shape}, expected ({n},)", place=f"field '{name}'")
            object.__setattr__(self, name, a)

    def __len__(self):
        return len(self.line)

    @property
    def e_bg(self) -> np.ndarray:
        return self.rebound_speed_m_per_s / self.inbound_speed_m_per_s

    @property
    def has_contact_time(self) -> np.ndarray:
        return np.isfinite(self.contact_time_s)


@dataclass(frozen=True, eq=False)
class StaticTests:
    """Static load-deflection tests (SI), one entry a point.

    Attributes
    ----------
    path : str
    line : ndarray of int
    force_n : ndarray [N]
    deflection_m : ndarray [m]
    specimen : tuple of str   "ball" or "ball_on_strings"
    """

    path: str
    line: np.ndarray
    force_n: np.ndarray
    deflection_m: np.ndarray
    specimen: tuple

    def __post_init__(self):
        object.__setattr__(self, "line", _frozen(self.line, int))
        object.__setattr__(self, "force_n", _frozen(self.force_n))
        object.__setattr__(self, "deflection_m", _frozen(self.deflection_m))
        object.__setattr__(self, "specimen", tuple(str(s) for s in self.specimen))
        bad = [s for s in self.specimen if s not in SPECIMENS]
        if bad:
            raise ValidationError(f"specimen {bad[0]!r} is not one of {', '.join(SPECIMENS)}", place="field 'specimen'")

    def __len__(self):
        return len(self.line)

    def mask(self, specimen: str) -> np.ndarray:
        return np.array([s == specimen for s in self.specimen], dtype=bool)
