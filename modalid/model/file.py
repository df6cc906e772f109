"""The racket model file (HDF5): writer and reader.

Schema ``racket-model``, version 2 (docs/schemas.rst; version 1 files still read)::

    / attrs: schema="racket-model", schema_version=2, name, created_utc, created_by
    /properties  attrs: length_m, face_area_m2, mass_kg, cg_from_butt_m,
                 inertia_cg_kg_m2, inertia_grip_kg_m2 (optional),
                 grip_axis_from_butt_m, inertia_long_axis_kg_m2,
                 string_tension_n (optional), head_center_from_butt_m,
                 head_semi_axis_long_m, head_semi_axis_cross_m
    /modal       natural_frequency_hz, damping_ratio, point_id, point_xy_m,
                 point_region, mode_shape; attr mass_normalised; optional extras
    /stringbed   attrs: law, the law's parameters, e_bg_model, e_bg_intercept,
                 e_bg_slope_s_per_m, speed_min_m_per_s, speed_max_m_per_s,
                 ball_mass_kg, source, <name>_stderr; optional covariance,
                 ball_law + ball_<param>, tests/ (the test table);
                 version 2, optional: the dynamic law of the time domain
                 (docs/stringbed_dynamic.rst) as attrs dynamic_elastic_law,
                 dynamic_damping_law, dynamic_<param>, dynamic_<param>_stderr,
                 dynamic_ball_mass_kg, dynamic_source, dynamic_quality_json and
                 the dataset dynamic_covariance (attr names)
    /ball        attrs: mass_kg, diameter_m
    /provenance  attrs: package_version, settings_json, fit_quality_json,
                 edits_json (optional: design edits, ``impact whatif``);
                 source_role, source_path, source_sha256
    /modal/replicas, /stringbed/replicas   optional bootstrap replicas
                 (:mod:`modalid.model.replicas`, docs/uncertainty.rst)

Every dataset carries a ``units`` attribute ("1" when dimensionless, "none"
for text).  Files are written to a temporary file in the destination folder and
renamed, so a crash never leaves a partial file and the previous file survives.
Any group may be absent in a partial file (``modalid fit`` writes /modal only);
the reader's ``require`` names the groups a caller needs.
"""
from __future__ import annotations

import datetime as _dt
import getpass
import json
from pathlib import Path

import h5py
import numpy as np

from modalid import __version__
from modalid.data import (OPTIONAL_PROPERTIES, PROPERTY_FIELDS, Ball, DynamicLaw, ModalModel, Properties,
                          Provenance, RacketModel, Source, StringBed)
from modalid.errors import SchemaError, ToolkitError, ValidationError
from modalid.physics.laws import DAMPINGS, LAWS
from modalid.units import unit_of
from modalid.hdf5 import new_file, open_hdf5, schema_file, schema_of, schema_version_of  # noqa: F401  (re-exported)
from modalid.model.checks import check_model
from modalid.model.replicas import (read_modal_replicas, read_stringbed_replicas, write_modal_replicas, write_stringbed_replicas)

SCHEMA = "racket-model"
SCHEMA_VERSION = 2
#: the oldest version this reader reads
OLDEST_SCHEMA_VERSION = 1
#: prefix of the dynamic string-bed law's attributes in /stringbed (schema version 2)
DYNAMIC_PREFIX = "dynamic_"
GROUPS = ("properties", "modal", "stringbed", "ball", "provenance")
_TEXT = h5py.string_dtype("utf-8")


def now_utc() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()


def _created_by() -> str:
    try:
        user = getpass.getuser()
    except Exception:  # pragma: no cover - no user database
        user = "unknown"
    return f"modalid {__version__} ({user})"


# --------------------------------------------------------------------------- writing

def _dataset(group, name, data, unit=None):
    arr = np.asarray(data)
    if arr.dtype.kind in "OUS":
        ds = group.create_dataset(name, data=np.array([str(s) for s in arr.ravel()], dtype=object).reshape(arr.shape),
                                  dtype=_TEXT)
        ds.attrs["units"] = "none" if unit is None else unit
    else:
        ds = group.create_dataset(name, data=arr)
        ds.attrs["units"] = unit_of(name) if unit is None else unit
    return ds


def _write_properties(g, p: Properties):
    g.attrs["name"] = p.name
    for f in PROPERTY_FIELDS:
        v = getattr(p, f)
        if v is not None:
            g.attrs[f] = float(v)


def _write_modal(g, m: ModalModel):
    _dataset(g, "natural_frequency_hz", m.natural_frequency_hz)
    _dataset(g, "damping_ratio", m.damping_ratio)
    _dataset(g, "point_id", np.array(m.point_id, dtype=object))
    _dataset(g, "point_xy_m", m.point_xy_m)
    _dataset(g, "point_region", np.array(m.point_region, dtype=object))
    _dataset(g, "mode_shape", m.mode_shape, unit="1/sqrt(kg)" if m.mass_normalised else "arbitrary")
    g.attrs["mass_normalised"] = bool(m.mass_normalised)
    g.attrs["measured_direction"] = str(m.measured_direction)
    if m.extras:
        e = g.create_group("extras")
        for name, (arr, unit) in m.extras.items():
            _dataset(e, name, arr, unit=unit)


def _write_stringbed(g, s: StringBed):
    g.attrs["law"] = s.law
    for k, v in s.params.items():
        g.attrs[k] = v
    for k in ("e_bg_model", "e_bg_intercept", "e_bg_slope_s_per_m", "speed_min_m_per_s", "speed_max_m_per_s",
              "ball_mass_kg", "source"):
        g.attrs[k] = getattr(s, k)
    for k, v in s.standard_errors.items():
        g.attrs[f"{k}_stderr"] = v
    if s.covariance is not None:
        ds = _dataset(g, "covariance", s.covariance, unit="products of the parameters' units")
        ds.attrs["names"] = json.dumps(list(s.covariance_names))
    if s.ball_law is not None:
        g.attrs["ball_law"] = s.ball_law
        for k, v in s.ball_params.items():
            g.attrs[f"ball_{k}"] = v
    if s.tests:
        t = g.create_group("tests")
        for k, v in s.tests.items():
            _dataset(t, k, v)
    if s.dynamic is not None:
        _write_dynamic(g, s.dynamic)


def _write_dynamic(g, d: DynamicLaw):
    P = DYNAMIC_PREFIX
    g.attrs[P + "elastic_law"] = d.elastic_law
    g.attrs[P + "damping_law"] = d.damping_law
    for k, v in d.params.items():
        g.attrs[P + k] = v
    for k, v in d.standard_errors.items():
        g.attrs[f"{P}{k}_stderr"] = v
    g.attrs[P + "ball_mass_kg"] = d.ball_mass_kg
    g.attrs[P + "source"] = d.source
    g.attrs[P + "quality_json"] = json.dumps(d.quality, sort_keys=True)
    if d.covariance is not None:
        ds = _dataset(g, P + "covariance", d.covariance, unit="products of the parameters' units")
        ds.attrs["names"] = json.dumps(list(d.covariance_names))


def _write_provenance(g, p: Provenance):
    g.attrs["package_version"] = p.package_version or __version__
    g.attrs["settings_json"] = json.dumps(p.settings, sort_keys=True, default=str)
    g.attrs["fit_quality_json"] = json.dumps(p.fit_quality, sort_keys=True, default=str)
    if p.edits:
        g.attrs["edits_json"] = json.dumps(list(p.edits), sort_keys=True, default=str)
    _dataset(g, "source_role", np.array([s.role for s in p.sources], dtype=object))
    _dataset(g, "source_path", np.array([s.path for s in p.sources], dtype=object))
    _dataset(g, "source_sha256", np.array([s.sha256 for s in p.sources], dtype=object))


def _write_replicas(f, model: RacketModel):
    """The optional bootstrap replicas (/modal/replicas, /stringbed/replicas; docs/uncertainty.rst)."""
    if model.modal_replicas is not None:
        model.modal_replicas.check_against(model.modal)
        write_modal_replicas(f["modal"], model.modal_replicas, model.modal.mass_normalised)
    if model.stringbed_replicas is not None:
        model.stringbed_replicas.check_against(model.stringbed)
        write_stringbed_replicas(f["stringbed"], model.stringbed_replicas)


def write_model(path, model: RacketModel) -> Path:
    """Write ``model`` to ``path`` atomically (temporary file + rename).

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    with schema_file(path, SCHEMA, SCHEMA_VERSION) as f:
        f.attrs["name"] = model.name
        f.attrs["created_utc"] = model.created_utc or now_utc()
        f.attrs["created_by"] = model.created_by or _created_by()
        if model.properties is not None:
            _write_properties(f.create_group("properties"), model.properties)
        if model.modal is not None:
            _write_modal(f.create_group("modal"), model.modal)
        if model.stringbed is not None:
            _write_stringbed(f.create_group("stringbed"), model.stringbed)
        _write_replicas(f, model)
        if model.ball is not None:
            b = f.create_group("ball")
            b.attrs["mass_kg"] = model.ball.mass_kg
            b.attrs["diameter_m"] = model.ball.diameter_m
        _write_provenance(f.create_group("provenance"), model.provenance)
    return path


# --------------------------------------------------------------------------- reading

def _text(ds):
    return tuple(s.decode() if isinstance(s, bytes) else str(s) for s in ds[()].ravel())


def _attr(g, name, path, required=True, default=None):
    if name in g.attrs:
        v = g.attrs[name]
        if isinstance(v, bytes):
            v = v.decode()
        if isinstance(v, np.generic):
            v = v.item()
        return v
    if required:
        raise SchemaError(f"missing attribute '{name}'", file=path, place=f"group {g.name}")
    return default


def _read_properties(g, path, name):
    kw = {f: _attr(g, f, path, required=f not in OPTIONAL_PROPERTIES) for f in PROPERTY_FIELDS}
    return Properties(name=_attr(g, "name", path, required=False, default=name), **kw)


def _read_modal(g, path):
    need = ("natural_frequency_hz", "damping_ratio", "point_id", "point_xy_m", "point_region", "mode_shape")
    for n in need:
        if n not in g:
            raise SchemaError(f"missing dataset '{n}'", file=path, place="group /modal")
    extras = {}
    if "extras" in g:
        for k, ds in g["extras"].items():
            data = _text(ds) if ds.dtype.kind == "O" else ds[()]
            extras[k] = (np.array(data), ds.attrs.get("units", "1"))
    return ModalModel(natural_frequency_hz=g["natural_frequency_hz"][()], damping_ratio=g["damping_ratio"][()],
                      point_id=_text(g["point_id"]), point_xy_m=g["point_xy_m"][()],
                      point_region=_text(g["point_region"]), mode_shape=g["mode_shape"][()],
                      mass_normalised=bool(_attr(g, "mass_normalised", path, required=False, default=True)),
                      extras=extras,
                      measured_direction=str(_attr(g, "measured_direction", path, required=False, default="none")))


def _read_stringbed(g, path):
    law = _attr(g, "law", path)
    if law not in LAWS:
        raise SchemaError(f"unknown law {law!r}; known: {', '.join(LAWS)}", file=path, place="group /stringbed")
    params = {p: _attr(g, p, path) for p in LAWS[law].params}
    kw = {k: _attr(g, k, path) for k in ("e_bg_model", "e_bg_intercept", "e_bg_slope_s_per_m",
                                          "speed_min_m_per_s", "speed_max_m_per_s", "ball_mass_kg")}
    se = {k[:-7]: float(v) for k, v in g.attrs.items() if k.endswith("_stderr") and not k.startswith(DYNAMIC_PREFIX)}
    cov, names = None, ()
    if "covariance" in g:
        cov = g["covariance"][()]
        names = tuple(json.loads(g["covariance"].attrs.get("names", "[]")))
    ball_law = _attr(g, "ball_law", path, required=False)
    ball_params = {}
    if ball_law is not None:
        if ball_law not in LAWS:
            raise SchemaError(f"unknown ball law {ball_law!r}", file=path, place="group /stringbed")
        ball_params = {p: _attr(g, f"ball_{p}", path) for p in LAWS[ball_law].params}
    tests = {k: ds[()] for k, ds in g["tests"].items()} if "tests" in g else {}
    dynamic = _read_dynamic(g, path) if DYNAMIC_PREFIX + "elastic_law" in g.attrs else None
    return StringBed(law=law, params=params, standard_errors=se, covariance=cov, covariance_names=names,
                     ball_law=ball_law, ball_params=ball_params, tests=tests, dynamic=dynamic,
                     source=_attr(g, "source", path, required=False, default="fit"), **kw)


def _read_dynamic(g, path):
    P = DYNAMIC_PREFIX
    el, dm = _attr(g, P + "elastic_law", path), _attr(g, P + "damping_law", path)
    if el not in LAWS:
        raise SchemaError(f"unknown dynamic restoring-force law {el!r}; known: {', '.join(LAWS)}", file=path,
                          place="group /stringbed")
    if dm not in DAMPINGS:
        raise SchemaError(f"unknown hysteresis law {dm!r}; known: {', '.join(DAMPINGS)}", file=path,
                          place="group /stringbed")
    ep = {k: _attr(g, P + k, path) for k in LAWS[el].params}
    dp = {k: _attr(g, P + k, path) for k in DAMPINGS[dm].params}
    se = {k[len(P):-7]: float(v) for k, v in g.attrs.items() if k.startswith(P) and k.endswith("_stderr")}
    cov, names = None, ()
    if P + "covariance" in g:
        cov = g[P + "covariance"][()]
        names = tuple(json.loads(g[P + "covariance"].attrs.get("names", "[]")))
    return DynamicLaw(elastic_law=el, elastic_params=ep, damping_law=dm, damping_params=dp,
                      ball_mass_kg=_attr(g, P + "ball_mass_kg", path), standard_errors=se, covariance=cov,
                      covariance_names=names, source=_attr(g, P + "source", path, required=False, default="fit"),
                      quality=json.loads(_attr(g, P + "quality_json", path, required=False, default="{}")))


def _read_provenance(g, path):
    def col(n):
        return _text(g[n]) if n in g else ()
    roles, paths, shas = col("source_role"), col("source_path"), col("source_sha256")
    sources = tuple(Source(r, p, s) for r, p, s in zip(roles, paths, shas))
    return Provenance(sources=sources,
                      settings=json.loads(_attr(g, "settings_json", path, required=False, default="{}")),
                      package_version=_attr(g, "package_version", path, required=False, default=""),
                      fit_quality=json.loads(_attr(g, "fit_quality_json", path, required=False, default="{}")),
                      edits=json.loads(_attr(g, "edits_json", path, required=False, default="[]")))


def read_model(path, require=("properties", "stringbed")) -> RacketModel:
    """Read a racket model file.

    Parameters
    ----------
    path : str or Path
    require : sequence of str
        Groups that must be present (any of ``properties``, ``modal``,
        ``stringbed``); an absent optional group reads as None.

    Raises
    ------
    SchemaError
        Not an HDF5 file, truncated, wrong ``schema``, a ``schema_version``
        newer than this toolkit reads, a missing required group or field.
    """
    path = Path(path)
    f = open_hdf5(path)
    with f:
        schema = schema_of(f)
        if schema != SCHEMA:
            hint = " (an FRF set: give it to 'modalid fit')" if schema == "frf-set" else ""
            if schema is None:
                raise SchemaError(f"an HDF5 file without a 'schema' attribute, not a racket model of this toolkit "
                                  f"(expected schema {SCHEMA!r}: write one with 'modalid build')", file=path,
                                  place="attribute 'schema'")
            raise SchemaError(f"schema is {schema!r}, expected {SCHEMA!r}{hint}", file=path, place="attribute 'schema'")
        schema_version_of(f, path, SCHEMA_VERSION)
        missing = [g for g in require if g not in f]
        if missing:
            hints = {"stringbed": " (add one with 'modalid stringbed --default -o SB.h5' and "
                                  "'modalid build PROPERTIES.toml --stringbed SB.h5 -o RACKET.h5')",
                     "modal": " (fit one with 'modalid fit')",
                     "properties": " (build with 'modalid build PROPERTIES.toml')"}
            raise SchemaError(f"missing required group(s) {', '.join('/' + m for m in missing)}"
                              + "".join(hints.get(m, "") for m in missing), file=path)
        name = _attr(f, "name", path, required=False, default=path.stem)
        try:
            props = _read_properties(f["properties"], path, name) if "properties" in f else None
            modal = _read_modal(f["modal"], path) if "modal" in f else None
            sb = _read_stringbed(f["stringbed"], path) if "stringbed" in f else None
            if "ball" in f:
                ball = Ball(mass_kg=_attr(f["ball"], "mass_kg", path), diameter_m=_attr(f["ball"], "diameter_m", path))
            else:
                ball = Ball()
            prov = _read_provenance(f["provenance"], path) if "provenance" in f else Provenance()
            modal_reps, sb_reps = _read_replicas(f, path, modal, sb)
        except ValidationError as exc:
            raise SchemaError(exc.problem, file=path, place=exc.place) from None
        except ToolkitError:
            raise
        except (KeyError, OSError, ValueError, TypeError, RuntimeError, AttributeError) as exc:
            raise SchemaError(f"unreadable content ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__}; "
                              f"a corrupted file or a link that leads nowhere?)", file=path) from None
        model = RacketModel(name=name, properties=props, modal=modal, stringbed=sb, ball=ball, provenance=prov,
                            created_utc=_attr(f, "created_utc", path, required=False, default=""),
                            created_by=_attr(f, "created_by", path, required=False, default=""),
                            modal_replicas=modal_reps, stringbed_replicas=sb_reps)
    check_model(model, file=path, error=SchemaError)     # what no racket can be (docs/ranges.rst)
    return model


def _read_replicas(f, path, modal, sb):
    """The optional /modal/replicas and /stringbed/replicas, checked against their groups."""
    mr = read_modal_replicas(f["modal"], path) if modal is not None else None
    sr = read_stringbed_replicas(f["stringbed"], path) if sb is not None else None
    for reps, group in ((mr, modal), (sr, sb)):
        if reps is not None:
            try:
                reps.check_against(group)
            except ValidationError as exc:
                raise SchemaError(exc.problem, file=path, place=exc.place) from None
    return mr, sr
