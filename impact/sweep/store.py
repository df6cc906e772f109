"""The chunk folder of a sweep: chunks written as they finish, resumed, merged atomically.

Beside ``RESULTS.parquet`` the sweep keeps ``RESULTS.parquet.chunks/``::

    manifest.json          the sweep's fingerprint (spec, racket file's SHA-256, points,
                           package version), the row count and the chunk size
    chunk-000000.parquet   rows [0, chunk_rows), written when that task finished
    chunk-000001.parquet   ...

Each chunk is written to a temporary file in the folder and renamed, so a killed sweep
leaves only whole chunks.  A rerun with the same spec finds the folder, checks the
fingerprint and computes only the missing chunks; a folder of another sweep is refused.
At the end the chunks are merged, in order, into a temporary file beside the output, which
is renamed over it (:mod:`modalid.outputs`), and the folder is removed (only the files the
sweep wrote; a folder holding anything else is left, with a warning).
"""
from __future__ import annotations

import contextlib
import json
import os
import re
import warnings
from pathlib import Path

from modalid.errors import InputError
from modalid.outputs import atomic_path

MANIFEST = "manifest.json"
_CHUNK = re.compile(r"^chunk-(\d{6,})\.parquet$")
_STALE = re.compile(r"^\.(chunk-\d{6,}\.parquet\.\d+|manifest\.json)\.tmp$")   # a killed write


def chunk_folder(output) -> Path:
    """The chunk folder of an output file: ``OUTPUT.chunks`` beside it."""
    output = Path(output)
    return output.with_name(output.name + ".chunks")


class ChunkStore:
    """The chunk folder of one sweep (module doc).

    Parameters
    ----------
    output : path
        The sweep's output file.
    fingerprint : str
        The sweep's fingerprint (:func:`impact.sweep.spec.fingerprint`).
    n_rows, chunk_rows : int
        Rows of the sweep and of a chunk.
    """

    def __init__(self, output, fingerprint: str, n_rows: int, chunk_rows: int):
        self.output = Path(output)
        self.folder = chunk_folder(output)
        self.fingerprint = fingerprint
        self.n_rows = int(n_rows)
        self.chunk_rows = int(chunk_rows)
        self.n_chunks = max(1, -(-self.n_rows // self.chunk_rows))

    def rows(self, i: int) -> tuple[int, int]:
        """Row range [r0, r1) of chunk i."""
        return i * self.chunk_rows, min((i + 1) * self.chunk_rows, self.n_rows)

    def path(self, i: int) -> Path:
        return self.folder / f"chunk-{i:06d}.parquet"

    def _manifest(self) -> dict:
        return {"fingerprint": self.fingerprint, "n_rows": self.n_rows, "chunk_rows": self.chunk_rows,
                "n_chunks": self.n_chunks}

    def open(self) -> list[int]:
        """Create or resume the folder; return the chunks already done.

        Raises
        ------
        InputError
            The folder exists and belongs to another sweep (or is not a folder).
        """
        import pyarrow.parquet as pq

        if self.folder.exists() and not self.folder.is_dir():
            raise InputError("exists and is not a chunk folder; remove it or choose another output",
                             file=self.folder)
        if not self.folder.exists():
            self.folder.mkdir(parents=True)
            self._write_manifest()
            return []
        mpath = self.folder / MANIFEST
        try:
            manifest = json.loads(mpath.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            raise InputError("is not the chunk folder of a sweep (no readable manifest.json); remove it or "
                             "choose another output", file=self.folder) from None
        if manifest != self._manifest():
            raise InputError("holds the chunks of another sweep (the spec, the racket file or the points "
                             "changed); remove the folder to start afresh, or restore the spec to resume",
                             file=self.folder)
        self._remove_stale()
        done = []
        for name in sorted(os.listdir(self.folder)):
            m = _CHUNK.match(name)
            if not m:
                continue
            i = int(m.group(1))
            try:
                ok = i < self.n_chunks and pq.read_metadata(self.folder / name).num_rows == \
                    self.rows(i)[1] - self.rows(i)[0]
            except Exception:        # an unreadable file: computed again
                ok = False
            if ok:
                done.append(i)
            else:
                (self.folder / name).unlink()
        return done

    def _remove_stale(self):
        for name in os.listdir(self.folder):
            if _STALE.match(name):
                with contextlib.suppress(FileNotFoundError):
                    (self.folder / name).unlink()

    def _write_manifest(self):
        tmp = self.folder / f".{MANIFEST}.tmp"
        tmp.write_text(json.dumps(self._manifest(), indent=1), encoding="utf-8")
        os.replace(tmp, self.folder / MANIFEST)

    def write(self, i: int, table) -> None:
        """Write chunk i (a pyarrow Table) atomically."""
        import pyarrow.parquet as pq

        final = self.path(i)
        tmp = final.with_name(f".{final.name}.{os.getpid()}.tmp")
        try:
            pq.write_table(table, tmp)
            os.replace(tmp, final)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
            raise

    def merge(self, schema) -> Path:
        """Merge every chunk, in order, into the output (atomically); return the output path."""
        import pyarrow.parquet as pq

        with atomic_path(self.output) as tmp:
            with pq.ParquetWriter(tmp, schema) as writer:
                for i in range(self.n_chunks):
                    writer.write_table(pq.read_table(self.path(i), schema=schema))
        return self.output

    def remove(self) -> None:
        """Remove the chunk files, the manifest and the folder (if nothing else is in it)."""
        for i in range(self.n_chunks):
            with contextlib.suppress(FileNotFoundError):
                self.path(i).unlink()
        with contextlib.suppress(FileNotFoundError):
            (self.folder / MANIFEST).unlink()
        self._remove_stale()
        try:
            self.folder.rmdir()
        except OSError:
            warnings.warn(f"{self.folder}: left in place: it holds files the sweep did not write", stacklevel=2)
