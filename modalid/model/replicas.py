"""The ``/modal/replicas`` and ``/stringbed/replicas`` groups of a racket model file (optional).

Layout (docs/uncertainty.rst, docs/schemas.rst)::

    /modal/replicas      attrs: source ("hits" | "fit-covariance"), refit ("local" | "full"),
                                seed, n_replicas, settings_json
                         natural_frequency_hz (N, n_modes) [Hz], damping_ratio (N, n_modes) [1],
                         mode_shape (N, n_points, n_modes) [1/sqrt(kg)], matched (N, n_modes) int8,
                         mac (N, n_modes) [1], center_natural_frequency_hz (n_modes) [Hz],
                         center_damping_ratio (n_modes) [1]; NaN where a replica missed a mode
    /stringbed/replicas  attrs: source ("tests"), seed, n_replicas, names_json, settings_json
                         failed (N) int8; one dataset (N) per fitted number, named by its
                         dotted path in the StringBed (``params.alpha_n``, ``e_bg_intercept``,
                         ``ball_params.beta_per_m``, ``dynamic.elastic_params.alpha_n``, ...)

A reader that does not know these groups ignores them (they are optional
content of schema version 1 and 2 files).
"""
from __future__ import annotations

import json

import numpy as np

from modalid.errors import SchemaError, ValidationError
from modalid.data.replicas import ModalReplicas, StringBedReplicas
from modalid.units import unit_of

GROUP = "replicas"


def _ds(g, name, data, unit):
    ds = g.create_dataset(name, data=np.asarray(data))
    ds.attrs["units"] = unit
    return ds


def write_modal_replicas(modal_group, reps: ModalReplicas, mass_normalised: bool = True) -> None:
    """Write ``reps`` as ``replicas`` in the /modal group ``modal_group``."""
    g = modal_group.create_group(GROUP)
    g.attrs["source"] = reps.source
    g.attrs["refit"] = reps.refit
    g.attrs["seed"] = int(reps.seed)
    g.attrs["n_replicas"] = int(reps.n_replicas)
    g.attrs["settings_json"] = json.dumps(reps.settings, sort_keys=True, default=str)
    _ds(g, "natural_frequency_hz", reps.natural_frequency_hz, "Hz")
    _ds(g, "damping_ratio", reps.damping_ratio, "1")
    _ds(g, "mode_shape", reps.mode_shape, "1/sqrt(kg)" if mass_normalised else "arbitrary")
    _ds(g, "matched", reps.matched.astype(np.int8), "1")
    _ds(g, "mac", reps.mac, "1")
    _ds(g, "center_natural_frequency_hz", reps.center_natural_frequency_hz, "Hz")
    _ds(g, "center_damping_ratio", reps.center_damping_ratio, "1")


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def read_modal_replicas(modal_group, path) -> ModalReplicas | None:
    """The replicas in a /modal group, or None when it has none."""
    if GROUP not in modal_group:
        return None
    g = modal_group[GROUP]
    try:
        return ModalReplicas(natural_frequency_hz=g["natural_frequency_hz"][()], damping_ratio=g["damping_ratio"][()],
                             mode_shape=g["mode_shape"][()], matched=g["matched"][()].astype(bool), mac=g["mac"][()],
                             center_natural_frequency_hz=g["center_natural_frequency_hz"][()],
                             center_damping_ratio=g["center_damping_ratio"][()],
                             source=_text(g.attrs.get("source", "hits")), refit=_text(g.attrs.get("refit", "local")),
                             seed=int(g.attrs.get("seed", 0)),
                             settings=json.loads(_text(g.attrs.get("settings_json", "{}"))))
    except KeyError as exc:
        raise SchemaError(f"incomplete replicas ({exc})", file=path, place="group /modal/replicas") from None
    except ValidationError as exc:
        raise SchemaError(exc.problem, file=path, place=f"group /modal/replicas: {exc.place}") from None


def write_stringbed_replicas(sb_group, reps: StringBedReplicas) -> None:
    """Write ``reps`` as ``replicas`` in the /stringbed group ``sb_group``."""
    g = sb_group.create_group(GROUP)
    g.attrs["source"] = reps.source
    g.attrs["seed"] = int(reps.seed)
    g.attrs["n_replicas"] = int(reps.n_replicas)
    g.attrs["names_json"] = json.dumps(list(reps.names))
    g.attrs["settings_json"] = json.dumps(reps.settings, sort_keys=True, default=str)
    _ds(g, "failed", reps.failed.astype(np.int8), "1")
    for k, name in enumerate(reps.names):
        _ds(g, name, reps.values[:, k], unit_of(name.rsplit(".", 1)[-1]))


def read_stringbed_replicas(sb_group, path) -> StringBedReplicas | None:
    """The replicas in a /stringbed group, or None when it has none."""
    if GROUP not in sb_group:
        return None
    g = sb_group[GROUP]
    try:
        names = json.loads(_text(g.attrs["names_json"]))
        values = np.column_stack([g[n][()] for n in names]) if names else np.zeros((len(g["failed"][()]), 0))
        return StringBedReplicas(names=tuple(names), values=values, failed=g["failed"][()].astype(bool),
                                 source=_text(g.attrs.get("source", "tests")), seed=int(g.attrs.get("seed", 0)),
                                 settings=json.loads(_text(g.attrs.get("settings_json", "{}"))))
    except KeyError as exc:
        raise SchemaError(f"incomplete replicas ({exc})", file=path, place="group /stringbed/replicas") from None
    except ValidationError as exc:
        raise SchemaError(exc.problem, file=path, place=f"group /stringbed/replicas: {exc.place}") from None
