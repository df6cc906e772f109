"""UFF FRF exports (dataset 58, function type 4) and their coherence (function type 6).

An FRF record's kind comes from its ordinate (numerator) type, 8/11/12 for
receptance/mobility/accelerance, or from its unit label when the type is 0 or 1
(general); its denominator must be a force.  Values are converted to SI with the
numerator and denominator unit labels when the toolkit recognises them, else
with dataset 164 (:mod:`modalid.io.uff_units`).  Re-exported by
:mod:`modalid.io.uff`.
"""
from __future__ import annotations

import warnings

import numpy as np

from modalid.errors import InputError, ValidationError
from modalid.io.uff import (FUNC_TYPES, RESPONSE_TYPES, SPEC_TYPES, UffIndex, Units, _abscissa_factor,
                            Axis, _decode_label, _names_quantity, _no_58_message, _unit_problem,
                            iter_datasets, open_uff, read_nodes, read_units)
from modalid.io.uff_units import FORCE, FREQUENCY_UNITS, is_blank, is_uncalibrated, ratio_of, unit_of
from modalid.io.records import FRF_KIND_OF_RESPONSE, RESPONSE_UNITS
from modalid.data import FrfSet
from modalid.io.points import PointTable, points_from_nodes, read_points


def _frf_factor(d, units: Units, index: UffIndex, i: int):
    """(response kind, factor to SI) of an FRF record (function type 4), or refuse in one line.

    The numerator is the ordinate (type 8/11/12, or a unit label when the type is 0/1);
    the denominator must be a force (type 13 or 9, or 0 with a force or blank label).
    Factor = numerator unit / denominator unit, each from its label when recognised,
    else from dataset 164.
    """
    place = index.place(i)
    spec = int(d.get("ordinate_spec_data_type", 0) or 0)
    den = int(d.get("orddenom_spec_data_type", 0) or 0)
    label = _decode_label(d.get("ordinate_axis_units_lab"))
    dlabel = _decode_label(d.get("orddenom_axis_units_lab"))
    ratio = ratio_of(label)
    q_lab, f_lab = unit_of(label)
    if den not in (0, 9, 13):
        raise InputError(f"denominator type {den} ({SPEC_TYPES.get(den, 'unknown')}): a ratio over "
                         f"{SPEC_TYPES.get(den, 'that quantity')} (a transmissibility or the like) is not an FRF per "
                         "unit force", file=index.path, place=place)
    dq, df_lab = unit_of(dlabel)
    if dq is not None and dq != "force" or is_uncalibrated(dlabel):
        raise InputError(f"denominator unit '{dlabel}' is not a force: not an FRF per unit force",
                         file=index.path, place=place)
    if not (dq == "force" or is_blank(dlabel) or _names_quantity(dlabel, "force")):
        raise InputError(f"denominator unit '{dlabel}' is not a force unit the toolkit knows ({', '.join(FORCE)})",
                         file=index.path, place=place)
    q = RESPONSE_TYPES.get(spec)
    if q is None and spec in (0, 1):
        q = ratio[0] if ratio else q_lab if q_lab in RESPONSE_UNITS else None
    if q is None:
        raise InputError(f"cannot tell the FRF kind: ordinate type {spec} ({SPEC_TYPES.get(spec, 'unknown')}), "
                         f"unit label '{label}' (receptance, mobility and accelerance are displacement, velocity "
                         "and acceleration per force: types 8, 11, 12)", file=index.path, place=place)
    if ratio is not None:
        if ratio[0] != q:
            raise InputError(f"ordinate type {spec} ({q}) but its unit label '{label}' is {ratio[0]} per force",
                             file=index.path, place=place)
        if dq == "force" and abs(df_lab - ratio[2]) > 1e-12 * ratio[2]:
            raise InputError(f"unit label '{label}' and denominator unit '{dlabel}' disagree", file=index.path,
                             place=place)
        return q, ratio[1] / ratio[2]
    if q_lab is not None and q_lab != q:
        raise InputError(f"ordinate type {spec} ({q}) but its unit label '{label}' is a {q_lab} unit",
                         file=index.path, place=place)
    if q_lab is None and not (is_blank(label) or _names_quantity(label, q) or label.lower() in FRF_KINDS_WORDS):
        raise InputError(_unit_problem(q, spec, label), file=index.path, place=place)
    num = f_lab if q_lab is not None else units.to_si((1, 0))
    per = df_lab if dq == "force" else units.to_si((0, 1))
    return q, num / per


FRF_KINDS_WORDS = ("receptance", "mobility", "accelerance", "inertance", "compliance", "frf")


def read_uff_frfs(path, progress=True):
    """Read the FRFs (function type 4) and coherences (function type 6) of a UFF file.

    Returns
    -------
    frequency_hz (n_freq,), frf (n_freq, n_out, n_in) complex in SI, output ids, input ids,
    frf kind, nodes dict, units description, coherence (same shape; None when the file has none)

    Notes
    -----
    Directions 1, 2, 3 (+x, +y, +z) and 0 (not given) are taken as they are, a
    negative direction flips the sign (of the response and of the excitation:
    H(-x, +x) = -H(+x, +x)); records along two axes and rotations are refused.
    The axis is given by :func:`read_uff_frf_set` as ``measured_direction``.  A
    coherence record (function type 6) belongs to the FRF of the same response
    and reference nodes.
    """
    return _read_uff_frfs(path, progress)[:8]


def _read_uff_frfs(path, progress=True):
    """:func:`read_uff_frfs` plus the measured axis ("x", "y", "z" or "none") as a ninth item."""
    index = open_uff(path)
    units = read_units(index)
    if 58 not in index.counts():
        raise InputError(_no_58_message(index), file=index.path)
    nodes = read_nodes(index, units)
    axis = Axis(index)
    frfs: dict = {}
    coh: dict = {}
    first = None
    kind = None
    func_seen: dict = {}
    n_synth = 0
    for i, d in iter_datasets(index, (58,), progress=progress):
        place = index.place(i)
        ft = int(d.get("func_type", 0) or 0)
        if str(d.get("id2", "")).strip() == "modalid synthesised":   # written by modalid export: not measured
            n_synth += 1
            continue
        func_seen[ft] = func_seen.get(ft, 0) + 1
        if ft not in (4, 6):
            continue
        data = np.asarray(d["data"])
        ff = _abscissa_factor(d, FREQUENCY_UNITS, "frequency", index, i)
        x = np.asarray(d["x"], float) * ff
        n_pts = int(d.get("num_pts", data.size) or data.size)
        if data.size != n_pts or x.size != data.size:
            raise InputError(f"holds {data.size} values, its header says {n_pts} (truncated?)",
                             file=index.path, place=place)
        if not np.all(np.isfinite(data)) or not np.all(np.isfinite(x)):
            raise InputError("record holds NaN or infinite values", file=index.path, place=place)
        if first is None:
            if x.size > 1 and not np.all(np.diff(x) > 0):
                raise InputError("frequencies are not increasing (abscissa increment 0?)", file=index.path,
                                 place=place)
            first = (x, place)
        elif x.size != first[0].size or not np.allclose(x, first[0], rtol=1e-6, atol=1e-9):
            f0 = first[0]
            raise InputError(f"frequency axis ({x.size} lines, {x[0]:g}..{x[-1]:g} Hz) differs from the first "
                             f"FRF's ({first[1]}: {f0.size} lines, {f0[0]:g}..{f0[-1]:g} Hz)", file=index.path,
                             place=place)
        rsp, ref = int(d.get("rsp_node", 0) or 0), int(d.get("ref_node", 0) or 0)
        sign = axis.sign(d, "rsp_dir", "response", i) * axis.sign(d, "ref_dir", "reference", i)
        key = (str(rsp), str(ref))
        if ft == 6:
            c = np.real(data).astype(float)
            if np.any(c < -1e-6) or np.any(c > 1 + 1e-6):
                raise InputError(f"coherence outside [0, 1] ({c.min():.3g}..{c.max():.3g})", file=index.path,
                                 place=place)
            if key in coh:
                raise InputError(f"a second coherence for output {rsp} / input {ref}", file=index.path, place=place)
            coh[key] = (np.clip(c, 0.0, 1.0), place)
            continue
        q, factor = _frf_factor(d, units, index, i)
        k = FRF_KIND_OF_RESPONSE[q]
        if kind is None:
            kind = k
        elif k != kind:
            raise InputError(f"{k} among {kind} FRFs; one kind a file", file=index.path, place=place)
        if key in frfs:
            raise InputError(f"a second FRF for output {rsp} / input {ref}", file=index.path, place=place)
        frfs[key] = np.asarray(data, complex) * factor * sign
    if not frfs:
        kinds = ", ".join(f"{n} x function type {t} ({FUNC_TYPES.get(t, 'unknown')})" for t, n in func_seen.items())
        hint = "; a PSD is not an FRF" if 9 in func_seen else ""
        if 1 in func_seen:
            hint += "; time records: turn them into an FRF set with 'modalid frf' first"
        raise InputError(f"no FRFs (function type 4): it holds {kinds}{hint}", file=index.path)
    freq = first[0]
    outs = list(dict.fromkeys(k[0] for k in frfs))     # file order
    ins = list(dict.fromkeys(k[1] for k in frfs))
    H = np.zeros((freq.size, len(outs), len(ins)), complex)
    C = np.ones(H.shape) if coh else None
    for a, o in enumerate(outs):
        for b, r in enumerate(ins):
            if (o, r) not in frfs:
                raise InputError(f"incomplete FRF matrix: no FRF for output {o} / input {r}", file=index.path)
            H[:, a, b] = frfs[(o, r)]
            if C is not None and (o, r) in coh:
                C[:, a, b] = coh[(o, r)][0]
    orphan = [v[1] for k, v in coh.items() if k not in frfs]
    if orphan:
        raise InputError("coherence record without an FRF of the same response and reference nodes",
                         file=index.path, place=orphan[0])
    if n_synth:
        warnings.warn(f"{index.path}: {n_synth} synthesised FRF(s) (modalid export) skipped; the measured ones "
                      "are read", stacklevel=2)
    if coh and len(coh) < len(frfs):
        warnings.warn(f"{index.path}: {len(frfs) - len(coh)} of {len(frfs)} FRFs have no coherence record "
                      "(function type 6); stored as 1", stacklevel=2)
    return freq, H, outs, ins, kind, nodes, units.description, C, axis.name


def read_uff_frf_set(path, points=None, progress=True):
    """Read the FRFs of a UFF file into an :class:`~modalid.data.FrfSet`.

    Parameters
    ----------
    path : str or Path         UFF with datasets 58, function type 4 (and 6: coherence)
    points : PointTable, str or Path, optional
        the point table (a points CSV or a :class:`modalid.io.points.PointTable`);
        without it, nodes of datasets 15/2411 in the file give x, y (region "face").

    Returns
    -------
    FrfSet  estimator "imported", no hit log; coherence 1 where the file has none; the
            records' axis as ``measured_direction``.

    Raises
    ------
    InputError  no FRFs, unknown kind, incomplete matrix, a point without coordinates.
    """
    freq, H, outs, ins, kind, nodes, _, C, direction = _read_uff_frfs(path, progress=progress)
    if points is None:
        table = points_from_nodes(nodes, file=path)
    elif isinstance(points, PointTable):
        table = points
    else:
        table = read_points(points, racket=False)      # any structure: modalid fit; a racket model checks later
    table = table.require(list(dict.fromkeys(outs + ins)), file=path)
    keep = freq > 0
    if not np.all(keep):
        freq, H = freq[keep], H[keep]
        C = None if C is None else C[keep]
    if C is None:
        warnings.warn(f"{path}: no coherence (function type 6) in the file; stored as 1", stacklevel=2)
        C = np.ones(H.shape)
    try:
        return FrfSet(frequency_hz=freq, frf=H, coherence=C, output_point_id=outs, input_point_id=ins,
                      point_id=table.point_id, point_xy_m=table.point_xy_m, point_region=table.point_region,
                      frf_kind=kind, estimator="imported", exponential_window_tau_s=0.0,
                      measured_direction=direction)
    except ValidationError as exc:
        raise InputError(exc.problem, file=path, place=exc.place) from None
