"""CSV layout of hammer time records (one row a sample).

Layout
------
::

    hit,point,time_s,force_n,a_1_m_per_s2[,a_7_m_per_s2 ...]
    1,12,0.0,0.013,-0.002
    1,12,6.103515625e-05,0.011,0.004
    ...
    2,12,0.0,...

* ``hit``: running number of the hit in the file (integer); the rows of one hit
  are contiguous and have the same ``hit``;
* ``point``: the point hit (text; the same on every row of a hit);
* ``time_s``: sample time [s], evenly spaced within a hit (the sample rate is
  1 / its step); every hit has the same number of samples;
* ``force_n``: hammer force [N], +z;
* one column per sensor, ``<q>_<point>_<unit>`` with q/unit ``a``/``m_per_s2``
  (acceleration [m/s^2]), ``v``/``m_per_s`` (velocity [m/s]) or ``d``/``m``
  (displacement [m]); one kind in a file.

Lines starting with ``#`` and blank lines are ignored (modalid.io.table).
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Sequence

import numpy as np

from modalid.errors import InputError
from modalid.io.table import read_table
from modalid.io.records import Hit
from modalid.inputs import input_file
from modalid.outputs import atomic_path

_COLUMN = re.compile(r"^(a|v|d)_(.+)_(m_per_s2|m_per_s|m)$")
_KIND = {"a": ("acceleration", "m_per_s2"), "v": ("velocity", "m_per_s"), "d": ("displacement", "m")}
_PREFIX = {v[0]: (k, v[1]) for k, v in _KIND.items()}


def _header(path: Path) -> list[str]:
    try:
        with open(path, encoding="utf-8", errors="strict") as fh:
            for line in fh:
                s = line.strip()
                if s and not s.startswith("#"):
                    return [c.strip() for c in s.split(",")]
    except UnicodeDecodeError:
        raise InputError("not a text CSV file (binary content)", file=path) from None
    raise InputError("empty file (no header line)", file=path)


def read_time_csv(path) -> list[Hit]:
    """Read hammer time records in the CSV layout of this module.

    Raises
    ------
    InputError  naming the file, the line and the column: missing force column,
                no sensor column, mixed kinds, a hit with uneven time steps, hits of
                different lengths, a point that changes within a hit.
    """
    path = input_file(path, "CSV file")
    cols = _header(path)
    for need in ("hit", "point", "time_s"):
        if need not in cols:
            raise InputError(f"missing column '{need}' (layout: hit,point,time_s,force_n,a_<point>_m_per_s2...)",
                             file=path, place="line 1")
    if "force_n" not in cols:
        raise InputError("missing column 'force_n' (missing force channel)", file=path, place="line 1")
    sensors = [(c, _COLUMN.match(c)) for c in cols]
    sensors = [(c, m) for c, m in sensors if m]
    if not sensors:
        raise InputError("no response column (a_<point>_m_per_s2, v_<point>_m_per_s or d_<point>_m)",
                         file=path, place="line 1")
    kinds = {m.group(1) for _, m in sensors}
    if len(kinds) > 1:
        raise InputError(f"response columns mix kinds {sorted(kinds)}; one kind a file", file=path, place="line 1")
    for c, m in sensors:
        if _KIND[m.group(1)][1] != m.group(3):
            raise InputError(f"column '{c}': unit suffix must be {_KIND[m.group(1)][1]}", file=path, place="line 1")
    kind = _KIND[kinds.pop()][0]
    t = read_table(path, required=["hit", "point", "time_s", "force_n"] + [c for c, _ in sensors], text=("point",))
    hit_no = t["hit"]
    if np.any(hit_no != np.round(hit_no)):
        row = int(np.nonzero(hit_no != np.round(hit_no))[0][0])
        raise t.refuse(row, "hit", "hit number must be an integer")
    starts = np.r_[0, np.nonzero(np.diff(hit_no) != 0)[0] + 1]
    ends = np.r_[starts[1:], len(hit_no)]
    seen = set()
    hits, per_point = [], {}
    outs = [m.group(2) for _, m in sensors]
    resp_all = np.stack([t[c] for c, _ in sensors], axis=1)
    n0 = None
    for a, b in zip(starts, ends):
        h = int(hit_no[a])
        if h in seen:
            raise t.refuse(a, "hit", f"hit {h} appears again after other hits (rows of a hit must be contiguous)")
        seen.add(h)
        pts = set(t["point"][a:b])
        if len(pts) > 1:
            raise t.refuse(a, "point", f"hit {h} has rows with different points {sorted(pts)}")
        if b - a < 4:
            raise t.refuse(a, "time_s", f"hit {h} has {b - a} samples; at least 4 are needed")
        tt = t["time_s"][a:b]
        dt = np.diff(tt)
        if not (dt[0] > 0 and np.allclose(dt, dt[0], rtol=1e-6, atol=1e-12)):
            bad = int(np.argmax(~np.isclose(dt, dt[0], rtol=1e-6, atol=1e-12))) if dt[0] > 0 else 0
            raise t.refuse(a + bad + 1, "time_s", f"time steps of hit {h} are not even and increasing")
        fs = 1.0 / float(np.mean(dt))
        if n0 is None:
            n0, fs0 = b - a, fs
        elif b - a != n0:
            raise t.refuse(a, "hit", f"hit {h} has {b - a} samples, the first hit {n0}")
        elif abs(fs - fs0) > 1e-6 * fs0:
            raise t.refuse(a, "time_s", f"hit {h} is sampled at {fs:g} Hz, the first hit at {fs0:g} Hz; one FRF set "
                                        "needs one sample rate")
        p = str(t["point"][a]).strip()
        per_point[p] = per_point.get(p, 0) + 1
        hits.append(Hit(input_point_id=p, hit=per_point[p], sample_rate_hz=fs,
                        force_n=t["force_n"][a:b], response=resp_all[a:b], output_point_id=outs,
                        response_kind=kind, start_time_s=float(tt[0]),
                        source=f"lines {int(t.line[a])}-{int(t.line[b - 1])}"))
    return hits


def write_time_csv(path, hits: Sequence[Hit]) -> Path:
    """Write hits in the CSV layout of this module (atomically)."""
    hits = list(hits)
    if not hits:
        raise InputError("no hits to write")
    outs = hits[0].output_point_id
    kind = hits[0].response_kind
    q, unit = _PREFIX[kind]
    for h in hits:
        if h.output_point_id != outs or h.response_kind != kind:
            raise InputError("all hits must have the same sensors and response kind for the CSV layout")
    header = ["hit", "point", "time_s", "force_n"] + [f"{q}_{o}_{unit}" for o in outs]
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(",".join(header) + "\n")
            for n, h in enumerate(hits, start=1):
                block = np.column_stack([h.time_s, h.force_n, h.response])
                for row in block:
                    fh.write(f"{n},{h.input_point_id}," + ",".join(f"{v:.10g}" for v in row) + "\n")
    return path
