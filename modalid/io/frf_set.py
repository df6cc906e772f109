"""FRF sets: the ``modalid frf`` output and ``modalid fit`` input (HDF5).

Schema ``frf-set``, version 2 (docs/schemas.rst)::

    / attrs: schema="frf-set", schema_version=2, frf_kind, estimator,
             exponential_window_tau_s (0 when none),
             measured_direction ("x", "y", "z" or "none"; optional, "none" when absent)
    frequency_hz (n_freq)
    frf (n_freq, n_outputs, n_inputs) complex
    coherence (n_freq, n_outputs, n_inputs)
    output_point_id (n_outputs), input_point_id (n_inputs)
    point_id (n_points), point_xy_m (n_points, 2), point_region (n_points)
    hits/ input_point_id, hit, accepted, reason, n_averaged (n_outputs, n_inputs)
    hits/spectra/ (optional, version 2)  the windowed DFTs of every accepted hit:
          hit_row (n_used) row of the hit in the hit log, input_index (n_used),
          measured (n_used, n_outputs), force (n_freq, n_used) complex,
          response (n_freq, n_used, n_outputs) complex
    measured (n_outputs, n_inputs) (optional) 1 where the FRF was measured; only written when some
          FRF of the matrix was not (several runs combined, :mod:`modalid.frf.combine`)

Version 2 only adds the optional ``hits/spectra`` group (:class:`HitSpectra`),
from which ``modalid fit --bootstrap`` re-estimates the FRFs of a resample of
the hits (docs/uncertainty.rst); version 1 files are read as before.

FRFs follow the e^{+i w t} convention: an SDOF receptance has a negative
imaginary part at resonance.
"""
from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from modalid.data import FRF_UNITS, FrfSet, HitLog, HitSpectra
from modalid.errors import SchemaError, ValidationError
from modalid.hdf5 import open_hdf5, schema_file, schema_of, schema_version_of
from modalid.io.records import RESPONSE_UNITS

SCHEMA = "frf-set"
SCHEMA_VERSION = 2
_TEXT = h5py.string_dtype("utf-8")


def _text_ds(g, name, values):
    ds = g.create_dataset(name, data=np.array([str(v) for v in values], dtype=object), dtype=_TEXT)
    ds.attrs["units"] = "none"


def _num_ds(g, name, data, unit):
    ds = g.create_dataset(name, data=np.asarray(data))
    ds.attrs["units"] = unit


def write_frf_set(path, s: FrfSet) -> Path:
    """Write an FRF set atomically."""
    path = Path(path)
    with schema_file(path, SCHEMA, SCHEMA_VERSION) as f:
        f.attrs["frf_kind"] = s.frf_kind
        f.attrs["estimator"] = s.estimator
        f.attrs["exponential_window_tau_s"] = s.exponential_window_tau_s
        f.attrs["measured_direction"] = s.measured_direction
        _num_ds(f, "frequency_hz", s.frequency_hz, "Hz")
        _num_ds(f, "frf", s.frf, FRF_UNITS[s.frf_kind])
        _num_ds(f, "coherence", s.coherence, "1")
        _text_ds(f, "output_point_id", s.output_point_id)
        _text_ds(f, "input_point_id", s.input_point_id)
        _text_ds(f, "point_id", s.point_id)
        _num_ds(f, "point_xy_m", s.point_xy_m, "m")
        _text_ds(f, "point_region", s.point_region)
        h = f.create_group("hits")
        _text_ds(h, "input_point_id", s.hits.input_point_id)
        _num_ds(h, "hit", s.hits.hit, "1")
        _num_ds(h, "accepted", s.hits.accepted, "1")
        _text_ds(h, "reason", s.hits.reason)
        _num_ds(h, "n_averaged", s.n_averaged, "1")
        if s.measured is not None:
            _num_ds(f, "measured", np.asarray(s.measured, dtype=np.int8), "1")
        if s.spectra is not None:
            resp_unit = {"receptance": RESPONSE_UNITS["displacement"], "mobility": RESPONSE_UNITS["velocity"],
                         "accelerance": RESPONSE_UNITS["acceleration"]}[s.frf_kind]
            g = h.create_group("spectra")
            sp = s.spectra
            _num_ds(g, "hit_row", sp.hit_row, "1")
            _num_ds(g, "input_index", sp.input_index, "1")
            _num_ds(g, "measured", sp.measured, "1")
            _num_ds(g, "force", sp.force, "N")
            _num_ds(g, "response", sp.response, resp_unit)
            g.attrs["note"] = "numpy rfft of the windowed records, 0 Hz dropped (lines of frequency_hz)"
    return path


def _text(ds):
    return tuple(v.decode() if isinstance(v, bytes) else str(v) for v in ds[()].ravel())


def read_frf_set(path) -> FrfSet:
    """Read an FRF set; refuse a wrong schema or a newer version in one line."""

    path = Path(path)
    with open_hdf5(path) as f:
        schema = schema_of(f)
        if schema != SCHEMA:
            hint = " (a racket model file, not an FRF set)" if schema == "racket-model" else ""
            if schema is None:
                raise SchemaError(f"an HDF5 file without a 'schema' attribute, not an FRF set of this toolkit "
                                  f"(expected schema {SCHEMA!r}: write one with 'modalid frf')", file=path,
                                  place="attribute 'schema'")
            raise SchemaError(f"schema is {schema!r}, expected {SCHEMA!r}{hint}", file=path,
                              place="attribute 'schema'")
        version = schema_version_of(f, path, SCHEMA_VERSION)
        need = ("frequency_hz", "frf", "coherence", "output_point_id", "input_point_id", "point_id",
                "point_xy_m", "point_region")
        missing = [n for n in need if n not in f]
        if missing:
            raise SchemaError(f"missing dataset(s) {', '.join(missing)}", file=path)
        try:
            hits = HitLog()
            n_avg = None
            spectra = None
            if "hits" in f:
                h = f["hits"]
                hits = HitLog(_text(h["input_point_id"]), h["hit"][()], h["accepted"][()], _text(h["reason"]))
                n_avg = h["n_averaged"][()] if "n_averaged" in h else None
                if version >= 2 and "spectra" in h:
                    g = h["spectra"]
                    spectra = HitSpectra(g["hit_row"][()], g["input_index"][()], g["measured"][()].astype(bool),
                                         g["force"][()], g["response"][()])
            def attr(n, d):
                v = f.attrs.get(n, d)
                return v.decode() if isinstance(v, bytes) else v
            return FrfSet(frequency_hz=f["frequency_hz"][()], frf=f["frf"][()], coherence=f["coherence"][()],
                          output_point_id=_text(f["output_point_id"]), input_point_id=_text(f["input_point_id"]),
                          point_id=_text(f["point_id"]), point_xy_m=f["point_xy_m"][()],
                          point_region=_text(f["point_region"]), frf_kind=attr("frf_kind", "accelerance"),
                          estimator=attr("estimator", "H1"),
                          exponential_window_tau_s=float(attr("exponential_window_tau_s", 0.0)),
                          hits=hits, n_averaged=n_avg, spectra=spectra,
                          measured_direction=str(attr("measured_direction", "none")),
                          measured=f["measured"][()].astype(bool) if "measured" in f else None)
        except ValidationError as exc:
            raise SchemaError(exc.problem, file=path, place=exc.place) from None
        except (KeyError, ValueError, TypeError, OSError) as exc:
            raise SchemaError(f"unreadable content ({exc})", file=path) from None


def describe_frf_file(path) -> str:
    s = read_frf_set(path)
    acc = int(np.sum(s.hits.accepted))
    return (f"FRF set {path}: {s.frf.shape[1]} output(s) x {s.frf.shape[2]} input(s), {s.frequency_hz.size} lines "
            f"{s.frequency_hz[0]:.1f}-{s.frequency_hz[-1]:.1f} Hz, {s.frf_kind} ({FRF_UNITS[s.frf_kind]}), "
            f"estimator {s.estimator}, exponential window tau {s.exponential_window_tau_s:g} s; "
            f"hits {acc} accepted of {len(s.hits.hit)}"
            + ("; per-hit spectra kept (for 'modalid fit --bootstrap')" if s.spectra is not None else ""))
