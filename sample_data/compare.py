"""Whether a regenerated sample-data file is the committed one, within the numerics' tolerances.

``make sample-data`` keeps a committed file when the regenerated one differs from it only
within these tolerances (so the tree stays clean), and tests/test_sample_data.py demands that
regenerating reproduces every committed file within them.  They come from the numerics, never
from bytes: the truth's frequencies are tuned by a root solve whose result moves by a few 1e-9
relative with the CPU's BLAS kernels (seen: 205.0000011 vs 205.00000058 Hz), so

* a CSV cell is the same within one unit of its last written digit;
* a UFF record within :data:`UFF_PEAK_TOL` of its peak (a frequency moved by 3e-9 drifts in phase
  by 2 pi f T df/f = 1.1e-5 rad at 2.3 kHz over the 0.25 s record; seen: 1.0e-6 of the peak,
  7 levels of the 24-bit converter, under OPENBLAS_CORETYPE=Prescott), its other fields to 1e-12;
* TOML and JSON numbers within :data:`JSON_RTOL` relative.
"""
from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np

#: of a UFF record's peak: the phase drift of a 3e-9 frequency change over the record
UFF_PEAK_TOL = 2e-5
#: relative, for the numbers of truth.json and the TOML files
JSON_RTOL = 1e-6


def last_digit_unit(cell: str) -> float:
    """One unit of the last digit written in a CSV cell ("0.00401916" -> 1e-8, "671.525" -> 1e-3)."""
    mant, _, exp = cell.lower().partition("e")
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    return 10.0 ** (int(exp or 0) - decimals)


def _csv(made: Path, committed: Path):
    a, b = made.read_text().splitlines(), committed.read_text().splitlines()
    if len(a) != len(b) or a[:1] != b[:1]:
        return "a different header or number of lines"
    for line_no, (ra, rb) in enumerate(zip(a[1:], b[1:]), start=2):
        ca_, cb_ = ra.split(","), rb.split(",")
        if len(ca_) != len(cb_):
            return f"line {line_no}: a different number of cells"
        for ca, cb in zip(ca_, cb_):
            try:
                fa, fb = float(ca), float(cb)
            except ValueError:
                if ca != cb:
                    return f"line {line_no}: {ca!r} != {cb!r}"
                continue
            if math.isnan(fa) or math.isnan(fb):
                if not (math.isnan(fa) and math.isnan(fb)):
                    return f"line {line_no}: {ca} != {cb}"
                continue
            if not abs(fa - fb) <= 1.01 * max(last_digit_unit(ca), last_digit_unit(cb)):   # inf - inf: NaN
                if fa != fb:
                    return f"line {line_no}: {ca} != {cb}"
    return None


def numbers(a, b, where=""):
    """The first difference between two parsed JSON / TOML documents (numbers within JSON_RTOL), or None."""
    if isinstance(a, dict):
        if not isinstance(b, dict) or a.keys() != b.keys():
            return f"{where}: different keys"
        for k in a:
            d = numbers(a[k], b[k], f"{where}.{k}")
            if d:
                return d
    elif isinstance(a, list):
        if not isinstance(b, list) or len(a) != len(b):
            return f"{where}: different lengths"
        for i, (x, y) in enumerate(zip(a, b)):
            d = numbers(x, y, f"{where}[{i}]")
            if d:
                return d
    elif isinstance(a, float) or isinstance(b, float):
        if not (isinstance(a, (int, float)) and isinstance(b, (int, float))
                and math.isclose(a, b, rel_tol=JSON_RTOL, abs_tol=1e-12)):
            return f"{where}: {a} != {b}"
    elif a != b:
        return f"{where}: {a!r} != {b!r}"
    return None


def _uff(made: Path, committed: Path):
    import pyuff
    ua, ub = pyuff.UFF(str(made)), pyuff.UFF(str(committed))
    ta, tb = ua.get_set_types(), ub.get_set_types()
    if len(ta) != len(tb) or np.any(np.asarray(ta) != np.asarray(tb)):
        return "different data sets"
    for i in range(len(ta)):
        da, db = ua.read_sets(i), ub.read_sets(i)
        if da.keys() != db.keys():
            return f"dataset {i}: different fields"
        for k in da:
            va, vb = da[k], db[k]
            if isinstance(va, np.ndarray) and va.dtype.kind in "fc" and va.ndim == 1 and k == "data":
                ok = va.shape == vb.shape and (vb.size == 0 or bool(
                    np.all(np.abs(va - vb) <= UFF_PEAK_TOL * np.abs(vb).max())))   # a NaN sample: not the same
            elif isinstance(va, np.ndarray):
                ok = va.shape == np.shape(vb) and np.allclose(va, vb, rtol=1e-12, atol=0)
            elif isinstance(va, float):
                ok = isinstance(vb, float) and math.isclose(va, vb, rel_tol=1e-12)
            else:
                ok = va == vb
            if not ok:
                return f"dataset {i} ({k})"
    return None


def difference(made, committed) -> str | None:
    """Where a regenerated file differs from the committed one beyond the tolerances, or None (module doc)."""
    made, committed = Path(made), Path(committed)
    if made.read_bytes() == committed.read_bytes():
        return None
    if made.suffix == ".csv":
        d = _csv(made, committed)
    elif made.suffix == ".uff":
        d = _uff(made, committed)
    elif made.suffix == ".json":
        d = numbers(json.loads(made.read_text()), json.loads(committed.read_text()))
    elif made.suffix == ".toml":
        d = numbers(tomllib.loads(made.read_text()), tomllib.loads(committed.read_text()))
    else:
        d = "different bytes"
    return f"{committed}: {d}" if d else None
