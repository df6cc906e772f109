"""Frozen dataclasses for the racket model, validated on creation.

All quantities in SI (see the unit suffixes).  Arrays have fixed axes:
``point_xy_m`` (n_points, 2), ``mode_shape`` (n_points, n_modes).  Creating an
object with a wrong shape, a non-finite value or a non-physical number raises
:class:`modalid.errors.ValidationError` naming the field.

Objects compare with :func:`modalid.data.fields.same` (array-aware), not ``==``.
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from modalid.errors import ValidationError
from modalid.inputs import sha256_of
from modalid.physics.laws import DAMPINGS, LAWS, dynamic_force
from modalid.data.fields import finite_positive, frozen_array, frozen_strings
from modalid.ranges import check


PROPERTY_FIELDS = (
    "length_m", "face_area_m2", "mass_kg", "cg_from_butt_m", "inertia_cg_kg_m2",
    "inertia_grip_kg_m2", "grip_axis_from_butt_m", "inertia_long_axis_kg_m2",
    "string_tension_n", "head_center_from_butt_m", "head_semi_axis_long_m",
    "head_semi_axis_cross_m",
)
OPTIONAL_PROPERTIES = ("inertia_grip_kg_m2", "string_tension_n")
FACE_AREA_TOLERANCE = 0.05   # face area within 5 % of pi a b


@dataclass(frozen=True, eq=False)
class Properties:
    """Physical properties of a racket (the seed's Table 1), SI units.

    Attributes
    ----------
    name : str
    length_m : float            total length [m]
    face_area_m2 : float        string-face area [m^2]
    mass_kg : float             mass with strings [kg]
    cg_from_butt_m : float      centre of gravity from the butt, x_G [m]
    inertia_cg_kg_m2 : float    I_GY, about the y axis through the CG [kg m^2]
    inertia_long_axis_kg_m2 : float  I_GX, about the long axis [kg m^2]
    head_center_from_butt_m : float  x_c, centre of the head ellipse [m]
    head_semi_axis_long_m : float    a, semi-axis along x [m]
    head_semi_axis_cross_m : float   b, semi-axis along y [m]
    grip_axis_from_butt_m : float    x_grip, grip axis (seed: 70 mm) [m]
    inertia_grip_kg_m2 : float or None  I_GR about the grip axis [kg m^2]
    string_tension_n : float or None    string tension [N]
    """

    name: str
    length_m: float
    face_area_m2: float
    mass_kg: float
    cg_from_butt_m: float
    inertia_cg_kg_m2: float
    inertia_long_axis_kg_m2: float
    head_center_from_butt_m: float
    head_semi_axis_long_m: float
    head_semi_axis_cross_m: float
    grip_axis_from_butt_m: float = 0.07
    inertia_grip_kg_m2: float | None = None
    string_tension_n: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "name", str(self.name))
        for f in PROPERTY_FIELDS:
            finite_positive(self, f, optional=f in OPTIONAL_PROPERTIES,
                             allow_zero=f == "grip_axis_from_butt_m")
        L = self.length_m
        if not self.cg_from_butt_m < L:
            raise ValidationError(f"centre of gravity {self.cg_from_butt_m} m lies outside the racket "
                                  f"(length {L} m)", place="field 'cg_from_butt_m'")
        if not self.grip_axis_from_butt_m < self.cg_from_butt_m:
            raise ValidationError(f"grip axis {self.grip_axis_from_butt_m} m must lie between the butt and the "
                                  f"CG ({self.cg_from_butt_m} m)", place="field 'grip_axis_from_butt_m'")
        xc, a = self.head_center_from_butt_m, self.head_semi_axis_long_m
        if xc + a > L * (1 + 1e-9) or xc - a < 0:
            raise ValidationError(f"head ellipse from {xc - a:.4f} m to {xc + a:.4f} m lies outside the racket "
                                  f"(0 to {L} m)", place="field 'head_center_from_butt_m'")
        self._check_inertias()
        ellipse = math.pi * a * self.head_semi_axis_cross_m
        if abs(self.face_area_m2 - ellipse) > FACE_AREA_TOLERANCE * ellipse:
            raise ValidationError(
                f"face area {self.face_area_m2 * 1e4:.1f} cm^2 differs by more than "
                f"{FACE_AREA_TOLERANCE:.0%} from the head ellipse's pi a b = {ellipse * 1e4:.1f} cm^2",
                place="field 'face_area_m2'")

    def _check_inertias(self):
        """Inertias no body of this mass, length and balance can exceed (docs/ranges.rst, bounds).

        Notes
        -----
        I_GY = sum m (x - x_G)^2 over a body on 0 <= x <= L with mean x_G is at most
        M x_G (L - x_G) (the Bhatia-Davis inequality; the mass at the two ends), itself
        at most M L^2 / 4.  I_GX = sum m (y^2 + z^2) is at most M r^2 with r the largest
        distance from the long axis: the head's semi-axis b plus the frame, taken as
        3 cm.  I_GR = I_GY + M d^2 (parallel axes) is never below I_GY.
        """
        M, L, xg = self.mass_kg, self.length_m, self.cg_from_butt_m
        bound = M * xg * (L - xg)
        if self.inertia_cg_kg_m2 > bound:
            raise ValidationError(
                f"I_GY = {self.inertia_cg_kg_m2 * 1e3:.4g} g m^2 is more than any racket of {M * 1e3:.4g} g, "
                f"{L * 1e2:.4g} cm long, balanced at {xg * 1e2:.4g} cm can have: M x_G (L - x_G) = "
                f"{bound * 1e3:.4g} g m^2 (all the mass at the two ends; M L^2 / 4 = {M * L * L / 4 * 1e3:.4g} "
                f"g m^2): g m^2 or kg cm^2 given as kg m^2, or the mass or length wrong?",
                place="field 'inertia_cg_kg_m2'")
        r = self.head_semi_axis_cross_m + 0.03
        if self.inertia_long_axis_kg_m2 > M * r * r:
            raise ValidationError(
                f"I_GX = {self.inertia_long_axis_kg_m2 * 1e3:.4g} g m^2 is more than a racket of "
                f"{M * 1e3:.4g} g can have about its long axis: M (b + 3 cm)^2 = {M * r * r * 1e3:.4g} g m^2 "
                f"(all the mass at the rim): g m^2 or kg cm^2 given as kg m^2?",
                place="field 'inertia_long_axis_kg_m2'")
        if self.inertia_grip_kg_m2 is not None and self.inertia_grip_kg_m2 < self.inertia_cg_kg_m2:
            raise ValidationError(
                f"I_GR = {self.inertia_grip_kg_m2 * 1e3:.4g} g m^2 is below I_GY = "
                f"{self.inertia_cg_kg_m2 * 1e3:.4g} g m^2: impossible (parallel axes: I_GR = I_GY + M d^2)",
                place="field 'inertia_grip_kg_m2'")

    # derived quantities (pure, no state)
    @property
    def head_ellipse_area_m2(self) -> float:
        return math.pi * self.head_semi_axis_long_m * self.head_semi_axis_cross_m

    def parallel_axis_grip_inertia_kg_m2(self) -> float:
        """I_GY + M (x_G - x_grip)^2 [kg m^2] (parallel-axis rule)."""
        return self.inertia_cg_kg_m2 + self.mass_kg * (self.cg_from_butt_m - self.grip_axis_from_butt_m) ** 2

    def parallel_axis_mismatch(self) -> float | None:
        """Relative difference of I_GR from the parallel-axis rule, or None without I_GR."""
        if self.inertia_grip_kg_m2 is None:
            return None
        rule = self.parallel_axis_grip_inertia_kg_m2()
        return (self.inertia_grip_kg_m2 - rule) / rule

    def on_face(self, x_m, y_m) -> np.ndarray:
        """True where (x, y) [m] lies inside or on the head ellipse."""
        x = np.asarray(x_m, dtype=float)
        y = np.asarray(y_m, dtype=float)
        r = ((x - self.head_center_from_butt_m) / self.head_semi_axis_long_m) ** 2 + \
            (y / self.head_semi_axis_cross_m) ** 2
        return r <= 1.0 + 1e-12


# --------------------------------------------------------------------------- modal model

REGIONS = ("face", "frame")
DIRECTIONS = ("x", "y", "z", "none")     # measured axis of a test (sign folded into the data)


@dataclass(frozen=True, eq=False)
class ModalModel:
    """Identified flexible modes at the model points.

    Attributes
    ----------
    natural_frequency_hz : ndarray (n_modes,)   undamped natural frequencies f_k [Hz]
    damping_ratio : ndarray (n_modes,)          viscous damping ratios zeta_k [-]
    point_id : tuple of str (n_points,)
    point_xy_m : ndarray (n_points, 2)          point coordinates (x, y) [m]
    point_region : tuple of str (n_points,)     "face" or "frame"
    mode_shape : ndarray (n_points, n_modes)    real shapes phi_ik; mass-normalised
                                                [1/sqrt(kg)] when ``mass_normalised``
    mass_normalised : bool                      False when no driving point scaled them
    extras : dict name -> (ndarray, unit)       optional fit results stored with the
                                                group (residues, residual terms, MPC,
                                                fit errors, ...)
    measured_direction : str                    axis the test measured along: "x", "y",
                                                "z" or "none" (not given); the shapes are
                                                taken along the racket's z whatever it is

    Notes
    -----
    Receptance H_ij(w) = sum_k phi_ik phi_jk / (w_k^2 - w^2 + 2 i zeta_k w_k w),
    w_k = 2 pi f_k, e^{+i w t} convention.
    """

    natural_frequency_hz: Any
    damping_ratio: Any
    point_id: Any
    point_xy_m: Any
    point_region: Any
    mode_shape: Any
    mass_normalised: bool = True
    extras: Mapping = field(default_factory=dict)
    measured_direction: str = "none"

    def __post_init__(self):
        if self.measured_direction not in DIRECTIONS:
            raise ValidationError(f"must be one of {DIRECTIONS}, got {self.measured_direction!r}",
                                  place="field 'measured_direction'")
        f = frozen_array(self, "natural_frequency_hz", (None,))
        n_modes = f.shape[0]
        if np.any(f <= 0):
            raise ValidationError("natural frequencies must be positive", place="field 'natural_frequency_hz'")
        z = frozen_array(self, "damping_ratio", (n_modes,))
        if np.any(z < 0) or np.any(z >= 1):
            raise ValidationError("damping ratios must lie in [0, 1)", place="field 'damping_ratio'")
        ids = frozen_strings(self, "point_id")
        n_points = len(ids)
        if len(set(ids)) != n_points:
            raise ValidationError("point ids must be unique", place="field 'point_id'")
        frozen_array(self, "point_xy_m", (n_points, 2))
        reg = frozen_strings(self, "point_region", n_points)
        bad = [r for r in reg if r not in REGIONS]
        if bad:
            raise ValidationError(f"region {bad[0]!r} is not one of {REGIONS}", place="field 'point_region'")
        frozen_array(self, "mode_shape", (n_points, n_modes))
        object.__setattr__(self, "mass_normalised", bool(self.mass_normalised))
        clean = {}
        for k, v in dict(self.extras).items():
            arr, unit = v
            arr = np.array(arr)
            arr.setflags(write=False)
            clean[str(k)] = (arr, str(unit))
        object.__setattr__(self, "extras", clean)

    @property
    def n_modes(self) -> int:
        return self.natural_frequency_hz.shape[0]

    @property
    def face_mask(self) -> np.ndarray:
        return np.array([r == "face" for r in self.point_region])


# --------------------------------------------------------------------------- string bed

from modalid.settings.names import E_BG_MODELS  # noqa: E402,F401


@dataclass(frozen=True)
class DynamicLaw:
    """The dynamic string-bed law of the time domain: a restoring force plus a hysteresis term.

    F = max(0, F_el(x) + F_h(x, x')) while the ball touches the strings
    (:func:`modalid.physics.laws.dynamic_force`; docs/stringbed_dynamic.rst), fitted so that
    integrating the ball against the clamped bed reproduces the COR tests' rebound
    speeds and contact times (:func:`modalid.stringbed.dynamic.fit_dynamic_law`).

    Attributes
    ----------
    elastic_law : str            a name in :data:`modalid.physics.laws.LAWS`
    elastic_params : dict        its parameters (e.g. alpha_n [N], beta_per_m [1/m])
    damping_law : str            a name in :data:`modalid.physics.laws.DAMPINGS`
    damping_params : dict        its parameters (damping_s_per_m [s/m], damping_n_s_per_m [N s/m], ...)
    ball_mass_kg : float         ball of the tests it was fitted to [kg]
    standard_errors : dict       name -> standard error (names of both parameter sets)
    covariance : ndarray or None  covariance of ``covariance_names``
    covariance_names : tuple of str
    source : str                 free text: where it came from
    quality : dict               name -> float: how well the integrated law reproduces its tests
                                 (``contact_time_rms_relative``, ``contact_time_max_relative``,
                                 ``e_bg_rms``, ``e_bg_max_abs``, ``n_tests``, ...)
    """

    elastic_law: str
    elastic_params: Mapping
    damping_law: str
    damping_params: Mapping
    ball_mass_kg: float = 0.057
    standard_errors: Mapping = field(default_factory=dict)
    covariance: Any = None
    covariance_names: Any = ()
    source: str = "fit"
    quality: Mapping = field(default_factory=dict)

    def __post_init__(self):
        if self.elastic_law not in LAWS:
            raise ValidationError(f"unknown law {self.elastic_law!r}; known: {', '.join(LAWS)}",
                                  place="field 'elastic_law'")
        if self.damping_law not in DAMPINGS:
            raise ValidationError(f"unknown hysteresis law {self.damping_law!r}; known: {', '.join(DAMPINGS)}",
                                  place="field 'damping_law'")
        for fname, names in (("elastic_params", LAWS[self.elastic_law].params),
                             ("damping_params", DAMPINGS[self.damping_law].params)):
            p = {k: float(v) for k, v in dict(getattr(self, fname)).items()}
            missing = [n for n in names if n not in p]
            if missing:
                raise ValidationError(f"needs {', '.join(missing)}", place=f"field '{fname}'")
            for k, v in p.items():
                exponent = k in ("damping_exponent", "damping_rate_exponent")
                if not math.isfinite(v) or v < 0 or (v == 0 and not exponent):
                    raise ValidationError(f"must be {'non-negative' if exponent else 'positive'} "
                                          f"and finite, got {v}", place=f"parameter '{k}'")
            object.__setattr__(self, fname, p)
        if self.elastic_law == "power" and self.elastic_params["exponent"] <= 1:
            raise ValidationError("a power law needs an exponent above 1 (stiffening)", place="parameter 'exponent'")
        finite_positive(self, "ball_mass_kg")
        object.__setattr__(self, "standard_errors", {k: float(v) for k, v in dict(self.standard_errors).items()})
        names = frozen_strings(self, "covariance_names")
        if self.covariance is not None:
            frozen_array(self, "covariance", (len(names), len(names)))
        object.__setattr__(self, "quality", {str(k): float(v) for k, v in dict(self.quality).items()})

    @property
    def names(self) -> tuple:
        """Parameter names, elastic then hysteresis."""
        return tuple(LAWS[self.elastic_law].params) + tuple(DAMPINGS[self.damping_law].params)

    @property
    def params(self) -> dict:
        """Both parameter sets in one dict (their names do not overlap)."""
        return {**self.elastic_params, **self.damping_params}

    def describe(self) -> str:
        """``exponential + hunt_crossley``: the family in words."""
        return f"{self.elastic_law} + {self.damping_law}"

    def force(self, x_m, rate_m_per_s):
        """(F, F_el, F_el + F_h) [N] at deformation x [m] and rate x' [m/s] (:func:`modalid.physics.laws.dynamic_force`)."""
        return dynamic_force(x_m, rate_m_per_s, self.elastic_law, self.elastic_params, self.damping_law,
                             self.damping_params)


@dataclass(frozen=True, eq=False)
class StringBed:
    """String-bed model: restoring-force law of ball + strings and e_BG(v).

    Attributes
    ----------
    law : str                   a name in :data:`modalid.physics.laws.LAWS`
    params : dict               the law's parameters (e.g. alpha_n [N], beta_per_m [1/m])
    e_bg_model : str            "constant" or "linear"
    e_bg_intercept : float      e_BG = intercept + slope * speed
    e_bg_slope_s_per_m : float  [s/m]; 0 for "constant"
    speed_min_m_per_s, speed_max_m_per_s : float  tested speed range [m/s]
    ball_mass_kg : float        ball mass used in the fit [kg]
    standard_errors : dict      name -> standard error (same names as params / e_bg_*)
    covariance : ndarray or None  covariance of ``covariance_names`` (law fit)
    covariance_names : tuple of str
    ball_law : str or None      the ball's own law (to split deformation)
    ball_params : dict
    source : str                "default" or "fit" (free text of where it came from)
    tests : dict name -> ndarray  optional: the test table it came from (SI columns)
    dynamic : DynamicLaw or None  the time domain's law (schema v2; None: the time domain
                                  falls back on ``law`` with damping calibrated to e_BG)
    """

    law: str
    params: Mapping
    e_bg_model: str
    e_bg_intercept: float
    e_bg_slope_s_per_m: float
    speed_min_m_per_s: float
    speed_max_m_per_s: float
    ball_mass_kg: float = 0.057
    standard_errors: Mapping = field(default_factory=dict)
    covariance: Any = None
    covariance_names: Any = ()
    ball_law: str | None = None
    ball_params: Mapping = field(default_factory=dict)
    source: str = "fit"
    tests: Mapping = field(default_factory=dict)
    dynamic: DynamicLaw | None = None

    def __post_init__(self):
        if self.dynamic is not None and not isinstance(self.dynamic, DynamicLaw):
            raise ValidationError("must be a DynamicLaw or None", place="field 'dynamic'")
        if self.law not in LAWS:
            raise ValidationError(f"unknown law {self.law!r}; known: {', '.join(LAWS)}", place="field 'law'")
        law = LAWS[self.law]
        params = {k: float(v) for k, v in dict(self.params).items()}
        missing = [p for p in law.params if p not in params]
        if missing:
            raise ValidationError(f"law {self.law!r} needs {', '.join(missing)}", place="field 'params'")
        for k, v in params.items():
            if not (math.isfinite(v) and v > 0):
                raise ValidationError(f"must be positive and finite, got {v}", place=f"parameter '{k}'")
        if self.law == "power" and params["exponent"] <= 1:
            raise ValidationError("a power law needs an exponent above 1 (stiffening)", place="parameter 'exponent'")
        object.__setattr__(self, "params", params)
        if self.e_bg_model not in E_BG_MODELS:
            raise ValidationError(f"must be one of {E_BG_MODELS}", place="field 'e_bg_model'")
        for n in ("e_bg_intercept", "e_bg_slope_s_per_m"):
            v = float(getattr(self, n))
            if not math.isfinite(v):
                raise ValidationError("must be finite", place=f"field '{n}'")
            object.__setattr__(self, n, v)
        if self.e_bg_model == "constant" and self.e_bg_slope_s_per_m != 0.0:
            raise ValidationError("must be 0 for a constant e_BG", place="field 'e_bg_slope_s_per_m'")
        finite_positive(self, "speed_min_m_per_s", allow_zero=True)
        finite_positive(self, "speed_max_m_per_s")
        if self.speed_max_m_per_s < self.speed_min_m_per_s:
            raise ValidationError("tested range has max below min", place="field 'speed_max_m_per_s'")
        for v in (self.speed_min_m_per_s, self.speed_max_m_per_s):
            e = self.e_bg(v)
            if not (0 < e <= 1):
                raise ValidationError(f"e_BG({v} m/s) = {float(e):.4f} is outside (0, 1]", place="field 'e_bg_intercept'")
        finite_positive(self, "ball_mass_kg")
        object.__setattr__(self, "standard_errors", {k: float(v) for k, v in dict(self.standard_errors).items()})
        names = frozen_strings(self, "covariance_names")
        if self.covariance is not None:
            frozen_array(self, "covariance", (len(names), len(names)))
        if self.ball_law is not None:
            if self.ball_law not in LAWS:
                raise ValidationError(f"unknown law {self.ball_law!r}", place="field 'ball_law'")
            bp = {k: float(v) for k, v in dict(self.ball_params).items()}
            miss = [p for p in LAWS[self.ball_law].params if p not in bp]
            if miss:
                raise ValidationError(f"ball law needs {', '.join(miss)}", place="field 'ball_params'")
            object.__setattr__(self, "ball_params", bp)
        object.__setattr__(self, "tests", {str(k): np.asarray(v) for k, v in dict(self.tests).items()})

    def e_bg(self, speed_m_per_s):
        """e_BG at approach speed(s) [m/s]: intercept + slope * speed."""
        return self.e_bg_intercept + self.e_bg_slope_s_per_m * np.asarray(speed_m_per_s, dtype=float)

    def in_tested_range(self, speed_m_per_s) -> np.ndarray:
        s = np.asarray(speed_m_per_s, dtype=float)
        return (s >= self.speed_min_m_per_s * (1 - 1e-9)) & (s <= self.speed_max_m_per_s * (1 + 1e-9))

    @property
    def law_obj(self):
        return LAWS[self.law]


# --------------------------------------------------------------------------- rigid body


@dataclass(frozen=True)
class RigidBody:
    """Rigid-body inertia of a freely suspended racket (SI).

    Attributes
    ----------
    mass_kg : float                 M [kg]
    cg_from_butt_m : float          x_G [m]
    inertia_cg_kg_m2 : float        I_GY, about the y axis through the CG [kg m^2]
    inertia_long_axis_kg_m2 : float I_GX, about the long (x) axis [kg m^2]
    """

    mass_kg: float
    cg_from_butt_m: float
    inertia_cg_kg_m2: float
    inertia_long_axis_kg_m2: float

    def __post_init__(self):
        for name in ("mass_kg", "inertia_cg_kg_m2", "inertia_long_axis_kg_m2"):
            v = float(getattr(self, name))
            if not np.isfinite(v) or v <= 0:
                raise ValidationError(f"must be positive, got {v!r}", place=f"field '{name}'")
            object.__setattr__(self, name, v)
        object.__setattr__(self, "cg_from_butt_m", float(self.cg_from_butt_m))

    @classmethod
    def from_properties(cls, props) -> "RigidBody":
        """From a :class:`modalid.data.Properties`."""
        return cls(props.mass_kg, props.cg_from_butt_m, props.inertia_cg_kg_m2, props.inertia_long_axis_kg_m2)


# --------------------------------------------------------------------------- ball, provenance, model


@dataclass(frozen=True, eq=False)
class Ball:
    """The ball. Defaults: 57 g, 67 mm (ITF Rules of Tennis, Appendix I:
    56.0-59.4 g, 6.54-6.86 cm)."""

    mass_kg: float = 0.057
    diameter_m: float = 0.067

    def __post_init__(self):
        finite_positive(self, "mass_kg")
        finite_positive(self, "diameter_m")
        check("ball_mass_kg", self.mass_kg, place="field 'mass_kg'", error=ValidationError, warn=False)
        check("ball_diameter_m", self.diameter_m, place="field 'diameter_m'", error=ValidationError, warn=False)


@dataclass(frozen=True, eq=False)
class Source:
    """A source file of a model: its role, path and SHA-256."""

    role: str
    path: str
    sha256: str

    @classmethod
    def of(cls, role: str, path) -> "Source":
        """The record of the file at ``path`` in ``role`` (hashing the file)."""
        return cls(role=role, path=os.fspath(path), sha256=sha256_of(path))


@dataclass(frozen=True, eq=False)
class Provenance:
    """Where a model came from: source files, settings, package version, fit quality, edits.

    ``edits`` holds one JSON-able dict per design edit applied after the build, oldest
    first (``impact whatif``: the masses added, the tension, the base model's SHA-256).
    """

    sources: tuple = ()
    settings: Mapping = field(default_factory=dict)
    package_version: str = ""
    fit_quality: Mapping = field(default_factory=dict)
    edits: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "sources", tuple(self.sources))
        object.__setattr__(self, "settings", dict(self.settings))
        object.__setattr__(self, "fit_quality", dict(self.fit_quality))
        object.__setattr__(self, "edits", tuple(dict(e) for e in self.edits))

    def merged(self, other: "Provenance") -> "Provenance":
        seen = {(s.role, s.path, s.sha256) for s in self.sources}
        srcs = list(self.sources) + [s for s in other.sources if (s.role, s.path, s.sha256) not in seen]
        return Provenance(tuple(srcs), {**self.settings, **other.settings},
                          self.package_version or other.package_version,
                          {**self.fit_quality, **other.fit_quality}, self.edits + other.edits)


@dataclass(frozen=True, eq=False)
class RacketModel:
    """Everything a model file holds; any group may be absent (None) in a partial file.

    ``modal_replicas`` and ``stringbed_replicas`` (:mod:`modalid.data.replicas`, optional) are the
    bootstrap replicas of the /modal and /stringbed fits, stored in /modal/replicas and
    /stringbed/replicas (docs/uncertainty.rst).
    """

    name: str
    properties: Properties | None = None
    modal: ModalModel | None = None
    stringbed: StringBed | None = None
    ball: Ball = field(default_factory=Ball)
    provenance: Provenance = field(default_factory=Provenance)
    created_utc: str = ""
    created_by: str = ""
    modal_replicas: Any = None
    stringbed_replicas: Any = None

    def replace(self, **kw) -> "RacketModel":
        return dataclasses.replace(self, **kw)
