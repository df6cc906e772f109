"""Physical properties of a racket from TOML, with every field checked.

TOML layout (SI, the ``/properties`` names of the model file, plus ``name``)::

    name = "IS-10"
    length_m = 0.700
    face_area_m2 = 0.0740
    mass_kg = 0.241
    cg_from_butt_m = 0.382
    inertia_cg_kg_m2 = 0.0112          # I_GY
    inertia_grip_kg_m2 = 0.0367        # I_GR (optional)
    grip_axis_from_butt_m = 0.07       # optional, default 0.07 (the seed's grip axis)
    inertia_long_axis_kg_m2 = 0.00151  # I_GX
    string_tension_n = 244.6           # optional
    head_center_from_butt_m = 0.509
    head_semi_axis_long_m = 0.17
    head_semi_axis_cross_m = 0.1386

Catalogue-style inputs are accepted in a ``[catalogue]`` table and converted:
``swingweight_kg_cm2`` (about the axis 10 cm from the butt; gives I_GY =
SW - M (x_G - 0.10)^2), ``balance_point_m`` or ``balance_point_cm`` (= x_G),
``twistweight_kg_cm2`` (= I_GX), ``head_size_sq_in`` (= face area),
``string_tension_lb`` (lbf), ``mass_g``.  A value given both ways is refused.

Checks: every value within what any racket can have (:mod:`modalid.ranges`,
docs/ranges.rst: refused with the likely unit mistake) and warned when unusual
for a tennis racket; positive masses and inertias, CG inside the length, head
ellipse inside the racket, face area within 5 % of pi a b, inertias within what
a body of that mass, length and balance can have (errors, naming the field);
I_GR against the parallel-axis rule I_GY + M (x_G - x_grip)^2 (a
:class:`~modalid.errors.PhysicsWarning` above 2 %, naming the rule and both
numbers).
"""
from __future__ import annotations

import math
import warnings
from pathlib import Path

from modalid import ranges, units
from modalid.data import OPTIONAL_PROPERTIES, PROPERTY_FIELDS, Properties
from modalid.errors import InputError, PhysicsWarning, ValidationError
from modalid.io.tomlfile import load_toml

PARALLEL_AXIS_TOLERANCE = 0.02
SWINGWEIGHT_AXIS_M = 0.10      # catalogue swingweight axis, 10 cm from the butt

_CATALOGUE = {
    "swingweight_kg_cm2", "balance_point_m", "balance_point_cm", "twistweight_kg_cm2",
    "head_size_sq_in", "string_tension_lb", "mass_g",
}


def _number(value, file, key):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"must be a number, got {value!r}", file=file, place=f"field '{key}'")
    return float(value)


def properties_from_mapping(data: dict, file="<properties>") -> Properties:
    """Build :class:`Properties` from a parsed TOML mapping (see module doc)."""
    data = dict(data)
    cat = data.pop("catalogue", {}) or {}
    if not isinstance(cat, dict):
        raise InputError("must be a table", file=file, place="field 'catalogue'")
    allowed = set(PROPERTY_FIELDS) | {"name"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise InputError(f"unknown field; known fields are {', '.join(sorted(allowed))} and a [catalogue] table",
                         file=file, place=f"field '{unknown[0]}'")
    unknown = sorted(set(cat) - _CATALOGUE)
    if unknown:
        raise InputError(f"unknown catalogue field; known: {', '.join(sorted(_CATALOGUE))}",
                         file=file, place=f"field 'catalogue.{unknown[0]}'")
    vals = {k: _number(v, file, k) for k, v in data.items() if k != "name"}
    c = {k: _number(v, file, f"catalogue.{k}") for k, v in cat.items()}
    place = {k: f"field '{k}'" for k in vals}

    def give(field, value, via):
        if field in vals:
            raise InputError(f"given twice: as '{field}' and as 'catalogue.{via}'", file=file,
                             place=f"field 'catalogue.{via}'")
        vals[field] = value
        place[field] = f"field 'catalogue.{via}'"

    if "mass_g" in c:
        give("mass_kg", c["mass_g"] * units.G, "mass_g")
    if "balance_point_m" in c:
        give("cg_from_butt_m", c["balance_point_m"], "balance_point_m")
    if "balance_point_cm" in c:
        give("cg_from_butt_m", c["balance_point_cm"] * units.CM, "balance_point_cm")
    if "twistweight_kg_cm2" in c:
        give("inertia_long_axis_kg_m2", c["twistweight_kg_cm2"] * units.KG_CM2, "twistweight_kg_cm2")
    if "head_size_sq_in" in c:
        give("face_area_m2", c["head_size_sq_in"] * units.SQ_IN, "head_size_sq_in")
    if "string_tension_lb" in c:
        give("string_tension_n", c["string_tension_lb"] * units.LBF, "string_tension_lb")
    if "swingweight_kg_cm2" in c:
        for need in ("mass_kg", "cg_from_butt_m"):
            if need not in vals:
                raise InputError(f"swingweight needs '{need}' (or its catalogue form) to give I_GY",
                                 file=file, place="field 'catalogue.swingweight_kg_cm2'")
        igy = c["swingweight_kg_cm2"] * units.KG_CM2 - vals["mass_kg"] * (vals["cg_from_butt_m"] - SWINGWEIGHT_AXIS_M) ** 2
        give("inertia_cg_kg_m2", igy, "swingweight_kg_cm2")
    missing = [f for f in PROPERTY_FIELDS if f not in vals and f not in OPTIONAL_PROPERTIES
               and f != "grip_axis_from_butt_m"]
    if "name" not in data:
        missing.insert(0, "name")
    if missing:
        raise InputError("missing required field", file=file, place=f"field '{missing[0]}'")
    for k in PROPERTY_FIELDS:          # impossible values first: the unit mistake, not a geometry symptom
        if k in vals and math.isfinite(vals[k]) and vals[k] > 0:     # sign and NaN: Properties says it
            ranges.check(k, vals[k], file=file, place=place[k], warn=False)
    if not isinstance(data["name"], str) or not data["name"].strip():
        raise InputError("must be a non-empty string", file=file, place="field 'name'")
    try:
        props = Properties(name=data["name"], **vals)
    except ValidationError as exc:
        raise InputError(exc.problem, file=file, place=exc.place) from None
    return props


def plausibility_warnings(props: Properties) -> list[str]:
    """Warnings for values possible but unusual for a tennis racket (docs/ranges.rst)."""
    out = []
    for name in PROPERTY_FIELDS:
        v = getattr(props, name)
        u = None if v is None else ranges.unusual(name, v)
        if u:
            out.append(f"{props.name}: {name}: {u}")
    return out


def parallel_axis_warning(props: Properties) -> str | None:
    """The parallel-axis warning text, or None when I_GR agrees within 2 % (or is absent)."""
    rel = props.parallel_axis_mismatch()
    if rel is None or abs(rel) <= PARALLEL_AXIS_TOLERANCE:
        return None
    rule = props.parallel_axis_grip_inertia_kg_m2()
    return (f"{props.name}: I_GR = {props.inertia_grip_kg_m2 * 1e3:.2f} g m^2 differs by {rel:+.1%} from the "
            f"parallel-axis rule I_GY + M (x_G - x_grip)^2 = {rule * 1e3:.2f} g m^2 "
            f"(more than {PARALLEL_AXIS_TOLERANCE:.0%}); kept as given")


def read_properties(path) -> Properties:
    """Read and check a properties TOML file; warn on the parallel-axis rule.

    Raises
    ------
    InputError
        One line naming the file and the field.
    """
    path = Path(path)
    props = properties_from_mapping(load_toml(path), file=str(path))
    for msg in plausibility_warnings(props) + [parallel_axis_warning(props)]:
        if msg:
            warnings.warn(msg, PhysicsWarning, stacklevel=2)
    return props
