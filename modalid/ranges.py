"""Physical ranges of every quantity a user types or a file holds (docs/ranges.rst).

Each quantity has two ranges:

* **possible** -- what any racket, ball, swing or lab test can have.  A value
  outside is refused in one line that names the likely unit mistake (the first
  conversion that brings the value back into range), for example
  ``57 kg is no tennis ball (56-59.4 g by the ITF rules): grams given as kg?
  (0.057 kg if so)``;
* **usual** -- what tennis rackets and their tests usually have.  A value
  outside, but possible, is accepted with a :class:`~modalid.errors.PhysicsWarning`.

A boolean is not a number (``mass_kg = true`` is refused), nor is NaN or an
infinity.  The sources of the ranges are in docs/ranges.rst; ``tests`` check
that the page and this table agree.
"""
from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass

import numpy as np

from modalid import units
from modalid.errors import InputError, PhysicsWarning

MM, CM, INCH, G, OZ = units.MM, units.CM, 0.0254, units.G, 0.028349523125
KMH, MPH, LBF, KGF = units.KMH, 0.44704, units.LBF, 9.80665

_LENGTH = ((MM, "mm given as m"), (CM, "cm given as m"), (INCH, "inches given as m"))
_INERTIA = ((units.G_M2, "g m^2 given as kg m^2"), (units.KG_CM2, "kg cm^2 given as kg m^2"))
_SPEED = ((KMH, "km/h given as m/s"), (MPH, "mph given as m/s"))


@dataclass(frozen=True)
class Range:
    """The ranges of one quantity.

    Attributes
    ----------
    noun : str              what the value is ("tennis ball", "racket mass")
    unit : str              the SI unit of the value
    possible : (lo, hi)     outside: refused (``lo`` itself is allowed only when ``zero_ok``)
    usual : (lo, hi)        outside (but possible): a warning
    text : str              the usual range in words with its source, shown in the messages
    mistakes : tuple        (factor to SI, words) of the likely unit mistakes, in the order tried
    zero_ok : bool          whether the lower bound of ``possible`` is allowed
    """

    noun: str
    unit: str
    possible: tuple
    usual: tuple
    text: str
    mistakes: tuple = ()
    zero_ok: bool = False

    def is_possible(self, v: float) -> bool:
        lo, hi = self.possible
        return (lo <= v if self.zero_ok else lo < v) and v <= hi

    def is_usual(self, v: float) -> bool:
        return self.usual[0] <= v <= self.usual[1]


RANGES: dict[str, Range] = {
    # ---- the ball (ITF Rules of Tennis, Appendix I)
    "ball_mass_kg": Range("tennis ball", "kg", (0.02, 0.1), (0.056, 0.0594), "56-59.4 g by the ITF rules",
                          ((G, "grams given as kg"), (OZ, "ounces given as kg"))),
    "ball_diameter_m": Range("tennis ball diameter", "m", (0.04, 0.1), (0.0654, 0.0686),
                             "6.54-6.86 cm by the ITF rules", _LENGTH),
    # ---- the racket (ITF Rules of Tennis, Appendix II; the seed's Table 1 and sample_data/)
    "length_m": Range("racket length", "m", (0.3, 1.0), (0.48, 0.737),
                      "tennis rackets 48-73.7 cm; the ITF rules allow at most 73.7 cm", _LENGTH),
    "mass_kg": Range("racket mass", "kg", (0.05, 1.0), (0.18, 0.45),
                     "tennis rackets 180-450 g; Kawazoe, Table 1: 224-375 g", ((G, "grams given as kg"),
                                                                         (OZ, "ounces given as kg"))),
    "face_area_m2": Range("string-face area", "m^2", (0.01, 0.15), (0.038, 0.095),
                          "tennis heads 60-145 sq in (0.038-0.095 m^2); the ITF rules allow 39.4 x 29.2 cm",
                          ((units.CM2, "cm^2 given as m^2"), (units.SQ_IN, "sq in given as m^2"),
                           (1e-6, "mm^2 given as m^2"))),
    "cg_from_butt_m": Range("balance point", "m", (0.05, 0.9), (0.29, 0.41),
                            "tennis rackets 29-41 cm from the butt; Kawazoe, Table 1: 33-38.2 cm", _LENGTH),
    "inertia_cg_kg_m2": Range("inertia I_GY about the CG", "kg m^2", (1e-4, 0.1), (0.007, 0.024),
                              "tennis rackets 7-24 g m^2; Kawazoe, Table 1: 11.0-19.0 g m^2", _INERTIA),
    "inertia_grip_kg_m2": Range("inertia I_GR about the grip axis", "kg m^2", (1e-3, 0.3), (0.02, 0.065),
                                "tennis rackets 20-65 g m^2; Kawazoe, Table 1: 32.4-44.4 g m^2", _INERTIA),
    "inertia_long_axis_kg_m2": Range("inertia I_GX about the long axis", "kg m^2", (1e-5, 0.01),
                                     (0.0006, 0.0026), "tennis rackets 0.6-2.6 g m^2; Kawazoe, Table 1: 1.0-1.78 g m^2",
                                     _INERTIA),
    "grip_axis_from_butt_m": Range("grip axis", "m", (0.0, 0.3), (0.03, 0.12),
                                   "3-12 cm from the butt; Kawazoe, Table 1: 7 cm", _LENGTH, zero_ok=True),
    "head_center_from_butt_m": Range("head centre", "m", (0.1, 0.9), (0.44, 0.58),
                                     "tennis rackets 44-58 cm from the butt; Kawazoe, Table 1: 50.5-53.6 cm", _LENGTH),
    "head_semi_axis_long_m": Range("head semi-axis along the racket", "m", (0.05, 0.3), (0.12, 0.2),
                                   "12-20 cm (the ITF rules allow a string surface 39.4 cm long)", _LENGTH),
    "head_semi_axis_cross_m": Range("head semi-axis across the racket", "m", (0.04, 0.25), (0.09, 0.147),
                                    "9-14.7 cm (the ITF rules allow a string surface 29.2 cm wide)", _LENGTH),
    "string_tension_n": Range("string tension", "N", (40.0, 700.0), (130.0, 360.0),
                              "30-80 lb (130-360 N)", ((LBF, "pounds given as N"), (KGF, "kilograms given as N"))),
    # ---- the impact conditions and the swing (docs/defaults.rst)
    "ball_speed_m_per_s": Range("ball speed", "m/s", (0.0, 75.0), (1.0, 50.0),
                                "rallies 10-40 m/s; the fastest serves reach 73 m/s", _SPEED),
    "racket_speed_m_per_s": Range("racket speed", "m/s", (0.0, 75.0), (0.0, 50.0),
                                  "forehands 15-35 m/s at the impact point; nothing in tennis exceeds 75 m/s",
                                  _SPEED, zero_ok=True),
    "torque_n_m": Range("shoulder torque", "N m", (0.0, 500.0), (5.0, 150.0),
                        "Kawazoe, Figs. 9-11: N_s = 56.9 N m; human shoulders give at most about 150 N m"),
    "arm_inertia_kg_m2": Range("arm inertia about the shoulder", "kg m^2", (0.0, 5.0), (0.05, 1.0),
                               "0.24 kg m^2 by default; a straight adult arm about 0.47 kg m^2",
                               ((units.KG_CM2, "kg cm^2 given as kg m^2"),), zero_ok=True),
    "shoulder_to_grip_m": Range("shoulder-to-grip distance", "m", (0.0, 1.5), (0.3, 0.9),
                                "0.68 m for a 1.75 m adult", _LENGTH, zero_ok=True),
    "hand_mass_kg": Range("hand mass at the grip", "kg", (0.0, 5.0), (0.3, 2.0),
                          "about 1.0 kg (Kawazoe)", ((G, "grams given as kg"),)),
    # ---- lab tests (COR, static, rebound)
    "inbound_speed_m_per_s": Range("ball speed of a test", "m/s", (0.0, 75.0), (2.0, 50.0),
                                   "ball guns 10-40 m/s; nothing in tennis exceeds 75 m/s", _SPEED),
    "rebound_speed_m_per_s": Range("rebound speed of a test", "m/s", (0.0, 75.0), (0.0, 50.0),
                                   "below the inbound speed; nothing in tennis exceeds 75 m/s", _SPEED,
                                   zero_ok=True),
    "contact_time_s": Range("contact time", "s", (0.0, 0.05), (0.001, 0.012),
                            "3-6 ms for a ball on strings", ((1e-3, "milliseconds given as s"),
                                                             (1e-6, "microseconds given as s"))),
    "peak_force_n": Range("peak impact force", "N", (0.0, 20000.0), (20.0, 5000.0),
                          "1.0-1.5 kN in play; ball guns 0.1-3 kN", ((1e3, "kN given as N"),)),
    "static_force_n": Range("static test force", "N", (0.0, 5000.0), (0.0, 3000.0),
                            "up to a few kN on a ball", ((1e3, "kN given as N"), (KGF, "kilograms given as N")),
                            zero_ok=True),
    "deflection_m": Range("static deflection", "m", (0.0, 0.1), (0.0, 0.06),
                          "up to about 5 cm (a ball is 6.7 cm wide)", _LENGTH, zero_ok=True),
    # ---- points, grids, modes
    "point_x_m": Range("point on a racket", "m", (-0.1, 1.0), (-0.1, 1.0),
                       "x from the butt, 0 to the racket's length (at most 1 m)", _LENGTH, zero_ok=True),
    "point_y_m": Range("point on a racket", "m", (-0.3, 0.3), (-0.3, 0.3),
                       "y across the racket, within +-0.3 m", _LENGTH, zero_ok=True),
    "structure_point_m": Range("point of a tested structure", "m", (-100.0, 100.0), (-100.0, 100.0),
                               "any structure within 100 m: the largest ground vibration tests, of aircraft, span "
                               "about 80 m", _LENGTH),
    "grid_step_m": Range("grid step over a racket face", "m", (0.0, 0.1), (0.0005, 0.02),
                         "1-20 mm usually; at most 0.1 m", _LENGTH),
    "natural_frequency_hz": Range("natural frequency of a racket", "Hz", (0.0, 50000.0), (10.0, 10000.0),
                                  "racket modes 100-2000 Hz; impact hammers excite at most about 10-20 kHz"),
}


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def as_number(value, place=None, file=None, error=InputError) -> float:
    """``value`` as a finite float; a boolean, a string, NaN or an infinity is refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.integer, np.floating)):
        raise error(f"must be a number, got {value!r}", file=file, place=place)
    v = float(value)
    if not math.isfinite(v):
        raise error(f"must be a finite number, got {value!r}", file=file, place=place)
    return v


def _hint(r: Range, v: float) -> str:
    """The first unit mistake that brings ``v`` into the usual range (else the possible one), in words."""
    for want in (r.is_usual, r.is_possible):
        for factor, words in r.mistakes:
            if want(v * factor) and (v * factor != v):
                return f": {words}? ({_fmt(v * factor)} {r.unit} if so)"
    return ""


def problem(key: str, value: float) -> str | None:
    """Why ``value`` is impossible for quantity ``key`` (one phrase), or None."""
    r = RANGES[key]
    v = float(value)
    if r.is_possible(v):
        return None
    hint = _hint(r, v)
    lo, hi = r.possible
    bounds = f"{'at least' if r.zero_ok else 'above'} {_fmt(lo)}" if v <= lo else f"at most {_fmt(hi)}"
    return f"{_fmt(v)} {r.unit} is no {r.noun} ({r.text}; possible: {bounds} {r.unit}){hint}"


def unusual(key: str, value: float) -> str | None:
    """Why a possible ``value`` is unusual for quantity ``key`` (one phrase), or None."""
    r = RANGES[key]
    v = float(value)
    if r.is_usual(v) or not r.is_possible(v):
        return None
    return f"{_fmt(v)} {r.unit} is unusual for a {r.noun} ({r.text}){_hint(r, v)}; kept as given"


def check(key: str, value, *, file=None, place=None, error=InputError, warn: bool = True, who: str = "") -> float:
    """Check one value: refuse the impossible (``error``), warn about the unusual; return it as a float.

    Parameters
    ----------
    key : str               a key of :data:`RANGES`
    value : number
    file, place : str       where the value came from (named in the messages)
    error : exception class  raised for an impossible value (InputError, ValidationError, ...)
    warn : bool             issue a :class:`PhysicsWarning` for an unusual value
    who : str               prefixed to the warning (a racket's name, a file)
    """
    v = as_number(value, place=place, file=file, error=error)
    p = problem(key, v)
    if p:
        raise error(p, file=file, place=place)
    if warn:
        u = unusual(key, v)
        if u:
            where = ": ".join(str(s) for s in (who or file, place) if s)
            warnings.warn(f"{where}: {u}" if where else u, PhysicsWarning, stacklevel=2)
    return v


def _possible(r: Range, vals: np.ndarray) -> np.ndarray:
    """:meth:`Range.is_possible` of every value at once."""
    lo, hi = r.possible
    return ((lo <= vals) if r.zero_ok else (lo < vals)) & (vals <= hi)


def check_column(table, column: str, key: str | None = None, warn: bool = True, refuse: bool = True) -> None:
    """Check every cell of a numeric column of a :class:`modalid.io.table.Table` (line-numbered refusals).

    An unusual value is warned once for the column (its first line and how many lines).  With
    ``refuse=False`` (a coordinate of any structure, checked against a racket's range: the points of
    ``modalid frf`` and ``modalid fit``) a value impossible for a racket is warned the same way instead of
    refused; only a value no tested structure has (``structure_point_m``: a table in mm) is refused.
    """
    key = key or column
    if column not in table:
        return
    vals = np.asarray(table[column], dtype=float)
    r = RANGES[key]
    with np.errstate(invalid="ignore"):
        # the reader's own sign check names a non-positive value; NaN is an empty optional cell
        seen = np.isfinite(vals) & ~((vals <= 0) & (r.possible[0] >= 0))
        possible = _possible(r, vals)
        usual = (r.usual[0] <= vals) & (vals <= r.usual[1])
        hard = seen & ~possible if refuse else seen & ~possible & ~_possible(RANGES["structure_point_m"], vals)
    if hard.any():       # checked for every cell at once: the first line that fails is named
        i = int(np.argmax(hard))
        raise table.refuse(i, column, problem(key, vals[i]) if refuse else problem("structure_point_m", vals[i]))
    odd = seen & (~possible | ~usual) if (warn or not refuse) else np.zeros(vals.shape, bool)
    n_unusual = int(odd.sum())
    first_unusual = int(np.argmax(odd)) if n_unusual else None
    if n_unusual:
        p = problem(key, vals[first_unusual])
        v = vals[first_unusual]
        u = (f"{_fmt(v)} {r.unit} is beyond a racket ({r.text}); kept as given: any structure may be measured and "
             f"fitted, a racket model ('modalid build', 'modalid campaign') refuses it" if p else unusual(key, v))
        more = f" (and {n_unusual - 1} more line(s))" if n_unusual > 1 else ""
        warnings.warn(f"{table.path}: line {int(table.line[first_unusual])}, column '{column}'{more}: {u}",
                      PhysicsWarning, stacklevel=2)
