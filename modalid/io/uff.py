"""Universal File Format (UFF) lab files, read and written through pyuff.

Conventions (docs/formats.rst)
---------------------------------
Time records of a roving-hammer test are datasets 58 (ASCII) or 58b (binary):
function type 1 (time response), abscissa in seconds; the force record has
ordinate specific data type 13 (excitation force), a response record 12
(acceleration), 11 (velocity) or 8 (displacement).  The excitation DOF is the
reference node/direction of every record of a hit; records pair up by
(reference node, load case id) when those identify the hits, else in file order
(see :func:`read_uff_time_records`).  FRFs are function type 4, their
coherence function type 6; the ordinate (numerator) / denominator specific data
types give the FRF kind.  Nodes come from datasets 15 or 2411, units from
dataset 164 (else SI).  Other dataset types are listed as skipped.

Point ids are the node numbers as text.  Directions: a test measures along one
axis, any of x, y, z (directions 1, 2, 3); a negative direction (-1, -2, -3) is
sign-flipped to the positive one, 0 (not given) takes the file's axis; records
along different axes (mixed directions) and rotations (4-6) are refused in one
line.  The axis is kept as the FRF set's ``measured_direction``; a racket model
takes it as its z, the normal to the string plane (docs/identification_selection.rst).

Units: SI value = file value / (L^a F^b) where L, F are dataset 164's length and
force factors ("file units per SI unit") and a, b the dimensions of the
quantity (known from its specific data type, so files that leave the unit
exponents 0 still convert).  An axis label naming a unit the toolkit knows
("g", "mm/s^2", "lbf", "kN", ...) takes precedence over dataset 164.

Reading scans the file in chunks (:mod:`modalid.io.uff_scan`) and parses one
dataset at a time through pyuff, so memory grows with the arrays kept, not with
the file size or with dicts of every record.  Unit labels:
:mod:`modalid.io.uff_units`.
"""
from __future__ import annotations

import contextlib
import io
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from modalid.errors import InputError, ValidationError
from modalid.outputs import atomic_path
from modalid.io.records import FRF_KIND_OF_RESPONSE, RESPONSE_UNITS, Hit
from modalid.io.uff_units import TIME_UNITS, is_blank, is_uncalibrated, label_key, unit_of
from modalid.inputs import input_file
from modalid.io.uff_scan import indexed_uff, parse58_ascii_fallback, read_block, scan_blocks

# ordinate specific data types (UFF 58 record 8 field 1)
SPEC_TYPES = {0: "unknown", 1: "general", 2: "stress", 3: "strain", 5: "temperature", 6: "heat flux",
              8: "displacement", 9: "reaction force", 11: "velocity", 12: "acceleration",
              13: "excitation force", 15: "pressure", 16: "mass", 17: "time", 18: "frequency", 19: "rpm"}
# function types (UFF 58 record 6 field 1)
FUNC_TYPES = {0: "general or unknown", 1: "time response", 2: "auto spectrum", 3: "cross spectrum",
              4: "frequency response function", 5: "transmissibility", 6: "coherence", 7: "auto correlation",
              8: "cross correlation", 9: "power spectral density", 10: "energy spectral density",
              11: "probability density function", 12: "spectrum", 13: "cumulative frequency distribution",
              14: "peaks valley", 15: "stress/cycles", 16: "strain/cycles", 17: "orbit", 18: "mode indicator function",
              19: "force pattern", 20: "partial power", 21: "partial coherence", 22: "eigenvalue",
              23: "eigenvector", 24: "shock response spectrum", 25: "finite impulse response filter",
              26: "multiple coherence", 27: "order function"}
FORCE_TYPE = 13
RESPONSE_TYPES = {12: "acceleration", 11: "velocity", 8: "displacement"}
SPEC_OF_RESPONSE = {v: k for k, v in RESPONSE_TYPES.items()}
# (length exponent, force exponent) of the SI unit of each quantity
DIMENSION = {8: (1, 0), 11: (1, 0), 12: (1, 0), 13: (0, 1), 9: (0, 1)}
USED_TYPES = (15, 58, 164, 2411)


def _import_pyuff():
    import pyuff  # heavy-ish import kept local
    return pyuff


# =========================================================================== writing


def _node(point_id) -> int:
    try:
        n = int(str(point_id))
    except ValueError:
        raise ValidationError(f"point id {point_id!r} is not an integer; UFF nodes are numbers",
                              place="field 'point_id'") from None
    if n <= 0:
        raise ValidationError(f"point id {point_id!r}: UFF node numbers must be positive", place="field 'point_id'")
    return n


def _units_set():
    return {"type": 164, "units_code": 1, "units_description": "SI units", "temp_mode": 1,
            "length": 1.0, "force": 1.0, "temp": 1.0, "temp_offset": 273.15}


def _nodes_set(point_id, point_xy_m):
    xy = np.asarray(point_xy_m, float)
    return {"type": 15, "node_nums": np.array([_node(p) for p in point_id], dtype=int),
            "def_cs": np.zeros(len(point_id), int), "disp_cs": np.zeros(len(point_id), int),
            "color": np.ones(len(point_id), int),
            "x": xy[:, 0], "y": xy[:, 1], "z": np.zeros(len(point_id))}


def _record58(*, data, x_min, dx, func_type, spec, rsp_node, ref_node, load_case_id, binary, id1,
              denom_spec=0, x_spec=17, x_label="Time", x_unit="s", y_label="", y_unit="", kind_exps=(0, 0),
              denom_exps=(0, 0)):
    n = len(data)
    return {"type": 58, "binary": int(bool(binary)), "id1": id1[:80], "id2": "modalid", "id3": "NONE",
            "id4": "NONE", "id5": "NONE", "func_type": func_type, "func_id": 0, "ver_num": 0,
            "load_case_id": int(load_case_id), "rsp_ent_name": "racket", "rsp_node": int(rsp_node), "rsp_dir": 3,
            "ref_ent_name": "racket", "ref_node": int(ref_node), "ref_dir": 3,
            "abscissa_spacing": 1, "abscissa_min": float(x_min), "abscissa_inc": float(dx),
            "x": float(x_min) + np.arange(n) * float(dx), "data": np.asarray(data),
            "abscissa_spec_data_type": x_spec, "abscissa_axis_lab": x_label, "abscissa_axis_units_lab": x_unit,
            "ordinate_spec_data_type": spec, "ordinate_len_unit_exp": kind_exps[0],
            "ordinate_force_unit_exp": kind_exps[1], "ordinate_axis_lab": y_label,
            "ordinate_axis_units_lab": y_unit, "orddenom_spec_data_type": denom_spec,
            "orddenom_len_unit_exp": denom_exps[0], "orddenom_force_unit_exp": denom_exps[1],
            "orddenom_axis_lab": "Force" if denom_spec else "NONE", "orddenom_axis_units_lab": "N" if denom_spec else "NONE",
            "z_axis_spec_data_type": 0, "z_axis_value": 0.0}


def _write_sets(path, sets: Iterable[dict], total: int | None = None):
    """Write datasets one by one (pyuff 'add' mode) into a temporary file, then rename."""
    pyuff = _import_pyuff()
    from tqdm import tqdm
    path = Path(path)
    with atomic_path(path) as tmp:
        os.truncate(tmp, 0)   # pyuff appends; start from an empty file (an unnamed one cannot be unlinked)
        uff = pyuff.UFF(str(tmp))
        # pyuff re-scans the whole file after every dataset written (O(n^2) for a
        # campaign); the scan is not needed while writing
        uff.refresh = lambda: True
        for ds in tqdm(sets, total=total, desc=f"writing {path.name}", unit="record", disable=None, leave=False):
            # pyuff's 58b writer leaves a reopened handle to the garbage collector
            with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
                warnings.simplefilter("ignore", ResourceWarning)
                uff._write_set(ds, "add")
    return path


def write_uff_time_records(path, hits: Sequence[Hit], *, binary: bool = True, point_id=None, point_xy_m=None):
    """Write hammer-test time records as UFF 58b (binary) or 58 (ASCII).

    Parameters
    ----------
    path : str or Path              the UFF file (written atomically)
    hits : sequence of Hit          in test order
    binary : bool                   58b (True, 8-byte floats) or ASCII 58
    point_id, point_xy_m : optional the point table, written as dataset 15
                                    (x, y in m, z = 0)

    Notes
    -----
    Dataset 164 (SI units) first, then 15 (nodes) when given, then per hit a force
    record (function type 1, ordinate type 13, force exponent 1) and one response
    record per sensor (type 12/11/8, length exponent 1); reference node/direction =
    the hit point, +z (3); response node = the sensor (the force record's
    response node is the hit point); load case id = the hit's running number in
    the file (1, 2, ...), so a reader can pair records without relying on order.
    """
    hits = list(hits)
    for h in hits:
        _node(h.input_point_id)
        for p in h.output_point_id:
            _node(p)

    def sets():
        yield _units_set()
        if point_id is not None:
            yield _nodes_set(point_id, point_xy_m)
        for n, h in enumerate(hits, start=1):
            ref = _node(h.input_point_id)
            common = dict(x_min=h.start_time_s, dx=1.0 / h.sample_rate_hz, func_type=1, ref_node=ref,
                          load_case_id=n, binary=binary)
            yield _record58(data=h.force_n, spec=FORCE_TYPE, rsp_node=ref, kind_exps=(0, 1), y_label="Force",
                            y_unit="N", id1=f"hit {h.hit} at point {h.input_point_id}: force", **common)
            kind = h.response_kind
            for k, p in enumerate(h.output_point_id):
                yield _record58(data=h.response[:, k], spec=SPEC_OF_RESPONSE[kind], rsp_node=_node(p),
                                kind_exps=(1, 0), y_label=kind.capitalize(), y_unit=RESPONSE_UNITS[kind],
                                id1=f"hit {h.hit} at point {h.input_point_id}: {kind} at point {p}", **common)

    total = 1 + (point_id is not None) + sum(1 + len(h.output_point_id) for h in hits)
    return _write_sets(path, sets(), total)


def write_uff_frf_set(path, frf_set, *, binary: bool = False):
    """Write the FRFs of an FRF set as UFF 58 function type 4 (plus 164 and 15).

    Parameters
    ----------
    path : str or Path
    frf_set : modalid.data.FrfSet   its frequencies must be evenly spaced
    binary : bool                        58b or ASCII 58

    Notes
    -----
    Ordinate type 12/11/8 for accelerance/mobility/receptance, denominator type
    13 (force); reference = input point, response = output point, +z.  Each FRF
    is followed by its coherence (function type 6).
    """
    f = np.asarray(frf_set.frequency_hz)
    df = np.diff(f)
    if f.size < 2 or not np.allclose(df, df[0], rtol=1e-9, atol=0):
        raise ValidationError("UFF 58 FRFs are written on an evenly spaced frequency axis",
                              place="field 'frequency_hz'")
    response = {v: k for k, v in FRF_KIND_OF_RESPONSE.items()}[frf_set.frf_kind]
    spec = SPEC_OF_RESPONSE[response]

    def sets():
        yield _units_set()
        yield _nodes_set(frf_set.point_id, frf_set.point_xy_m)
        for j, pin in enumerate(frf_set.input_point_id):
            for i, pout in enumerate(frf_set.output_point_id):
                yield _record58(data=np.asarray(frf_set.frf[:, i, j], complex), x_min=f[0], dx=df[0], func_type=4,
                                spec=spec, rsp_node=_node(pout), ref_node=_node(pin), load_case_id=0, binary=binary,
                                id1=f"{frf_set.frf_kind} {pout}/{pin} ({frf_set.estimator})", denom_spec=FORCE_TYPE,
                                x_spec=18, x_label="Frequency", x_unit="Hz", kind_exps=(1, 0), denom_exps=(0, 1),
                                y_label=response.capitalize(), y_unit=RESPONSE_UNITS[response])
                yield _record58(data=np.asarray(frf_set.coherence[:, i, j], float), x_min=f[0], dx=df[0],
                                func_type=6, spec=0, rsp_node=_node(pout), ref_node=_node(pin), load_case_id=0,
                                binary=binary, id1=f"coherence {pout}/{pin}", x_spec=18, x_label="Frequency",
                                x_unit="Hz", y_label="Coherence", y_unit="NONE")

    return _write_sets(path, sets(), 2 + 2 * frf_set.frf.shape[1] * frf_set.frf.shape[2])


# =========================================================================== reading


class HoldsFrfs(InputError):
    """A UFF file read for time records holds FRFs (function type 4) instead: read it as an FRF set."""


@dataclass(frozen=True)
class Units:
    """Dataset 164 factors: file units per SI unit (1.0 = SI)."""

    length: float = 1.0
    force: float = 1.0
    description: str = "SI (no dataset 164)"

    def to_si(self, dims) -> float:
        """Factor that multiplies a file value of dimensions (length exp, force exp) into SI."""
        a, b = dims
        return 1.0 / (self.length ** a * self.force ** b)


@dataclass
class UffIndex:
    """The datasets of a UFF file, located but not parsed (see :mod:`modalid.io.uff_scan`)."""

    path: Path
    types: np.ndarray
    uff: object = field(repr=False, default=None)
    blocks: object = field(repr=False, default=None)

    def counts(self) -> dict[int, int]:
        t, n = np.unique(self.types, return_counts=True)
        return {int(a): int(b) for a, b in zip(t, n)}

    def skipped(self) -> dict[int, int]:
        return {t: n for t, n in self.counts().items() if t not in USED_TYPES}

    def place(self, i) -> str:
        return f"dataset {i + 1} (type {int(self.types[i])})"


def _decode_label(s) -> str:
    return str(s or "").strip()


def open_uff(path) -> UffIndex:
    """Locate the datasets of a UFF file; refuse what is not one, in one line.

    The file is scanned in chunks (memory does not grow with its size); the
    datasets are parsed later, one at a time, by pyuff (:func:`iter_datasets`).

    Raises
    ------
    InputError
        empty file, no UFF dataset markers (binary garbage, another format), a
        dataset that never ends (truncated file), text outside any dataset.
    """
    path = input_file(path, "UFF file")
    size = path.stat().st_size
    if size == 0:
        raise InputError("empty file", file=path)
    _import_pyuff()
    blocks = scan_blocks(path)
    if blocks.unpaired is not None:
        k = blocks.types.size + 1
        raise InputError(f"truncated: dataset {k} opens with '    -1' but never ends with one "
                         f"({size - blocks.unpaired} bytes after its start)", file=path,
                         place=f"byte {blocks.unpaired}")
    if blocks.types.size == 0:
        raise InputError("no UFF dataset found (a universal file has blocks delimited by '    -1' lines); "
                         "empty, binary garbage or another format", file=path)
    if blocks.stray is not None:
        off, n = blocks.stray
        raise InputError(f"truncated or corrupted: {n} bytes of text outside any dataset (a dataset without "
                         f"its '    -1' delimiters?)", file=path, place=f"byte {off}")
    bad = np.nonzero(blocks.types < 0)[0]
    if bad.size:
        raise InputError("dataset type is not a number (line 2 of the dataset)", file=path,
                         place=f"dataset {bad[0] + 1} (byte {int(blocks.starts[bad[0]])})")
    return UffIndex(path=path, types=blocks.types, uff=indexed_uff(path, blocks), blocks=blocks)


def _read(index: UffIndex, i: int, header_only=False) -> dict:
    def parse(header):
        with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            return index.uff.read_sets(int(i), header_only=header)
    try:
        d = parse(header_only)
        failure = None
    except Exception as exc:
        d, failure = None, exc
    if int(index.types[i]) == 58 and not header_only and (failure is not None or _count_mismatch(d)):
        # exporters that do not keep pyuff's fixed columns: split the numbers on blanks
        try:
            head = parse(True)
        except Exception:
            head = None
        if head is not None and not head.get("binary"):
            try:
                d, failure = parse58_ascii_fallback(read_block(index.path, index.blocks, i), head), None
            except ValueError as exc:       # keep pyuff's reading when it had one (callers check counts)
                failure = failure and exc
    if failure is not None:
        raise InputError(f"cannot be parsed ({failure}); truncated or malformed?", file=index.path,
                         place=index.place(i)) from None
    if not isinstance(d, dict):
        raise InputError("cannot be parsed", file=index.path, place=index.place(i))
    return d


def _count_mismatch(d) -> bool:
    if not isinstance(d, dict) or d.get("data") is None:
        return False
    n = int(d.get("num_pts", 0) or 0)
    return n > 0 and np.asarray(d["data"]).size != n


def iter_datasets(index: UffIndex, types: Sequence[int], header_only=False, progress=True):
    """Yield ``(i, dataset dict)`` for the datasets of the given types, one at a time.

    A progress bar (stderr, hidden when not a terminal) is shown for files of more
    than 50 datasets.  Only one dict lives at a time: callers keep the arrays.
    """
    from tqdm import tqdm
    wanted = set(int(t) for t in types)
    which = [i for i, t in enumerate(index.types) if int(t) in wanted]
    bar = tqdm(which, desc=f"reading {index.path.name}", unit="dataset", disable=None if progress and
               len(which) > 50 else True, leave=False)
    for i in bar:
        yield i, _read(index, i, header_only=header_only)


def read_units(index: UffIndex) -> Units:
    """Units of the file from its first dataset 164 (SI when there is none)."""
    for i, d in iter_datasets(index, (164,), progress=False):
        try:
            length, force = float(d["length"]), float(d["force"])
        except (KeyError, TypeError, ValueError):
            raise InputError("unit factors cannot be read", file=index.path, place=index.place(i)) from None
        if not (np.isfinite(length) and np.isfinite(force) and length > 0 and force > 0):
            raise InputError(f"unit factors must be positive, got length {length}, force {force}",
                             file=index.path, place=index.place(i))
        return Units(length, force, f"{_decode_label(d.get('units_description')) or 'code'} "
                                    f"(code {d.get('units_code')}, length x{length:g}, force x{force:g})")
    return Units()


def read_nodes(index: UffIndex, units: Units | None = None) -> dict[int, np.ndarray]:
    """Node number -> (x, y, z) [m] from datasets 15 and 2411 (file axes; x, y taken as the racket's)."""
    units = units or read_units(index)
    nodes: dict[int, np.ndarray] = {}
    for i, d in iter_datasets(index, (15, 2411), progress=False):
        try:
            nums = np.asarray(d["node_nums"], float)
            xyz = np.c_[np.asarray(d["x"], float), np.asarray(d["y"], float), np.asarray(d["z"], float)]
        except (KeyError, TypeError, ValueError):
            raise InputError("node table cannot be read", file=index.path, place=index.place(i)) from None
        if nums.size != xyz.shape[0] or np.any(nums != np.round(nums)):
            raise InputError("node table is incomplete (its numbers do not come in whole node records)",
                             file=index.path, place=index.place(i))
        if not np.all(np.isfinite(xyz)):
            raise InputError("node coordinates hold NaN or infinite values", file=index.path, place=index.place(i))
        for n, c in zip(nums.astype(int), xyz * units.to_si((1, 0))):
            nodes[int(n)] = c
    return nodes


# --------------------------------------------------------------------------- labels, directions

DIRECTION_NAMES = {1: "+x", 2: "+y", 3: "+z", 4: "+x rotation", 5: "+y rotation", 6: "+z rotation",
                   -1: "-x", -2: "-y", -3: "-z", -4: "-x rotation", -5: "-y rotation", -6: "-z rotation"}


class Axis:
    """The one measurement axis of a file's records; :meth:`sign` checks a record's direction against it.

    ``name`` is "x", "y" or "z" once a record gave a direction, "none" while none did.
    """

    def __init__(self, index: UffIndex):
        self.index = index
        self.axis = None
        self.first = None

    @property
    def name(self) -> str:
        return self.axis or "none"

    def sign(self, d, key: str, what: str, i: int) -> float:
        """+1 for +x/+y/+z or 0 (not given), -1 for -x/-y/-z; refuse rotations and a second axis."""
        v = int(d.get(key, 0) or 0)
        if v == 0:
            return 1.0
        if v not in (1, 2, 3, -1, -2, -3):
            raise InputError(f"{what} direction {v} ({DIRECTION_NAMES.get(v, 'unknown code')}): the toolkit fits "
                             "translations along one axis (directions 1, 2, 3, their negatives, or 0 when not "
                             "given), not rotations", file=self.index.path, place=self.index.place(i))
        ax = "xyz"[abs(v) - 1]
        if self.axis is None:
            self.axis, self.first = ax, self.index.place(i)
        elif ax != self.axis:
            raise InputError(f"{what} direction {v} ({DIRECTION_NAMES[v]}) is not along {self.axis}, the axis of "
                             f"the first record ({self.first}): mixed directions cannot be fitted as one set "
                             f"(one axis a file; export each direction on its own)",
                             file=self.index.path, place=self.index.place(i))
        return -1.0 if v < 0 else 1.0


def _record_quantity(d):
    """'force' | response kind | None, the factor to SI from the unit label (None: use 164), spec, label."""
    spec = int(d.get("ordinate_spec_data_type", 0) or 0)
    label = _decode_label(d.get("ordinate_axis_units_lab"))
    q_lab, f_lab = unit_of(label)
    if spec == FORCE_TYPE:
        q = "force"
    elif spec in RESPONSE_TYPES:
        q = RESPONSE_TYPES[spec]
    elif spec in (0, 1) and q_lab is not None:
        q = q_lab
    else:
        return None, None, spec, label
    if q_lab is not None and q_lab == q:
        return q, f_lab, spec, label
    if q_lab is not None or not (is_blank(label) or _names_quantity(label, q)):
        return q, "mismatch", spec, label
    return q, None, spec, label


def _names_quantity(label, q) -> bool:
    """A label that names the quantity rather than its unit ('Acceleration', 'Force')."""
    return str(label).strip().lower() in (q, q[:3], q[:5])


def _unit_problem(q, spec, label) -> str:
    if is_uncalibrated(label):
        return (f"unit label '{label}': the record is not calibrated to a physical unit "
                f"(export it in engineering units)")
    q_lab, _ = unit_of(label)
    if q_lab is not None:
        return f"ordinate type {spec} ({SPEC_TYPES.get(spec, 'unknown')}) but its unit label '{label}' is a {q_lab} unit"
    return (f"unit label '{label}' of a {q} record is not a unit the toolkit knows (N, lbf, m/s^2, g, mm/s, m, mm, "
            f"in, ...); re-export in SI or with dataset 164 and the label 'NONE'")


def _sample_rate(dx: float) -> float:
    """1/dx, rounded to the integer when the header's 6 digits hide it (1.52588e-05 -> 65536 Hz).

    A 6-significant-digit dx is known to 5e-6 relative; a rate further than that
    from an integer (10000.5 Hz) is kept as it is.
    """
    fs = 1.0 / dx
    r = round(fs)
    return float(r) if r > 0 and abs(fs - r) <= 5e-6 * fs else fs


def _abscissa_factor(d, table, what, index, i) -> float:
    label = _decode_label(d.get("abscissa_axis_units_lab"))
    s = label_key(label)
    if s in table:
        return table[s]
    if is_blank(label) or s in ("time", "frequency", "freq"):
        return 1.0
    raise InputError(f"abscissa unit '{label}' is not a {what} unit the toolkit knows ({', '.join(table)})",
                     file=index.path, place=index.place(i))


@dataclass
class TimeRecords:
    """What a UFF / CSV file of time records gave: hits, skipped records, units."""

    hits: list
    skipped: list = field(default_factory=list)     # one line of text per skipped record
    units: str = "SI"
    nodes: dict = field(default_factory=dict)       # node -> (x, y, z) [m] from datasets 15 / 2411


@dataclass
class _Rec:
    """One usable time record (values in SI, along the + direction of the file's axis)."""

    i: int
    place: str
    q: str
    node: int
    ref_node: int
    lc: int
    values: np.ndarray
    fs: float
    x0: float
    dx: float


def _time_record(index, i, d, units, axis: Axis):
    """A :class:`_Rec` of a dataset 58 time record, or a skip reason (str)."""
    place = index.place(i)
    q, factor, spec, label = _record_quantity(d)
    if q is None:
        return (f"{place}: ordinate type {spec} ({SPEC_TYPES.get(spec, 'unknown')}, '{label}') is neither force "
                f"nor motion: skipped")
    if factor == "mismatch":
        raise InputError(_unit_problem(q, spec, label), file=index.path, place=place)
    what = "force" if q == "force" else "response"
    sign = axis.sign(d, "rsp_dir", what, i)
    if q == "force" and int(d.get("rsp_dir", 0) or 0) == 0:
        sign = axis.sign(d, "ref_dir", "force (reference)", i)
    else:
        axis.sign(d, "ref_dir", "reference (excitation)", i)
    tf = _abscissa_factor(d, TIME_UNITS, "time", index, i)
    if int(d.get("abscissa_spacing", 1)) != 1:
        # uneven-abscissa layout: the times are stored, in E13.5 (6 digits), so compare with a straight line
        x = np.asarray(d["x"], float)
        dx = (x[-1] - x[0]) / (x.size - 1) if x.size > 1 else 0.0
        line = x[0] + np.arange(x.size) * dx
        if x.size < 2 or not np.all(np.abs(x - line) <= 1e-5 * np.max(np.abs(x)) + 1e-3 * abs(dx)):
            raise InputError("time record is unevenly sampled; hammer records must be evenly sampled",
                             file=index.path, place=place)
        x0 = float(x[0])
    else:
        x0, dx = float(d.get("abscissa_min", 0.0)), float(d.get("abscissa_inc", 0.0))
    x0, dx = x0 * tf, dx * tf
    if not (np.isfinite(dx) and dx > 0):
        raise InputError(f"abscissa increment {dx!r} s is not a positive time step", file=index.path, place=place)
    data = np.asarray(d["data"])
    n_pts = int(d.get("num_pts", data.size) or data.size)
    if data.size != n_pts:
        raise InputError(f"holds {data.size} values, its header says {n_pts} (truncated?)",
                         file=index.path, place=place)
    if np.iscomplexobj(data):
        raise InputError("time record holds complex values", file=index.path, place=place)
    if not np.all(np.isfinite(data)):
        raise InputError("record holds NaN or infinite values", file=index.path, place=place)
    if factor is None:
        factor = units.to_si(DIMENSION.get(spec, (0, 1) if q == "force" else (1, 0)))
    node = int(d.get("rsp_node", 0) or 0)
    ref_node = int(d.get("ref_node", 0) or 0)
    if q == "force" and ref_node <= 0:
        ref_node = node
    return _Rec(i, place, q, node, ref_node, int(d.get("load_case_id", 0) or 0),
                data.astype(float) * factor * sign, _sample_rate(dx), x0, dx)


def _pair_by_load_case(index, recs):
    """Groups of (force, responses) by (reference node, load case id); None when the ids do not identify hits.

    The ids identify the hits when every record has one (non-zero) and no two force
    records share a key; then a response whose key has no force record is refused.
    """
    forces = [r for r in recs if r.q == "force"]
    resp = [r for r in recs if r.q != "force"]
    if not forces or any(r.lc == 0 for r in recs):
        return None
    by_node = all(r.ref_node > 0 for r in resp)
    key = (lambda r: (r.ref_node, r.lc)) if by_node else (lambda r: r.lc)
    groups = {}
    for f in forces:
        if key(f) in groups:
            return None
        groups[key(f)] = (f, [])
    for r in resp:
        if key(r) not in groups:
            raise InputError(f"{r.q} record of load case {r.lc} (reference node {r.ref_node}) has no force record "
                             "of that load case and node (missing force channel? an excitation-force record, "
                             "ordinate type 13, is needed per hit)", file=index.path, place=r.place)
        groups[key(r)][1].append(r)
    return sorted(groups.values(), key=lambda g: g[0].i)


def _pair_in_file_order(index, recs):
    """Groups in file order: a force record opens each hit, or (when the file starts with a response) closes it."""
    forces = [r for r in recs if r.q == "force"]
    if not forces:
        r = recs[0]
        raise InputError(f"{r.q} record without a force record for its hit (missing force channel: an "
                         "excitation-force record, ordinate type 13, is needed per hit)", file=index.path,
                         place=r.place)
    groups = []
    if recs[0].q == "force":
        for r in recs:
            if r.q == "force":
                groups.append((r, []))
            else:
                groups[-1][1].append(r)
    else:
        pending = []
        for r in recs:
            if r.q == "force":
                groups.append((r, pending))
                pending = []
            else:
                pending.append(r)
        if pending:
            raise InputError(f"{pending[0].q} record after the last force record (the file starts with a response, "
                             "so each hit's force record is taken to follow its responses)", file=index.path,
                             place=pending[0].place)
    for f, rs in groups:
        for r in rs:
            if r.ref_node > 0 and f.ref_node > 0 and r.ref_node != f.ref_node:
                raise InputError(f"its reference node {r.ref_node} is not the node {f.ref_node} hit in its force "
                                 f"record ({f.place}); records pair up in file order when the load case ids do "
                                 "not identify the hits", file=index.path, place=r.place)
    return groups


def read_uff_time_records(path, progress=True) -> TimeRecords:
    """Read the hammer-test time records of a UFF file into hits.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    TimeRecords
        ``hits`` in file order (hit number = order of the hit at its point).

    Raises
    ------
    InputError
        no time records; no force record; a response without a force record; a record
        whose length, sampling or start differs from the others; an unevenly sampled
        record; mixed directions or a rotation; a unit label that contradicts the ordinate
        type; a function type that is not a time response (a PSD is not an FRF).

    Notes
    -----
    Records pair up by (reference node, load case id) when every record has a
    non-zero load case id and each force record's id is unique (by load case id
    alone when the responses do not give a reference node).  Otherwise they pair
    in file order: a force record opens a hit and the responses after it belong to
    it, or, when the file starts with a response, the responses before a force
    record belong to it.  Directions 1, 2, 3 (+x, +y, +z) or 0 (not given) are
    taken as they are, -1, -2, -3 are sign-flipped; records along two axes, and
    rotations, are refused.  The axis is the hits' ``measured_direction``.
    """
    index = open_uff(path)
    units = read_units(index)
    counts = index.counts()
    if 58 not in counts:
        raise InputError(_no_58_message(index), file=index.path)
    skipped = [f"dataset type {t}: {n} skipped (not used by 'modalid frf')" for t, n in index.skipped().items()
               if t not in (15, 164, 2411)]
    recs: list[_Rec] = []
    func_seen: dict = {}
    axis = Axis(index)
    for i, d in iter_datasets(index, (58,), progress=progress):
        ft = int(d.get("func_type", 0) or 0)
        func_seen[ft] = func_seen.get(ft, 0) + 1
        if ft != 1:
            continue
        r = _time_record(index, i, d, units, axis)
        if isinstance(r, str):
            skipped.append(r)
        else:
            recs.append(r)
    other = {t: n for t, n in func_seen.items() if t != 1}
    if not recs:
        kinds = ", ".join(f"{n} x function type {t} ({FUNC_TYPES.get(t, 'unknown')})" for t, n in func_seen.items())
        hint = " (a PSD is not an FRF)" if 9 in func_seen else ""
        if 4 in func_seen:
            raise HoldsFrfs(f"holds FRFs, not time records ({kinds})", file=index.path)
        if 1 in func_seen:
            raise InputError("no force or motion time record (ordinate types 13, 12, 11, 8): "
                             + "; ".join(skipped[-3:]), file=index.path)
        raise InputError(f"no time records (function type 1): it holds {kinds}{hint}", file=index.path)
    skipped += [f"{n} dataset(s) 58 of function type {t} ({FUNC_TYPES.get(t, 'unknown')}) skipped: only time "
                "responses are used" for t, n in other.items()]
    groups = _pair_by_load_case(index, recs) or _pair_in_file_order(index, recs)
    _check_sampling(index, groups)
    hits = []
    per_point: dict = {}
    kind0 = None
    for f, rs in groups:
        if not rs:
            raise InputError("force record without any response record (records pair up in file order unless "
                             "each hit has its own load case id)", file=index.path, place=f.place)
        kinds = {r.q for r in rs}
        if len(kinds) > 1:
            raise InputError(f"responses of one hit mix {sorted(kinds)}", file=index.path, place=rs[0].place)
        kind0 = kind0 or rs[0].q
        if rs[0].q != kind0:
            raise InputError(f"{rs[0].q} record among {kind0} records; one response kind a file",
                             file=index.path, place=rs[0].place)
        outs = [str(r.node) for r in rs]
        if len(set(outs)) != len(outs):
            raise InputError(f"two response records of point(s) {sorted({o for o in outs if outs.count(o) > 1})} "
                             f"in the hit of force record {f.place}", file=index.path, place=rs[0].place)
        pin = str(f.ref_node)
        per_point[pin] = per_point.get(pin, 0) + 1
        resp = np.stack([r.values for r in rs], axis=1)
        for r in rs:
            r.values = None         # the hit holds the data now: memory stays at one copy
        hits.append(Hit(input_point_id=pin, hit=per_point[pin], sample_rate_hz=f.fs, force_n=f.values,
                        response=resp, output_point_id=outs, response_kind=rs[0].q, start_time_s=f.x0,
                        source=f"datasets {f.i + 1}, " + ", ".join(str(r.i + 1) for r in rs),
                        measured_direction=axis.name))
    return TimeRecords(hits=hits, skipped=skipped, units=units.description, nodes=read_nodes(index, units))


def _check_sampling(index, groups):
    """Every record has the most common length and sample rate; records of a hit start together."""
    from collections import Counter
    recs = [r for f, rs in groups for r in [f, *rs]]
    common = Counter((r.values.size, r.fs) for r in recs).most_common(1)[0][0]
    for f, rs in groups:
        for r in [f, *rs]:
            if r.values.size != common[0] or abs(r.fs - common[1]) > 1e-6 * common[1]:
                raise InputError(f"{r.q} record has {r.values.size} samples at {r.fs:g} Hz, the other records "
                                 f"{common[0]} at {common[1]:g} Hz; one FRF set needs one record length and "
                                 "sample rate", file=index.path, place=r.place)
            if abs(r.x0 - f.x0) > 0.5 * f.dx:
                raise InputError(f"starts at {r.x0:g} s, its force record ({f.place}) at {f.x0:g} s; the records "
                                 "of one hit must be sampled together", file=index.path, place=r.place)


def _no_58_message(index: UffIndex) -> str:
    names = {15: "nodes", 18: "coordinate systems", 55: "modal results (shapes)", 82: "trace lines",
             151: "header", 164: "units", 2411: "nodes", 2412: "elements", 2414: "analysis data",
             2420: "coordinate systems"}
    what = ", ".join(f"{t} ({names.get(t, 'unsupported')}) x{n}" for t, n in index.counts().items())
    return f"no dataset 58 (no time records or FRFs); it holds datasets {what}"
