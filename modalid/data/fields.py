"""Validation of the frozen data objects' fields: numbers, read-only arrays of fixed axes, texts.

Every data class of :mod:`modalid.data` coerces its fields in ``__post_init__`` through these
helpers, which raise :class:`modalid.errors.ValidationError` naming the field.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Mapping

import numpy as np

from modalid.errors import ValidationError

def finite_positive(obj, name, allow_zero=False, optional=False):
    v = getattr(obj, name)
    if v is None:
        if optional:
            return
        raise ValidationError("is required", place=f"field '{name}'")
    if isinstance(v, (bool, np.bool_)) or isinstance(v, (str, bytes)):
        raise ValidationError(f"must be a number, got {v!r} (a boolean or a text is not a number)",
                              place=f"field '{name}'")
    try:
        fv = float(v)
    except (TypeError, ValueError):
        raise ValidationError(f"must be a number, got {v!r}", place=f"field '{name}'") from None
    if not math.isfinite(fv):
        raise ValidationError(f"must be finite, got {v!r}", place=f"field '{name}'")
    if fv < 0 or (fv == 0 and not allow_zero):
        raise ValidationError(f"must be {'non-negative' if allow_zero else 'positive'}, got {v!r}",
                              place=f"field '{name}'")
    object.__setattr__(obj, name, fv)


def frozen_array(obj, name, shape, dtype=float, finite=True):
    """Coerce field ``name`` to a read-only array of ``shape`` (None = any length)."""
    v = getattr(obj, name)
    if np.dtype(dtype).kind == "f" and np.iscomplexobj(v):
        c = np.asarray(v)
        real, imag = np.abs(c.real), np.abs(c.imag)
        if np.any(imag > 1e-6 * max(float(real.max(initial=0.0)), 1e-300)):
            raise ValidationError(f"holds complex values (imaginary parts up to {float(imag.max()):.3g}, "
                                  f"{100 * float(imag.max()) / max(float(real.max(initial=0.0)), 1e-300):.3g} % of "
                                  f"the largest real part); real values are needed (real normal-mode shapes: "
                                  f"modalid fit realises them)", place=f"field '{name}'")
        v = c.real
    if np.dtype(dtype).kind == "f" and np.asarray(v).dtype.kind == "b":
        raise ValidationError("holds booleans, not numbers", place=f"field '{name}'")
    try:
        a = np.array(v, dtype=dtype)
    except (TypeError, ValueError):
        raise ValidationError(f"cannot be read as an array of {np.dtype(dtype).name}", place=f"field '{name}'") from None
    if a.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, a.shape)):
        raise ValidationError(f"has shape {a.shape}, expected {tuple('n' if s is None else s for s in shape)}",
                              place=f"field '{name}'")
    if finite and a.dtype.kind in "fc" and not np.all(np.isfinite(a)):
        raise ValidationError("holds NaN or infinite values", place=f"field '{name}'")
    a.setflags(write=False)
    object.__setattr__(obj, name, a)
    return a


def frozen_strings(obj, name, n=None):
    v = getattr(obj, name)
    t = tuple(str(s) for s in (v if not isinstance(v, str) else [v]))
    if n is not None and len(t) != n:
        raise ValidationError(f"has {len(t)} entries, expected {n}", place=f"field '{name}'")
    object.__setattr__(obj, name, t)
    return t


def same(a, b, rtol=0.0, atol=0.0) -> bool:
    """Array-aware equality of two toolkit dataclasses (or plain values)."""
    if dataclasses.is_dataclass(a) and dataclasses.is_dataclass(b):
        if type(a) is not type(b):
            return False
        return all(same(getattr(a, f.name), getattr(b, f.name), rtol, atol) for f in dataclasses.fields(a))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return False
        if a.dtype.kind in "fc" and b.dtype.kind in "fc":
            return bool(np.allclose(a, b, rtol=rtol, atol=atol, equal_nan=True))
        return bool(np.array_equal(a, b))
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return a.keys() == b.keys() and all(same(a[k], b[k], rtol, atol) for k in a)
    if isinstance(a, float) and isinstance(b, float):
        if math.isnan(a) and math.isnan(b):
            return True
        return math.isclose(a, b, rel_tol=rtol, abs_tol=atol) if (rtol or atol) else a == b
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y, rtol, atol) for x, y in zip(a, b))
    return a == b
