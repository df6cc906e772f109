"""UFF out: a racket model's nodes, mode shapes and FRFs for other modal software.

``modalid export MODEL.h5 -o OUT.uff`` (:mod:`modalid.commands.export`) writes, through
pyuff and :mod:`modalid.outputs` (a temporary file renamed on success):

* dataset **164**: SI units (length 1 m, force 1 N);
* the nodes, dataset **2411** (or **15**): every point of ``/modal`` with its x, y [m] and
  z = 0, node number = the point id (which must be a positive integer);
* one dataset **55** a mode: analysis type 2 (normal mode), data characteristic 2
  (3 DOF translation), specific data type 8 (displacement), the natural frequency [Hz],
  the viscous damping ratio, the modal mass (1 kg for mass-normalised shapes, 0 =
  unknown otherwise) and, per node, the shape (0, 0, phi_ik): the shapes are normal to
  the string plane, +z, mass-normalised [1/sqrt(kg)];
* with an FRF set, the **measured FRFs** as datasets **58** (function type 4; ordinate type
  12 / 11 / 8 for accelerance / mobility / receptance, denominator 13, force;
  response = output point, reference = input point, +z), each followed by its coherence
  (function type 6), and the **synthesised FRFs** of the model's modes at the same
  points and lines (function type 4, ID line 2 ``"modalid synthesised"``, no coherence).

:func:`read_uff_modes` reads datasets 55 back (this toolkit's files and other
analysers'); :func:`modalid.io.uff_frf.read_uff_frfs` reads the measured FRFs back and
skips the synthesised ones.

Precision: dataset 55 is a fixed-width format (E13.5), so frequencies, damping ratios and
shapes keep 6 significant digits; 2411 keeps 17 (E25.16), ASCII 58 12 (E20.11) and 58b
the full double.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modalid.errors import InputError, ValidationError
from modalid.io.uff import (FORCE_TYPE, SPEC_OF_RESPONSE, _node, _record58, _units_set, _write_sets, iter_datasets, open_uff, read_units)
from modalid.io.records import FRF_KIND_OF_RESPONSE, RESPONSE_UNITS
from modalid.synth import synthesize_real

SYNTH_ID = "modalid synthesised"     # ID line 2 of a synthesised FRF record (58)
NODE_DATASETS = (2411, 15)


def _node_numbers(point_id, file=None):
    try:
        return np.array([_node(p) for p in point_id], dtype=int)
    except ValidationError as exc:
        raise InputError(f"{exc.problem} (modalid export writes the point ids as node numbers)",
                         file=file, place="group /modal, dataset 'point_id'") from None


def nodes_set(point_id, point_xy_m, dataset: int = 2411, file=None) -> dict:
    """Dataset 2411 (or 15) of the points: x, y [m] from ``point_xy_m``, z = 0."""
    if dataset not in NODE_DATASETS:
        raise InputError(f"must be one of {', '.join(map(str, NODE_DATASETS))}, got {dataset}",
                         place="option --nodes-dataset")
    nums = _node_numbers(point_id, file)
    xy = np.asarray(point_xy_m, float)
    n = nums.size
    return {"type": int(dataset), "node_nums": nums, "def_cs": np.ones(n, int) if dataset == 2411 else np.zeros(n, int),
            "disp_cs": np.ones(n, int) if dataset == 2411 else np.zeros(n, int), "color": np.ones(n, int),
            "x": xy[:, 0].copy(), "y": xy[:, 1].copy(), "z": np.zeros(n)}


def mode_sets(modal, name: str = "racket", file=None) -> list[dict]:
    """One dataset 55 (normal mode, +z displacement shape) per mode of ``modal``.

    Parameters
    ----------
    modal : modalid.data.ModalModel
    name : str              written in ID line 1
    file : path, optional   named in refusals
    """
    nums = _node_numbers(modal.point_id, file)
    shape = np.asarray(modal.mode_shape, float)
    zeros = np.zeros(nums.size)
    scale = ("mass-normalised shapes [1/sqrt(kg)], modal mass 1 kg" if modal.mass_normalised
             else "shapes of arbitrary scale (no driving point), modal mass unknown")
    out = []
    for k, (f, z) in enumerate(zip(modal.natural_frequency_hz, modal.damping_ratio)):
        out.append({"type": 55, "id1": f"{name}: mode {k + 1}"[:80],
                    "id2": f"f = {f:.6g} Hz, damping ratio {z:.6g}"[:80],
                    "id3": scale[:80], "id4": "direction +z, normal to the string plane; SI units",
                    "id5": "modalid export", "model_type": 1, "analysis_type": 2, "data_ch": 2,
                    "spec_data_type": 8, "data_type": 2, "n_data_per_node": 3, "load_case": 1, "mode_n": k + 1,
                    "freq": float(f), "modal_m": 1.0 if modal.mass_normalised else 0.0,
                    "modal_damp_vis": float(z), "modal_damp_his": 0.0, "node_nums": nums,
                    "r1": zeros, "r2": zeros, "r3": shape[:, k].copy()})
    return out


def _check_axis(frequency_hz):
    f = np.asarray(frequency_hz, float)
    df = np.diff(f)
    if f.size < 2 or not np.allclose(df, df[0], rtol=1e-9, atol=0):
        raise ValidationError("UFF 58 FRFs are written on an evenly spaced frequency axis",
                              place="field 'frequency_hz'")
    return f, float(df[0])


def frf_sets(frf_set, frf=None, synthesised: bool = False, coherence: bool = True, binary: bool = False):
    """Datasets 58 of the FRFs of ``frf_set`` (or of ``frf``, same shape: synthesised ones)."""
    f, df = _check_axis(frf_set.frequency_hz)
    response = {v: k for k, v in FRF_KIND_OF_RESPONSE.items()}[frf_set.frf_kind]
    spec = SPEC_OF_RESPONSE[response]
    H = np.asarray(frf_set.frf if frf is None else frf, complex)
    what = "synthesised" if synthesised else f"measured ({frf_set.estimator})"
    for j, pin in enumerate(frf_set.input_point_id):
        for i, pout in enumerate(frf_set.output_point_id):
            common = dict(x_min=f[0], dx=df, rsp_node=_node(pout), ref_node=_node(pin), load_case_id=0,
                          binary=binary, x_spec=18, x_label="Frequency", x_unit="Hz")
            rec = _record58(data=H[:, i, j], func_type=4, spec=spec, id1=f"{frf_set.frf_kind} {pout}/{pin} {what}",
                            denom_spec=FORCE_TYPE, kind_exps=(1, 0), denom_exps=(0, 1),
                            y_label=response.capitalize(), y_unit=RESPONSE_UNITS[response], **common)
            if synthesised:
                rec["id2"] = SYNTH_ID
            yield rec
            if coherence and not synthesised:
                yield _record58(data=np.asarray(frf_set.coherence[:, i, j], float), func_type=6, spec=0,
                                id1=f"coherence {pout}/{pin}", y_label="Coherence", y_unit="NONE", **common)


def synthesised_frfs(modal, frf_set, file=None) -> np.ndarray:
    """The model's FRFs at the FRF set's points and lines, in its kind (no residual terms)."""
    index = {p: k for k, p in enumerate(modal.point_id)}
    missing = [p for p in list(frf_set.output_point_id) + list(frf_set.input_point_id) if p not in index]
    if missing:
        raise InputError(f"point {missing[0]} of the FRF set is not a point of the model's /modal group, so its "
                         f"FRFs cannot be synthesised (give the FRF set the model was fitted from, or --no-synth)",
                         file=file, place="group /modal")
    shape = np.asarray(modal.mode_shape, float)
    out = shape[[index[p] for p in frf_set.output_point_id]]
    inp = shape[[index[p] for p in frf_set.input_point_id]]
    return synthesize_real(frf_set.frequency_hz, modal.natural_frequency_hz, modal.damping_ratio, out, inp,
                           kind=frf_set.frf_kind)


@dataclass(frozen=True)
class ExportPlan:
    """What :func:`export_uff` writes (counts of datasets), for the command's summary."""

    path: Path
    nodes: int = 0
    modes: int = 0
    measured: int = 0
    synthesised: int = 0


def export_uff(path, model, *, frf_set=None, nodes: bool = True, modes: bool = True, synthesised: bool = True,
               coherence: bool = True, nodes_dataset: int = 2411, binary: bool = False, model_file=None,
               frf_file=None) -> ExportPlan:
    """Write a racket model (and optionally an FRF set) as one UFF file.

    Parameters
    ----------
    path : str or Path                  the UFF file, written atomically
    model : modalid.data.RacketModel    needs a ``/modal`` group for nodes, modes and synthesised FRFs
    frf_set : modalid.data.FrfSet, optional
        measured FRFs to write (and to synthesise at)
    nodes, modes, synthesised, coherence : bool
        what to include
    nodes_dataset : 2411 or 15
    binary : bool                       58b (binary) instead of ASCII 58 for the FRFs
    model_file, frf_file : path, optional   named in refusals

    Returns
    -------
    ExportPlan

    Raises
    ------
    InputError  nothing to write, a model without /modal where nodes/modes are asked for,
                point ids that are not positive integers, FRF points not in the model.
    """
    modal = model.modal
    need_modal = nodes or modes or (synthesised and frf_set is not None)
    if need_modal and (modal is None or modal.n_modes == 0):
        raise InputError("has no /modal group (no nodes or modes to export); fit one with 'modalid fit', or "
                         "export only the measured FRFs with --frf FRF.h5 --no-nodes --no-modes --no-synth",
                         file=model_file)
    sets, plan = [_units_set()], {"nodes": 0, "modes": 0, "measured": 0, "synthesised": 0}
    if nodes:
        sets.append(nodes_set(modal.point_id, modal.point_xy_m, nodes_dataset, model_file))
        plan["nodes"] = len(modal.point_id)
    elif frf_set is not None:
        sets.append(nodes_set(frf_set.point_id, frf_set.point_xy_m, nodes_dataset, frf_file))
    if modes:
        sets += mode_sets(modal, model.name, model_file)
        plan["modes"] = modal.n_modes
    groups = []
    if frf_set is not None:
        try:
            _check_axis(frf_set.frequency_hz)
        except ValidationError as exc:
            raise InputError(exc.problem, file=frf_file, place="dataset 'frequency_hz'") from None
        groups.append(frf_sets(frf_set, coherence=coherence, binary=binary))
        plan["measured"] = frf_set.frf.shape[1] * frf_set.frf.shape[2]
        if synthesised:
            H = synthesised_frfs(modal, frf_set, model_file)
            groups.append(frf_sets(frf_set, frf=H, synthesised=True, binary=binary))
            plan["synthesised"] = plan["measured"]
    if len(sets) == 1 and not groups:
        raise InputError("nothing to export: every part is switched off", place="options")

    def everything():
        yield from sets
        for g in groups:
            yield from g

    total = len(sets) + plan["measured"] * (1 + bool(coherence)) + plan["synthesised"]
    _write_sets(path, everything(), total)
    return ExportPlan(path=Path(path), **plan)


# --------------------------------------------------------------------------- reading 55


@dataclass(frozen=True, eq=False)
class UffModes:
    """Mode shapes of datasets 55 (normal modes; complex modes of first or second order).

    Attributes
    ----------
    node_id : tuple of str (n_nodes,)
    natural_frequency_hz : ndarray (n_modes,)   [Hz]
    damping_ratio : ndarray (n_modes,)          viscous damping ratio [-] (0 when not given)
    modal_mass_kg : ndarray (n_modes,)          [kg] (0 = not given; always 0 for complex modes)
    shape_xyz : ndarray (n_nodes, n_modes, 3)   translations x, y, z, in SI (dataset 164);
                                                complex when the file holds complex modes
    """

    node_id: tuple
    natural_frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    modal_mass_kg: np.ndarray
    shape_xyz: np.ndarray

    @property
    def mode_shape(self) -> np.ndarray:
        """The z component (n_nodes, n_modes): normal to the string plane."""
        return self.shape_xyz[:, :, 2]


def read_uff_modes(path) -> UffModes:
    """Read the modes (datasets 55) of a UFF file.

    Normal modes (analysis type 2) give the frequency, the viscous damping ratio and the
    modal mass of record 8; complex modes (types 3 and 7) the eigenvalue lambda, from which
    f = |lambda| / (2 pi) and zeta = -Re(lambda) / |lambda|.  Modes are ordered by their
    mode number; every mode must give the same nodes.  Shapes are converted to SI with
    dataset 164's length factor (displacement shapes).

    Raises
    ------
    InputError  no dataset 55 of normal modes, a mode with other nodes than the first.
    """
    index = open_uff(path)
    units = read_units(index)
    modes = []
    for i, d in iter_datasets(index, (55,), progress=False):
        kind = int(d.get("analysis_type", 0) or 0)
        if kind not in (2, 3, 7):
            continue
        try:
            nums = np.asarray(d["node_nums"], int)
            r = np.stack([np.asarray(d[k]) for k in ("r1", "r2", "r3")], axis=1)
            if not np.iscomplexobj(r):
                r = r.astype(float)
            if kind == 2:
                f, zeta, mass = float(d.get("freq", 0.0)), float(d.get("modal_damp_vis", 0.0) or 0.0), \
                    float(d.get("modal_m", 0.0) or 0.0)
            else:
                lam = complex(d["eig"])
                f, zeta, mass = abs(lam) / (2 * np.pi), -lam.real / abs(lam) if lam else 0.0, 0.0
        except (KeyError, TypeError, ValueError):
            raise InputError("data at nodes cannot be read", file=index.path, place=index.place(i)) from None
        if r.shape[0] != nums.size or not np.all(np.isfinite(r)):
            raise InputError("incomplete or non-finite node values", file=index.path, place=index.place(i))
        modes.append((int(d.get("mode_n", len(modes) + 1) or 0), nums, r, f, zeta, mass, index.place(i)))
    if not modes:
        raise InputError("no modes (dataset 55 of analysis type 2, 3 or 7)", file=index.path)
    modes.sort(key=lambda m: m[0])
    nums0 = modes[0][1]
    for m in modes[1:]:
        if m[1].size != nums0.size or np.any(m[1] != nums0):
            raise InputError("gives other nodes than the first mode's", file=index.path, place=m[6])
    shape = np.stack([m[2] for m in modes], axis=1) * units.to_si((1, 0))
    return UffModes(node_id=tuple(str(n) for n in nums0),
                    natural_frequency_hz=np.array([m[3] for m in modes]),
                    damping_ratio=np.array([m[4] for m in modes]),
                    modal_mass_kg=np.array([m[5] for m in modes]), shape_xyz=shape)
