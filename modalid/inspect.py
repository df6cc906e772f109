"""``modalid inspect``: a summary of any lab file, without fitting anything.

UFF: datasets and their counts (used / skipped), function types, nodes and
directions of the 58 records (one axis, mixed or rotations), abscissa ranges, units (164).  CSV: hammer time
records (the :mod:`modalid.io.timecsv` layout), a points table, or any other
table (columns, rows, ranges).  HDF5: an FRF set or a racket model file.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from modalid.errors import InputError, PhysicsWarning
from modalid.io.formats import UFF_SUFFIXES, detect
from modalid.hdf5 import open_hdf5, schema_of
from modalid.inputs import input_file
from modalid.io.frf_set import describe_frf_file
from modalid.io.points import read_points
from modalid.io.table import read_table
from modalid.io.timecsv import _header, read_time_csv
from modalid.io.tomlfile import load_toml
from modalid.io.uff import (FUNC_TYPES, SPEC_TYPES, USED_TYPES, _decode_label, iter_datasets, open_uff, read_nodes, read_units)
from modalid.model.properties import read_properties
from modalid.model.show import describe_properties
from modalid.pipeline.campaign import read_campaign


def inspect_uff(path) -> list[str]:
    """Lines describing a UFF file (headers only for dataset 58)."""
    index = open_uff(path)
    units = read_units(index)
    counts = index.counts()
    lines = [f"{index.path}: universal file, {int(index.types.size)} dataset(s)"]
    for t, n in counts.items():
        lines.append(f"  dataset {t}: {n}" + ("" if t in USED_TYPES else "  (skipped: not used by the toolkit)"))
    lines.append(f"  units: {units.description}")
    nodes = read_nodes(index, units)
    if nodes:
        xyz = np.array(list(nodes.values()))
        lines.append(f"  nodes: {len(nodes)} (x {xyz[:, 0].min():.4g}..{xyz[:, 0].max():.4g} m, "
                     f"y {xyz[:, 1].min():.4g}..{xyz[:, 1].max():.4g} m)")
    if 58 in counts:
        groups: dict = {}
        for i, d in iter_datasets(index, (58,), header_only=True):
            ft = int(d.get("func_type", 0) or 0)
            spec = int(d.get("ordinate_spec_data_type", 0) or 0)
            key = (ft, spec, _decode_label(d.get("ordinate_axis_units_lab")))
            g = groups.setdefault(key, {"n": 0, "rsp": set(), "ref": set(), "lo": np.inf, "hi": -np.inf,
                                        "pts": set(), "lc": set(), "binary": set()})
            g["n"] += 1
            g["rsp"].add(f"{int(d.get('rsp_node', 0) or 0)}:{int(d.get('rsp_dir', 0) or 0)}")
            g["ref"].add(f"{int(d.get('ref_node', 0) or 0)}:{int(d.get('ref_dir', 0) or 0)}")
            g["lc"].add(int(d.get("load_case_id", 0) or 0))
            g["binary"].add("58b" if d.get("binary") else "58")
            n = int(d.get("num_pts", 0) or 0)
            g["pts"].add(n)
            x0, dx = float(d.get("abscissa_min", 0.0) or 0.0), float(d.get("abscissa_inc", 0.0) or 0.0)
            g["lo"] = min(g["lo"], x0)
            g["hi"] = max(g["hi"], x0 + dx * max(n - 1, 0))
        for (ft, spec, lab), g in groups.items():
            unit = "s" if ft == 1 else "Hz" if ft in (2, 3, 4, 5, 6, 9, 12) else ""
            note = ""
            if ft == 9:
                note = "  (a PSD, not an FRF: not used)"
            elif ft not in (1, 4, 6):
                note = "  (not used by the toolkit)"
            lines.append(f"  {g['n']} x {'/'.join(sorted(g['binary']))} function type {ft} ({FUNC_TYPES.get(ft, '?')}), "
                         f"ordinate type {spec} ({SPEC_TYPES.get(spec, '?')}), unit '{lab}'{note}")
            dirs = sorted({int(v.split(":")[1]) for v in g["rsp"] | g["ref"]} - {0})
            rot = [v for v in dirs if abs(v) > 3]
            axes = sorted({abs(v) for v in dirs if abs(v) <= 3})
            note = ""
            if ft in (1, 4) and rot:
                note = f"  (directions {rot} are rotations: refused by 'modalid frf')"
            elif ft in (1, 4) and len(axes) > 1:
                note = f"  (directions {dirs} mix axes: refused by 'modalid frf', one axis a test)"
            elif ft in (1, 4) and axes:
                note = f"  (measured along {'xyz'[axes[0] - 1]})"
            lines.append(f"      response node:dir {_few(g['rsp'])}; reference node:dir {_few(g['ref'])}; "
                         f"load cases {_few(g['lc'])}" + note)
            lines.append(f"      {_few(g['pts'])} points, abscissa {g['lo']:.6g}..{g['hi']:.6g} {unit}")
    return lines


def _few(values, k=8) -> str:
    v = sorted(values, key=lambda s: (str(s).split(":")[0].lstrip("-").isdigit() is False, _num(s)))
    text = ", ".join(str(x) for x in v[:k])
    return text + (f", ... ({len(v)} in all)" if len(v) > k else "")


def _num(s):
    try:
        return float(str(s).split(":")[0])
    except ValueError:
        return 0.0


def inspect_csv(path) -> list[str]:
    cols = _header(Path(path))
    if "force_n" in cols and "time_s" in cols:
        hits = read_time_csv(path)
        pts = list(dict.fromkeys(h.input_point_id for h in hits))
        h0 = hits[0]
        return [f"{path}: hammer time records (CSV), {len(hits)} hit(s) at {len(pts)} point(s)",
                f"  points hit: {_few(pts)}",
                f"  sensors ({h0.response_kind}): {_few(h0.output_point_id)}",
                f"  {h0.n_samples} samples at {h0.sample_rate_hz:g} Hz ({h0.duration_s:.4g} s a record)"]
    if cols[:1] == ["point"] and {"x_m", "y_m", "region"} <= set(cols):
        p = read_points(path)
        reg = {r: p.point_region.count(r) for r in set(p.point_region)}
        return [f"{path}: points table, {len(p.point_id)} point(s) ({', '.join(f'{n} {r}' for r, n in reg.items())}), "
                f"x {p.point_xy_m[:, 0].min():.4g}..{p.point_xy_m[:, 0].max():.4g} m, "
                f"y {p.point_xy_m[:, 1].min():.4g}..{p.point_xy_m[:, 1].max():.4g} m"]
    kinds = {   # lab tables of docs/formats.rst, recognised by their columns
        "rebound tests (free racket)": (("x_m", "y_m", "inbound_speed_m_per_s", "rebound_speed_m_per_s"), (), ()),
        "COR tests (ball on the clamped string bed)": (("inbound_speed_m_per_s", "rebound_speed_m_per_s"),
                                                       ("contact_time_s", "peak_force_n"), ()),
        "static load-deflection tests": (("force_n", "deflection_m", "specimen"), (), ("specimen",)),
        "impact points": (("x_m", "y_m"), (), ()),
    }
    for kind, (req, opt, text) in kinds.items():
        if set(req) <= set(cols):
            t = read_table(path, required=req, optional=opt, text=text)
            lines = [f"{path}: {kind}, {len(t)} row(s)"]
            for c in list(req) + [o for o in opt if o in t]:
                if c in text:
                    vals, counts = np.unique(t[c].astype(str), return_counts=True)
                    lines.append(f"  {c}: " + ", ".join(f"{v} ({n})" for v, n in zip(vals, counts)))
                    continue
                v = t[c][np.isfinite(t[c])]
                lines.append(f"  {c}: {v.min():.6g}..{v.max():.6g}" + (f" ({v.size} given)" if v.size < len(t) else "")
                             if v.size else f"  {c}: none given")
            return lines
    t = read_table(path, required=(), optional=())
    return [f"{path}: CSV table, {len(t)} row(s), columns {', '.join(cols)} (not a table kind the toolkit reads)"]


def inspect_toml(path) -> list[str]:
    """Summary of a properties TOML or a campaign.toml."""
    data = load_toml(path)
    if "frf" in data or "fit" in data or "stringbed" in data:
        if Path(path).name == "campaign.toml":
            read_campaign(Path(path).parent)          # every field checked
        return [f"{path}: campaign of racket {data.get('name', '(named in its properties)')}"] + \
               [f"  {k}: {v}" for k, v in sorted(data.items()) if not isinstance(v, dict)] + \
               [f"  [{k}] " + ", ".join(f"{kk} = {vv}" for kk, vv in v.items()) for k, v in sorted(data.items())
                if isinstance(v, dict)]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)   # describe_properties prints it as a line
        p = read_properties(path)
    return [f"{path}: physical properties of racket {p.name!r}"] + describe_properties(p)


def inspect_file(path) -> list[str]:
    """Summary lines of a lab file (UFF, CSV, HDF5) — or a one-line refusal (InputError)."""
    path = input_file(path, "lab file")
    if path.stat().st_size == 0:
        raise InputError("empty file", file=path)
    kind = detect(path)
    if kind == "frf-set":
        return [describe_frf_file(path)]
    if kind == "racket-model":
        return [f"{path}: racket model file (see 'modalid show {path}')"]
    if kind == "hdf5":
        with open_hdf5(path) as f:
            schema = schema_of(f)
        raise InputError(f"HDF5 file with schema {schema!r}: not a toolkit file", file=path)
    if kind == "csv":
        return inspect_csv(path)
    if kind == "toml":
        return inspect_toml(path)
    if kind == "uff":
        try:
            return inspect_uff(path)
        except InputError:
            if path.suffix.lower() in UFF_SUFFIXES:
                raise
    raise InputError("not a lab file the toolkit reads (UFF 58/15/164/2411, CSV, TOML, HDF5 FRF set)", file=path)
