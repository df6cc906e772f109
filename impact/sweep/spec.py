"""The sweep spec (TOML): racket, method, points, conditions swept, design variants.

::

    racket = "is10.h5"             # a racket model file, relative to the spec's folder
    method = "approximate"         # approximate | timedomain
    points = "centerline"          # "centerline" (41 points), "centerline:N", a grid step [m]
                                   # (points = 0.005) or a points CSV (columns x_m, y_m)
    chunk_rows = 1024              # optional: rows a chunk (a task and a resumable file); default:
                                   # the points of one case, within 1024..16384

    [conditions]                   # lists; every combination is swept (last fastest)
    ball_speed_m_per_s = [10.0, 20.0]
    racket_speed_m_per_s = [15.0, 20.0, 25.0]   # or the swing model: torque_n_m = [...]
    grip = ["free"]                # optional: free | hand (hand_mass_kg = [...])

    [[variant]]                    # design variants; none: the racket as it is ("base")
    name = "stock"
    [[variant]]
    name = "tape 12"
    add_mass = [[0.003, 0.69, 0.0]]            # [kg, x_m, y_m] each
    [[variant]]
    name = "restrung 50 lb"
    string_tension_n = 222.4

Condition names are those of ``impact predict``'s options: ``ball_speed_m_per_s``,
``racket_speed_m_per_s``, the swing model's ``torque_n_m``, ``arm_inertia_kg_m2``,
``shoulder_to_grip_m``, ``grip_axis_m``, and ``grip``, ``hand_mass_kg``.  An unset
condition takes ``impact predict``'s default (the seed's figure conditions).  Every refusal
names the spec file and the TOML field.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from impact.conditions import METHODS, Conditions, Swing
from modalid.errors import InputError
from modalid.io.tomlfile import load_toml

TOP_FIELDS = ("racket", "method", "points", "chunk_rows", "conditions", "variant")
SWING_FIELDS = ("torque_n_m", "arm_inertia_kg_m2", "shoulder_to_grip_m", "grip_axis_m")
CONDITION_FIELDS = ("ball_speed_m_per_s", "racket_speed_m_per_s") + SWING_FIELDS + ("grip", "hand_mass_kg")
VARIANT_FIELDS = ("name", "add_mass", "string_tension_n")
CHUNK_ROWS_RANGE = (1024, 16384)      # default chunk: one case's points, within this range
MAX_CHUNK_ROWS = 10_000_000


@dataclass(frozen=True)
class Variant:
    """A design variant: a name and its edits (see :func:`impact.whatif.apply_edits`)."""

    name: str
    add_mass: tuple = ()                 # ((kg, x_m, y_m), ...)
    string_tension_n: float | None = None

    def as_dict(self) -> dict:
        return {"name": self.name, "add_mass": [list(m) for m in self.add_mass],
                "string_tension_n": self.string_tension_n}


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep spec.

    Attributes
    ----------
    file : Path                  the spec file
    racket : Path                the racket model file (resolved)
    method : str                 "approximate" or "timedomain"
    points : str or float        "centerline", "centerline:N", a grid step [m] or a CSV path (resolved)
    conditions : dict name -> tuple   the swept lists, in the spec's order
    variants : tuple of Variant
    chunk_rows : int or None     None: :func:`default_chunk_rows` of the points
    """

    file: Path
    racket: Path
    method: str
    points: object
    conditions: dict
    variants: tuple
    chunk_rows: int | None = None

    @property
    def condition_names(self) -> tuple:
        return tuple(self.conditions)

    def condition_rows(self) -> list[dict]:
        """Every combination of the swept conditions (the last list varies fastest)."""
        names = self.condition_names
        return [dict(zip(names, combo)) for combo in itertools.product(*(self.conditions[n] for n in names))]

    def as_dict(self) -> dict:
        """A JSON-able form (for the results' metadata and the resume fingerprint)."""
        return {"racket": str(self.racket), "method": self.method,
                "points": self.points if not isinstance(self.points, Path) else str(self.points),
                "conditions": {k: list(v) for k, v in self.conditions.items()},
                "variants": [v.as_dict() for v in self.variants], "chunk_rows": self.chunk_rows}


def conditions_of(row: dict, method: str) -> Conditions:
    """The :class:`Conditions` of one combination of swept conditions."""
    swing = Swing(**{k: row[k] for k in SWING_FIELDS if k in row})
    kw = {k: row[k] for k in ("racket_speed_m_per_s", "grip", "hand_mass_kg") if k in row}
    if "ball_speed_m_per_s" in row:
        kw["ball_speed_m_per_s"] = row["ball_speed_m_per_s"]
    return Conditions(swing=swing, method=method, **kw)


def _number(v, file, place):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise InputError(f"must be a finite number, got {v!r}", file=file, place=place)
    return float(v)


def _points(value, file, folder):
    place = "field 'points'"
    if isinstance(value, bool):
        raise InputError(f"must be \"centerline\", a grid step in metres or a points CSV, got {value!r}",
                         file=file, place=place)
    if isinstance(value, (int, float)):
        step = float(value)
        if not (math.isfinite(step) and 0 < step <= 0.1):
            raise InputError(f"a grid step must be in (0, 0.1] m, got {value!r} (millimetres given as metres?)",
                             file=file, place=place)
        return step
    if not isinstance(value, str):
        raise InputError(f"must be \"centerline\", a grid step in metres or a points CSV, got {value!r}",
                         file=file, place=place)
    if value == "centerline" or value == "centreline":
        return "centerline"
    if value.startswith(("centerline:", "centreline:")):
        try:
            n = int(value.split(":", 1)[1])
        except ValueError:
            n = 0
        if n < 2:
            raise InputError(f"\"centerline:N\" needs an integer N >= 2, got {value!r}", file=file, place=place)
        return f"centerline:{n}"
    path = (folder / value).resolve()
    if not path.is_file():
        raise InputError(f"no such points file {value!r} (relative to the spec's folder); or give "
                         f"\"centerline\" or a grid step in metres", file=file, place=place)
    return path


def _conditions(table, file, method):
    if table is None:
        return {}
    if not isinstance(table, dict):
        raise InputError("must be a table of lists ([conditions])", file=file, place="field 'conditions'")
    out = {}
    for k, v in table.items():
        place = f"field 'conditions.{k}'"
        if k not in CONDITION_FIELDS:
            raise InputError(f"unknown condition; known: {', '.join(CONDITION_FIELDS)}", file=file, place=place)
        values = v if isinstance(v, list) else [v]
        if not values:
            raise InputError("is an empty list", file=file, place=place)
        clean = []
        for i, x in enumerate(values):
            if k == "grip":
                if x not in ("free", "hand"):
                    raise InputError(f"must be \"free\" or \"hand\", got {x!r}", file=file, place=f"{place}[{i}]")
                clean.append(x)
            else:
                clean.append(_number(x, file, f"{place}[{i}]"))
        if len(set(clean)) != len(clean):
            raise InputError("lists a value twice", file=file, place=place)
        out[k] = tuple(clean)
    if "racket_speed_m_per_s" in out:
        extra = [k for k in SWING_FIELDS if k in out]
        if extra:
            raise InputError(f"racket_speed_m_per_s replaces the swing model: drop {', '.join(extra)}", file=file,
                             place=f"field 'conditions.{extra[0]}'")
    if "hand_mass_kg" in out and out.get("grip") != ("hand",):
        raise InputError("hand_mass_kg needs grip = [\"hand\"]", file=file, place="field 'conditions.hand_mass_kg'")
    for name, values in out.items():     # each value checked alone, so the refusal names it
        for i, x in enumerate(values):
            try:
                conditions_of({name: x, **({"grip": "hand"} if name == "hand_mass_kg" else {})}, method)
            except InputError as exc:
                raise InputError(exc.problem, file=file, place=f"field 'conditions.{name}'[{i}]") from None
    return out


def _variants(tables, file):
    if tables is None:
        return (Variant("base"),)
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise InputError("must be [[variant]] tables", file=file, place="field 'variant'")
    out, names = [], set()
    for i, t in enumerate(tables):
        where = f"field 'variant[{i}]"
        unknown = [k for k in t if k not in VARIANT_FIELDS]
        if unknown:
            raise InputError(f"unknown field; known: {', '.join(VARIANT_FIELDS)}", file=file,
                             place=f"{where}.{unknown[0]}'")
        name = t.get("name")
        if not isinstance(name, str) or not name.strip():
            raise InputError("every variant needs a non-empty name", file=file, place=f"{where}.name'")
        if name in names:
            raise InputError(f"variant name {name!r} is used twice", file=file, place=f"{where}.name'")
        names.add(name)
        masses = t.get("add_mass", [])
        if not isinstance(masses, list):
            raise InputError("must be a list of [kg, x_m, y_m]", file=file, place=f"{where}.add_mass'")
        clean = []
        for j, m in enumerate(masses):
            if not (isinstance(m, list) and len(m) == 3):
                raise InputError(f"expected [kg, x_m, y_m], got {m!r}", file=file, place=f"{where}.add_mass[{j}]'")
            clean.append(tuple(_number(x, file, f"{where}.add_mass[{j}]'") for x in m))
        tension = t.get("string_tension_n")
        if tension is not None:
            tension = _number(tension, file, f"{where}.string_tension_n'")
        out.append(Variant(name, tuple(clean), tension))
    if not out:
        raise InputError("lists no variant", file=file, place="field 'variant'")
    return tuple(out)


def read_spec(path) -> SweepSpec:
    """Read and check a sweep spec (module doc); one-line refusals naming the TOML field."""
    path = Path(path)
    data = load_toml(path)
    unknown = [k for k in data if k not in TOP_FIELDS]
    if unknown:
        raise InputError(f"unknown field; known: {', '.join(TOP_FIELDS)}", file=path, place=f"field '{unknown[0]}'")
    folder = path.resolve().parent
    racket = data.get("racket")
    if not isinstance(racket, str) or not racket:
        raise InputError("needs the racket model file (racket = \"RACKET.h5\")", file=path, place="field 'racket'")
    racket_path = (folder / racket).resolve()
    if not racket_path.is_file():
        raise InputError(f"no such racket model file {racket!r} (relative to the spec's folder)", file=path,
                         place="field 'racket'")
    method = data.get("method", "approximate")
    if method not in METHODS:
        raise InputError(f"must be one of {', '.join(METHODS)}, got {method!r}", file=path, place="field 'method'")
    points = _points(data.get("points", "centerline"), path, folder)
    chunk = data.get("chunk_rows")
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int) or
                              not 1 <= chunk <= MAX_CHUNK_ROWS):
        raise InputError(f"must be an integer in 1..{MAX_CHUNK_ROWS}, got {chunk!r}", file=path,
                         place="field 'chunk_rows'")
    return SweepSpec(file=path, racket=racket_path, method=method, points=points,
                     conditions=_conditions(data.get("conditions"), path, method),
                     variants=_variants(data.get("variant"), path), chunk_rows=chunk)


def default_chunk_rows(n_points: int) -> int:
    """Rows a chunk by default: one case's points, within :data:`CHUNK_ROWS_RANGE` -- tasks
    long enough to dwarf the scheduling (~1 ms) and short enough to balance two or more
    workers and to lose little when a sweep is interrupted."""
    lo, hi = CHUNK_ROWS_RANGE
    return int(min(max(n_points, lo), hi))


def resolve_points(spec: SweepSpec, props) -> np.ndarray:
    """The impact points (n, 2) [m] of a spec, on the racket's face."""
    from impact import points as pts
    from impact.io import read_impact_points
    p = spec.points
    if isinstance(p, Path):
        return read_impact_points(p)
    if isinstance(p, float):
        return pts.face_grid(props, p)
    n = pts.DEFAULT_CENTERLINE_POINTS if p == "centerline" else int(p.split(":")[1])
    return pts.centerline(props, n)


def fingerprint(spec: SweepSpec, racket_sha256: str, xy: np.ndarray) -> str:
    """SHA-256 of everything a sweep's rows depend on (spec, racket file, points, package version)."""
    from modalid import __version__
    h = hashlib.sha256()
    d = spec.as_dict()
    d.pop("racket")                           # the file's digest stands for it (the folder may move)
    if isinstance(spec.points, Path):
        d["points"] = "csv"                   # the points themselves are hashed below
    h.update(json.dumps({"spec": d, "racket_sha256": racket_sha256, "version": __version__},
                        sort_keys=True, default=str).encode())
    h.update(np.ascontiguousarray(xy, dtype=float).tobytes())
    return h.hexdigest()
