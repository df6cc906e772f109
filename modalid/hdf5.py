"""HDF5 files of any of the toolkit's schemas: one guarded open, the schema attributes, one safe writer."""
from __future__ import annotations

import contextlib
import io
import math
from pathlib import Path

import h5py
import numpy as np

from modalid.errors import InputError, SchemaError
from modalid.inputs import input_file
from modalid.outputs import atomic_path


@contextlib.contextmanager
def new_file(tmp):
    """Yield a new HDF5 file (``h5py.File``) built in memory, written to ``tmp`` when the block succeeds.

    Use on the temporary path of :func:`modalid.outputs.atomic_path`.  The bytes
    are written with plain file I/O, so that a full disk is a clean ``OSError``
    (the output set turns it into a one-line refusal): the HDF5 library does
    not recover from a failed write to a file it has open, and may abort the
    process.
    """
    buf = io.BytesIO()
    with h5py.File(buf, "w") as f:
        yield f
    with open(tmp, "wb") as fh:
        fh.write(buf.getbuffer())


@contextlib.contextmanager
def schema_file(path, schema: str, version: int):
    """Yield a new HDF5 file of ``schema`` (its ``schema`` and ``schema_version`` attributes set) that
    replaces ``path`` atomically when the block succeeds (:func:`modalid.outputs.atomic_path` +
    :func:`new_file`): the one writer of the toolkit's files."""
    with atomic_path(Path(path)) as tmp:
        with new_file(tmp) as f:
            f.attrs["schema"] = schema
            f.attrs["schema_version"] = version
            yield f


def schema_version_of(f: h5py.File, path, newest: int) -> int:
    """The ``schema_version`` attribute as an integer in 1..newest; refuse anything else in one line."""
    v = f.attrs.get("schema_version")
    if isinstance(v, np.ndarray) and v.shape in ((), (1,)):
        v = v.reshape(-1)[0]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bytes):
        v = v.decode(errors="replace")
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(v)) or float(v) != int(v):
        raise SchemaError(f"schema_version {v!r} is not an integer", file=path, place="attribute 'schema_version'")
    version = int(v)
    if version > newest:
        raise SchemaError(f"schema_version {version} is newer than this toolkit reads ({newest}); "
                          f"upgrade modalid-impact", file=path, place="attribute 'schema_version'")
    if version < 1:
        raise SchemaError(f"unknown schema_version {version}", file=path, place="attribute 'schema_version'")
    return version


def open_hdf5(path) -> h5py.File:
    """Open an HDF5 file for reading, refusing a missing, folder, truncated or non-HDF5 path in one line."""
    try:
        path = input_file(path, "HDF5 file")
    except InputError as exc:
        raise SchemaError(exc.problem, file=exc.file, place=exc.place) from None
    try:
        return h5py.File(path, "r")
    except (OSError, RuntimeError, ValueError):
        raise SchemaError("not a readable HDF5 file (truncated or corrupted?)", file=path) from None


def schema_of(f: h5py.File) -> str | None:
    """The ``schema`` attribute of an open file (str), or None."""
    try:
        schema = f.attrs.get("schema")
    except (OSError, RuntimeError, KeyError, TypeError, ValueError):
        raise SchemaError("the 'schema' attribute is unreadable (a corrupted file?)", file=f.filename,
                          place="attribute 'schema'") from None
    return schema.decode(errors="replace") if isinstance(schema, bytes) else schema
