"""What a lab file is: the one place where the toolkit tells its file formats apart.

:func:`detect` looks at a file's first bytes, its suffix and (for HDF5) its schema attribute, and
names its format. ``modalid inspect``, ``modalid frf``, ``modalid fit`` and ``modalid campaign``
choose their readers from these (:mod:`modalid.io.lab`), so a file is recognised the same way by
every command.
"""
from __future__ import annotations

from pathlib import Path
from modalid.hdf5 import open_hdf5, schema_of

#: the signature every HDF5 file starts with
HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"
#: suffixes of universal files (UFF); a text file with another suffix is tried as UFF as well
UFF_SUFFIXES = (".uff", ".unv", ".uf")

#: the formats :func:`detect` names, with words for messages
FORMATS = {
    "frf-set": "an FRF set (HDF5)",
    "racket-model": "a racket model file (HDF5)",
    "hdf5": "an HDF5 file of another schema",
    "uff": "a universal file (UFF)",
    "csv": "a CSV table",
    "toml": "a TOML file",
    "binary": "a binary file of unknown format",
}


def is_hdf5(path) -> bool:
    """Whether the file starts with the HDF5 signature."""
    with open(path, "rb") as fh:
        return fh.read(8) == HDF5_MAGIC


def looks_binary(path) -> bool:
    """Whether the file's first 4 KiB hold a NUL byte (no text format of the toolkit has one)."""
    with open(path, "rb") as fh:
        return b"\x00" in fh.read(4096)


def detect(path) -> str:
    """The format of the file at ``path``: a key of :data:`FORMATS`.

    HDF5 is recognised by its signature, whatever the suffix, and named by its ``schema``
    attribute; ``.csv`` and ``.toml`` by their suffix; a UFF by its suffix or, for another
    suffix, by being text. The file is not otherwise checked: its reader refuses what is wrong
    in it.
    """
    path = Path(path)
    if is_hdf5(path):
        with open_hdf5(path) as f:
            schema = schema_of(f)
        return schema if schema in ("frf-set", "racket-model") else "hdf5"
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return "csv"
    if suffix == ".toml":
        return "toml"
    if suffix in UFF_SUFFIXES or not looks_binary(path):
        return "uff"
    return "binary"

