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

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from modalid.data import DIRECTIONS, REGIONS, _array, _strings
from modalid.errors import SchemaError, ValidationError
from modalid.hdf5 import new_file, schema_version_of
from modalid.outputs import atomic_path

SCHEMA = "frf-set"
SCHEMA_VERSION = 2
FRF_KINDS = ("receptance", "mobility", "accelerance")
FRF_UNITS = {"receptance": "m/N", "mobility": "m/s/N", "accelerance": "m/s^2/N"}
ESTIMATORS = ("H1", "H2", "Hv", "imported")
_TEXT = h5py.string_dtype("utf-8")


@dataclass(frozen=True, eq=False)
class HitLog:
    """Every hit of a test, accepted or not, with its reason.

    Attributes
    ----------
    input_point_id : tuple of str (n_hits,)
    hit : ndarray of int (n_hits,)       hit number at that point
    accepted : ndarray of bool (n_hits,)
    reason : tuple of str (n_hits,)      "" when accepted
    """

    input_point_id: Any = ()
    hit: Any = ()
    accepted: Any = ()
    reason: Any = ()

    def __post_init__(self):
        ids = _strings(self, "input_point_id")
        n = len(ids)
        _array(self, "hit", (n,), dtype=int)
        _array(self, "accepted", (n,), dtype=bool)
        _strings(self, "reason", n)


@dataclass(frozen=True, eq=False)
class HitSpectra:
    """The windowed DFTs of every accepted hit, from which FRFs can be re-estimated.

    Attributes
    ----------
    hit_row : ndarray of int (n_used,)          row of each hit in the hit log
    input_index : ndarray of int (n_used,)      its input point (index into ``input_point_id``)
    measured : ndarray of bool (n_used, n_outputs)  the outputs the hit measured
    force : ndarray complex (n_freq, n_used)    DFT of the windowed force [N] (numpy ``rfft``,
                                                the 0 Hz line dropped as in the FRF set)
    response : ndarray complex (n_freq, n_used, n_outputs)  DFT of the windowed responses
                                                [unit of the response]; 0 where not measured

    Notes
    -----
    The sums over the hits h of an input point j, G_ff = sum |F_h|^2,
    G_xx = sum |X_h|^2, G_xf = sum X_h conj(F_h), give the FRF set's ``frf``
    through :func:`modalid.frf.estimate.estimate`; weights on the hits (a
    bootstrap resample) give the FRFs of the resample.
    """

    hit_row: Any
    input_index: Any
    measured: Any
    force: Any
    response: Any

    def __post_init__(self):
        rows = _array(self, "hit_row", (None,), dtype=int)
        n = rows.size
        _array(self, "input_index", (n,), dtype=int)
        meas = _array(self, "measured", (n, None), dtype=bool)
        F = _array(self, "force", (None, n), dtype=complex)
        _array(self, "response", (F.shape[0], n, meas.shape[1]), dtype=complex)

    @property
    def n_used(self) -> int:
        return self.hit_row.size


@dataclass(frozen=True, eq=False)
class FrfSet:
    """Averaged FRFs with coherence and the point table.

    Attributes
    ----------
    frequency_hz : ndarray (n_freq,)
    frf : ndarray complex (n_freq, n_outputs, n_inputs)  in SI units of ``frf_kind``
    coherence : ndarray (n_freq, n_outputs, n_inputs)    in [0, 1]
    output_point_id, input_point_id : tuple of str
    point_id, point_xy_m (n_points, 2), point_region : the point table
    frf_kind : "receptance" | "mobility" | "accelerance"
    estimator : "H1" | "H2" | "Hv" | "imported"
    exponential_window_tau_s : float   time constant of the response window (0: none)
    hits : HitLog
    n_averaged : ndarray of int (n_outputs, n_inputs)
    measured_direction : "x" | "y" | "z" | "none"   axis of the hammer and the sensors (the FRFs are
                         along its + direction); "none" when the records do not say
    spectra : HitSpectra or None  per-hit DFTs (schema v2; None for imported FRFs and v1 files)
    measured : ndarray of bool (n_outputs, n_inputs) or None   which FRFs were measured (None: all); an
               FRF not measured (several runs combined, :mod:`modalid.frf.combine`) is 0 with coherence 0
    """

    frequency_hz: Any
    frf: Any
    coherence: Any
    output_point_id: Any
    input_point_id: Any
    point_id: Any
    point_xy_m: Any
    point_region: Any
    frf_kind: str = "accelerance"
    estimator: str = "H1"
    exponential_window_tau_s: float = 0.0
    hits: HitLog = field(default_factory=HitLog)
    n_averaged: Any = None
    measured_direction: str = "none"
    spectra: HitSpectra | None = None
    measured: Any = None

    def __post_init__(self):
        if self.measured_direction not in DIRECTIONS:
            raise ValidationError(f"must be one of {DIRECTIONS}, got {self.measured_direction!r}",
                                  place="field 'measured_direction'")
        f = _array(self, "frequency_hz", (None,))
        if np.any(np.diff(f) <= 0) or np.any(f < 0):
            raise ValidationError("must be non-negative and increasing", place="field 'frequency_hz'")
        outs = _strings(self, "output_point_id")
        ins = _strings(self, "input_point_id")
        _array(self, "frf", (f.size, len(outs), len(ins)), dtype=complex)
        c = _array(self, "coherence", (f.size, len(outs), len(ins)))
        if np.any(c < -1e-9) or np.any(c > 1 + 1e-9):
            raise ValidationError("must lie in [0, 1]", place="field 'coherence'")
        ids = _strings(self, "point_id")
        _array(self, "point_xy_m", (len(ids), 2))
        reg = _strings(self, "point_region", len(ids))
        bad = [r for r in reg if r not in REGIONS]
        if bad:
            raise ValidationError(f"region {bad[0]!r} is not one of {REGIONS}", place="field 'point_region'")
        unknown = [p for p in outs + ins if p not in ids]
        if unknown:
            raise ValidationError(f"point {unknown[0]!r} is not in the point table", place="field 'point_id'")
        if self.frf_kind not in FRF_KINDS:
            raise ValidationError(f"must be one of {FRF_KINDS}", place="field 'frf_kind'")
        if self.estimator not in ESTIMATORS:
            raise ValidationError(f"must be one of {ESTIMATORS}", place="field 'estimator'")
        tau = float(self.exponential_window_tau_s)
        if not np.isfinite(tau) or tau < 0:
            raise ValidationError("must be >= 0", place="field 'exponential_window_tau_s'")
        object.__setattr__(self, "exponential_window_tau_s", tau)
        if self.n_averaged is None:
            object.__setattr__(self, "n_averaged", np.ones((len(outs), len(ins)), dtype=int))
        _array(self, "n_averaged", (len(outs), len(ins)), dtype=int)
        if self.measured is not None:
            meas = _array(self, "measured", (len(outs), len(ins)), dtype=bool)
            if not (meas.any(axis=0).all() and meas.any(axis=1).all()):
                raise ValidationError("every output and every input needs a measured FRF", place="field 'measured'")
            if meas.all():
                object.__setattr__(self, "measured", None)
        sp = self.spectra
        if sp is not None:
            if not isinstance(sp, HitSpectra):
                raise ValidationError("must be a HitSpectra or None", place="field 'spectra'")
            if sp.force.shape[0] != f.size or sp.measured.shape[1] != len(outs):
                raise ValidationError(f"per-hit spectra have {sp.force.shape[0]} lines x {sp.measured.shape[1]} "
                                      f"output(s), the FRFs {f.size} x {len(outs)}", place="group hits/spectra")
            if sp.n_used and (sp.input_index.min() < 0 or sp.input_index.max() >= len(ins)
                              or sp.hit_row.min() < 0 or sp.hit_row.max() >= len(self.hits.hit)):
                raise ValidationError("per-hit spectra point outside the inputs or the hit log",
                                      place="group hits/spectra")

    @property
    def complete(self) -> bool:
        """Every FRF of the output x input matrix measured."""
        return self.measured is None

    @property
    def measured_mask(self) -> np.ndarray:
        """(n_outputs, n_inputs) bool: which FRFs were measured."""
        if self.measured is None:
            return np.ones(self.frf.shape[1:], dtype=bool)
        return np.asarray(self.measured, dtype=bool)

    @property
    def omega_rad_per_s(self) -> np.ndarray:
        return 2 * np.pi * self.frequency_hz

    def point_xy(self, ids) -> np.ndarray:
        """Coordinates (n, 2) of the given point ids."""
        index = {p: i for i, p in enumerate(self.point_id)}
        return self.point_xy_m[[index[p] for p in ids]]


def _text_ds(g, name, values):
    ds = g.create_dataset(name, data=np.array([str(v) for v in values], dtype=object), dtype=_TEXT)
    ds.attrs["units"] = "none"


def _num_ds(g, name, data, unit):
    ds = g.create_dataset(name, data=np.asarray(data))
    ds.attrs["units"] = unit


def write_frf_set(path, s: FrfSet) -> Path:
    """Write an FRF set atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        with new_file(tmp) as f:
            f.attrs["schema"] = SCHEMA
            f.attrs["schema_version"] = SCHEMA_VERSION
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
                from modalid.io.records import RESPONSE_UNITS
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
    from modalid.hdf5 import open_hdf5, schema_of

    path = Path(path)
    with open_hdf5(path) as f:
        schema = schema_of(f)
        if schema != SCHEMA:
            hint = " (a racket model file, not an FRF set)" if schema == "racket-model" else ""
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
