"""Readers of the string bed's lab files: COR tests and static load-deflection tests (CSV, docs/formats.rst).

Every bad row is refused in one line naming the file, the line, the column and the likely fix.
"""
from __future__ import annotations

import numpy as np

from modalid.data.stringbed_tests import SPECIMENS, CorTests, StaticTests
from modalid.io.table import read_table
from modalid.ranges import check_column

COR_REQUIRED = ("inbound_speed_m_per_s", "rebound_speed_m_per_s")
COR_OPTIONAL = ("contact_time_s", "peak_force_n")
STATIC_COLUMNS = ("force_n", "deflection_m", "specimen")
#: above these a value is taken as a unit mistake (km/h, ms) and refused
MAX_SPEED_M_PER_S = 100.0
MAX_CONTACT_TIME_S = 0.05
#: negative static forces down to this fraction of the largest force are load-cell noise near zero
NEGATIVE_FORCE_FRACTION = 0.05


def read_cor_tests(path) -> CorTests:
    """Read and check a COR-test CSV (docs/formats.rst).

    Raises
    ------
    InputError
        Naming the line: a missing column, an empty or non-numeric or NaN cell, a
        non-positive speed, contact time or peak force, a rebound faster than the
        inbound ball, a speed above 100 m/s or a contact time above 50 ms (unit
        mistakes: km/h, ms).
    """
    t = read_table(path, COR_REQUIRED, COR_OPTIONAL)
    for col in ("inbound_speed_m_per_s", "rebound_speed_m_per_s", "contact_time_s", "peak_force_n"):
        check_column(t, col)
    n = len(t)
    v, vr = t["inbound_speed_m_per_s"], t["rebound_speed_m_per_s"]
    Tc = t["contact_time_s"] if "contact_time_s" in t else np.full(n, np.nan)
    Fp = t["peak_force_n"] if "peak_force_n" in t else np.full(n, np.nan)
    _check_cor_rows(t, v, vr, Tc, Fp)
    return CorTests(path=t.path, line=t.line, inbound_speed_m_per_s=v, rebound_speed_m_per_s=vr,
                    contact_time_s=Tc, peak_force_n=Fp)


def _cor_problems(t, v, vr, Tc, Fp):
    """The checks of a COR test, in the order a refusal names them: (column, bad mask, message of a row)."""
    out = []
    for name, val in (("inbound_speed_m_per_s", v), ("rebound_speed_m_per_s", vr)):
        out.append((name, ~(val > 0), lambda i, a_=val: f"speed must be positive (a magnitude), got {a_[i]:g}"))
        out.append((name, val > MAX_SPEED_M_PER_S,
                    lambda i, a_=val: f"speed {a_[i]:g} m/s is implausible for a ball on strings "
                                      f"(above {MAX_SPEED_M_PER_S:g} m/s; km/h? give m/s)"))
    out.append(("rebound_speed_m_per_s", vr > v, lambda i: f"rebound {vr[i]:g} m/s is faster than the inbound "
                                                           f"{v[i]:g} m/s (e_BG {vr[i] / v[i]:.3f} > 1)"))
    timed = np.isfinite(Tc)
    out.append(("contact_time_s", timed & ~(Tc > 0), lambda i: f"contact time must be positive, got {Tc[i]:g}"))
    out.append(("contact_time_s", timed & (Tc > MAX_CONTACT_TIME_S),
                lambda i: f"contact time {Tc[i]:g} s is implausible (above {MAX_CONTACT_TIME_S:g} s; "
                          f"milliseconds? give seconds)"))
    out.append(("peak_force_n", np.isfinite(Fp) & ~(Fp > 0), lambda i: f"peak force must be positive, got {Fp[i]:g}"))
    return out


def _check_cor_rows(t, v, vr, Tc, Fp):
    """Refuse the first bad test (by line; on that line the first failed check), checked for all rows at once."""
    problems = _cor_problems(t, v, vr, Tc, Fp)
    first = [int(np.argmax(bad)) if bad.any() else len(v) for _, bad, _ in problems]
    i = min(first)
    if i < len(v):
        name, _, message = next(p for p, f in zip(problems, first) if f == i)
        raise t.refuse(i, name, message(i))


def read_static_tests(path) -> StaticTests:
    """Read and check a static load-deflection CSV (docs/formats.rst).

    Raises
    ------
    InputError
        Naming the line: a missing column, an empty, non-numeric or NaN cell, a
        negative force or deflection, an unknown specimen.
    """
    t = read_table(path, STATIC_COLUMNS, text=("specimen",))
    check_column(t, "force_n", "static_force_n")
    check_column(t, "deflection_m")
    F, x, sp = t["force_n"], t["deflection_m"], t["specimen"]
    for i in range(len(t)):
        if F[i] < -NEGATIVE_FORCE_FRACTION * max(float(np.max(F)), 0.0):
            raise t.refuse(i, "force_n", f"force {F[i]:g} N is negative (compression is positive; small "
                                         f"negative readings near zero load, within "
                                         f"{NEGATIVE_FORCE_FRACTION:.0%} of the largest force, are accepted)")
        if x[i] < 0:
            raise t.refuse(i, "deflection_m", f"deflection must be non-negative (compression), got {x[i]:g}")
        if sp[i] not in SPECIMENS:
            raise t.refuse(i, "specimen", f"specimen {sp[i]!r} is not one of {', '.join(SPECIMENS)}")
    return StaticTests(path=t.path, line=t.line, force_n=F, deflection_m=x, specimen=tuple(sp))
