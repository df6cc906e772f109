"""Several runs, one FRF set: the FRFs of every run on one output x input matrix.

Labs measure in runs -- face and frame on two days, two accelerometer
positions, hammer and shaker.  :func:`combine_runs` puts the FRF sets of the
runs on the union of their outputs and inputs, so that one identification
(:func:`modalid.identify.pipeline.identify`) fits one set of poles to every FRF
of every run and one set of shapes over the union of the points
(docs/identification_runs.rst).

Notes
-----
**Reciprocity.**  For a linear structure ``H_oi = H_io``: a run with more
outputs than inputs (a shaker, many sensors) and one with more inputs than
outputs (a roving hammer, one accelerometer) measure the same matrix from its
two sides.  When the runs disagree, the runs whose references (the smaller
side) are inputs are transposed, so that every run's references are outputs
and the FRFs of the runs share rows (the references) or columns (the roving
points) wherever they share points.

**Layout.**  Outputs and inputs are the union over the runs, in the order they
first appear.  An FRF that no run measured is 0 with coherence 0 and
``measured`` False; an FRF measured by several runs is their mean weighted by
the number of averages (``n_averaged``), which is what one run with all their
hits would have estimated for the same force spectra.

**What is reconciled and what is refused.**

- FRF kinds (receptance, mobility, accelerance) are exactly convertible,
  ``H (i w)^(d_to - d_from)`` in the e^{+i w t} convention: every run is
  converted to the first run's kind (:func:`modalid.synth.convert_frf`; the
  coherence is unchanged).
- Frequency lines: the runs must have the same line spacing on one grid; they
  are cut to the lines they have in common.  Different spacings are refused:
  interpolating an FRF between lines smears a lightly damped peak (a mode of
  0.5 % damping at 400 Hz has a half-power band of 4 Hz).
- The exponential window adds ``1 / tau`` to every pole's damping: runs with
  different windows cannot share poles and are refused.
- Measured directions (``x``, ``y``, ``z``) must agree: one modal model is
  along one axis; a run that does not say (``none``) takes the others'.
- A point id names one place: the same id at places more than 1 mm apart, or
  in two regions, is refused.
- The runs must be connected: every run shares an output or an input with
  another (directly or through other runs), or the scale of their shapes is
  undetermined; runs with no point in common are refused.

Per-hit spectra are not merged (``spectra`` None): ``modalid fit --bootstrap``
on several runs draws from the covariance of the fit.

References
----------
D. J. Ewins, *Modal Testing*, 2nd ed., Research Studies Press (2000), 2.9 (reciprocity), 4.3.
W. Heylen, S. Lammens, P. Sas, *Modal Analysis Theory and Testing*, KU Leuven (1997), ch. 3.4.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from modalid.data import FrfSet, HitLog
from modalid.errors import InputError
from modalid.synth import convert_frf

POINT_TOLERANCE_M = 1e-3
_LINE_TOL = 1e-6          # relative tolerance on the line spacing and the grid offset (in lines)


@dataclass(frozen=True, eq=False)
class Run:
    """One run as it enters the combined set.

    Attributes
    ----------
    name : str                    the run's file (or label)
    frf_set : FrfSet              the run on the common lines, in the common kind, oriented (``transposed``)
    output_index : ndarray of int (n_outputs of the run,)  its outputs' rows in the combined set
    input_index : ndarray of int (n_inputs of the run,)    its inputs' columns in the combined set
    transposed : bool             outputs and inputs swapped by reciprocity
    kind : str                    the kind the run was measured in (converted when not the combined kind)
    """

    name: str
    frf_set: FrfSet
    output_index: Any
    input_index: Any
    transposed: bool = False
    kind: str = "accelerance"

    @property
    def point_id(self) -> tuple:
        s = self.frf_set
        return tuple(dict.fromkeys(tuple(s.output_point_id) + tuple(s.input_point_id)))

    def describe(self) -> dict:
        """JSON-able bookkeeping (provenance settings)."""
        s = self.frf_set
        return {"file": self.name, "outputs": list(s.output_point_id), "inputs": list(s.input_point_id),
                "transposed": bool(self.transposed), "frf_kind": self.kind, "estimator": s.estimator}


@dataclass(frozen=True, eq=False)
class CombinedRuns:
    """The combined FRF set and the runs in it.

    Attributes
    ----------
    frf_set : FrfSet              every FRF of every run (``measured`` marks the FRFs some run measured)
    runs : tuple of Run
    n_duplicates : int            FRFs measured by more than one run (averaged)
    """

    frf_set: FrfSet
    runs: tuple
    n_duplicates: int = 0

    @property
    def names(self) -> tuple:
        return tuple(r.name for r in self.runs)

    def shared_points(self, a: int, b: int) -> tuple:
        """Points measured (as output or input) in both runs ``a`` and ``b``."""
        pb = set(self.runs[b].point_id)
        return tuple(p for p in self.runs[a].point_id if p in pb)

    def describe(self) -> str:
        """One line: the runs, the matrix and the estimator's form."""
        s = self.frf_set
        n_o, n_i = s.frf.shape[1:]
        form = (f"poly-reference, {min(n_o, n_i)} reference(s)" if s.complete else
                f"common denominator over the {int(s.measured_mask.sum())} measured FRFs of the {n_o} x {n_i} matrix")
        runs = ", ".join(f"{r.name} ({len(r.frf_set.output_point_id)} x {len(r.frf_set.input_point_id)}"
                         f"{', transposed' if r.transposed else ''}"
                         f"{f', {r.kind} converted' if r.kind != s.frf_kind else ''})" for r in self.runs)
        dup = f"; {self.n_duplicates} FRF(s) measured in several runs, averaged" if self.n_duplicates else ""
        return f"{len(self.runs)} runs: {runs}; {n_o} output(s) x {n_i} input(s), {form}{dup}"


def combine_runs(frf_sets, names=None) -> CombinedRuns:
    """Put several runs' FRF sets on one output x input matrix (module notes).

    Parameters
    ----------
    frf_sets : sequence of FrfSet    the runs (at least one)
    names : sequence of str, optional  their files, for the bookkeeping and the refusals (default run1, run2, ...)

    Returns
    -------
    CombinedRuns

    Raises
    ------
    InputError   runs that cannot be reconciled (naming the run's file, the problem and the fix).
    """
    sets = list(frf_sets)
    if not sets:
        raise InputError("no FRF set given")
    names = [f"run{k + 1}" for k in range(len(sets))] if names is None else [str(n) for n in names]
    if len(names) != len(sets):
        raise InputError(f"{len(names)} names for {len(sets)} runs")
    if len(sets) == 1:
        s = sets[0]
        run = Run(names[0], s, np.arange(len(s.output_point_id)), np.arange(len(s.input_point_id)), False, s.frf_kind)
        return CombinedRuns(s, (run,), 0)
    lines = _common_lines(sets, names)
    _check_windows(sets, names)
    direction = _common_direction(sets, names)
    point_id, point_xy, point_region = _point_union(sets, names)
    kind = sets[0].frf_kind
    flip = _orientation(sets)
    runs = []
    for s, name, t in zip(sets, names, flip):
        runs.append(Run(name, _prepared(s, lines[name], kind, t), (), (), t, s.frf_kind))
    outs = list(dict.fromkeys(p for r in runs for p in r.frf_set.output_point_id))
    ins = list(dict.fromkeys(p for r in runs for p in r.frf_set.input_point_id))
    oi = {p: k for k, p in enumerate(outs)}
    ii = {p: k for k, p in enumerate(ins)}
    runs = [replace(r, output_index=np.array([oi[p] for p in r.frf_set.output_point_id]),
                    input_index=np.array([ii[p] for p in r.frf_set.input_point_id])) for r in runs]
    _check_connected(runs, len(outs), len(ins))
    f = runs[0].frf_set.frequency_hz
    H = np.zeros((f.size, len(outs), len(ins)), dtype=complex)
    C = np.zeros(H.shape)
    N = np.zeros((len(outs), len(ins)), dtype=int)
    for r in runs:
        ix = np.ix_(r.output_index, r.input_index)
        n = np.asarray(r.frf_set.n_averaged, dtype=int)
        w = np.maximum(n, 1)
        H[:, ix[0], ix[1]] += r.frf_set.frf * w[None]
        C[:, ix[0], ix[1]] += r.frf_set.coherence * w[None]
        N[ix] += w
    measured = N > 0
    H[:, measured] /= N[measured][None]
    C[:, measured] /= N[measured][None]
    n_dup = int(sum(np.sum(_hits_here(r, N.shape)) for r in runs) - measured.sum())
    estimators = {r.frf_set.estimator for r in runs}
    hits = HitLog(tuple(p for r in runs for p in r.frf_set.hits.input_point_id),
                  np.concatenate([np.asarray(r.frf_set.hits.hit, dtype=int) for r in runs]),
                  np.concatenate([np.asarray(r.frf_set.hits.accepted, dtype=bool) for r in runs]),
                  tuple(x for r in runs for x in r.frf_set.hits.reason))
    s = FrfSet(frequency_hz=f, frf=H, coherence=np.clip(C, 0.0, 1.0), output_point_id=outs, input_point_id=ins,
               point_id=point_id, point_xy_m=point_xy, point_region=point_region,
               frf_kind=kind, estimator=estimators.pop() if len(estimators) == 1 else "imported",
               exponential_window_tau_s=sets[0].exponential_window_tau_s, hits=hits, n_averaged=N,
               measured_direction=direction, spectra=None, measured=measured)
    return CombinedRuns(s, tuple(runs), n_dup)


def _hits_here(r: Run, shape) -> np.ndarray:
    m = np.zeros(shape, dtype=int)
    m[np.ix_(r.output_index, r.input_index)] = 1
    return m


def _step(f):
    return float(np.median(np.diff(f))) if f.size > 1 else 0.0


def _common_lines(sets, names) -> dict:
    """For each run, the index of the lines all runs share (same spacing, one grid), else a refusal."""
    f0 = np.asarray(sets[0].frequency_hz, float)
    df0 = _step(f0)
    for s, name in zip(sets[1:], names[1:]):
        f = np.asarray(s.frequency_hz, float)
        df = _step(f)
        offset = (f[0] - f0[0]) / df0 if df0 > 0 else 0.0
        if df0 <= 0 or abs(df - df0) > _LINE_TOL * df0 or abs(offset - round(offset)) > 1e-3:
            raise InputError(f"frequency lines every {df:g} Hz from {f[0]:g} Hz, {names[0]} every {df0:g} Hz from "
                             f"{f0[0]:g} Hz: runs fitted together need the same lines (no resampling: it smears "
                             "the peaks); estimate every run's FRFs with the same sample rate and record length",
                             file=name)
    lo = max(float(np.asarray(s.frequency_hz)[0]) for s in sets)
    hi = min(float(np.asarray(s.frequency_hz)[-1]) for s in sets)
    out = {}
    for s, name in zip(sets, names):
        f = np.asarray(s.frequency_hz, float)
        idx = np.flatnonzero((f >= lo - 1e-3 * df0) & (f <= hi + 1e-3 * df0) & (f > 0))
        if idx.size < 2:
            raise InputError(f"frequency lines {f[0]:g}-{f[-1]:g} Hz share fewer than two lines above 0 Hz with "
                             f"the other runs ({lo:g}-{hi:g} Hz in common)", file=name)
        out[name] = idx
    sizes = {v.size for v in out.values()}
    if len(sizes) != 1:         # a grid with gaps (lines dropped in one file)
        name = next(n for n, v in out.items() if v.size != out[names[0]].size)
        raise InputError(f"holds {out[name].size} lines in the {lo:g}-{hi:g} Hz the runs share, {names[0]} "
                         f"{out[names[0]].size}: lines missing; runs fitted together need the same lines", file=name)
    return out


def _check_windows(sets, names):
    t0 = sets[0].exponential_window_tau_s
    for s, name in zip(sets[1:], names[1:]):
        t = s.exponential_window_tau_s
        if abs(t - t0) > 1e-9 * max(t, t0):
            def say(x):
                return f"tau {x:g} s" if x else "none"
            raise InputError(f"exponential window {say(t)}, {names[0]} {say(t0)}: a window adds 1/tau to every "
                             "pole's damping, so runs with different windows cannot share poles; estimate every "
                             "run's FRFs with the same exponential window ('modalid frf --exp-window-s')", file=name)


def _common_direction(sets, names) -> str:
    known = [(s.measured_direction, n) for s, n in zip(sets, names) if s.measured_direction != "none"]
    for d, n in known[1:]:
        if d != known[0][0]:
            raise InputError(f"measured along {d}, {known[0][1]} along {known[0][0]}: one modal model is along one "
                             "axis; fit the runs of each direction separately", file=n)
    return known[0][0] if known else "none"


def _point_union(sets, names):
    ids, xy, region, where = [], [], [], {}
    for s, name in zip(sets, names):
        for p, c, g in zip(s.point_id, np.asarray(s.point_xy_m), s.point_region):
            if p not in where:
                where[p] = (len(ids), name)
                ids.append(p)
                xy.append(c)
                region.append(g)
                continue
            k, first = where[p]
            if np.hypot(*(c - xy[k])) > POINT_TOLERANCE_M:
                raise InputError(f"point {p!r} is at ({c[0]:.4f}, {c[1]:.4f}) m, in {first} at ({xy[k][0]:.4f}, "
                                 f"{xy[k][1]:.4f}) m: one id names one place in runs fitted together; renumber the "
                                 "points or give every run the same point table (--points)", file=name)
            if g != region[k]:
                raise InputError(f"point {p!r} is in the {g}, in {first} in the {region[k]}: one id names one "
                                 "point; give every run the same point table (--points)", file=name)
    return tuple(ids), np.array(xy, float).reshape(-1, 2), tuple(region)


def _orientation(sets) -> list:
    """Which runs to transpose (reciprocity) so that every run's references are on the same side."""
    refs_out = [len(s.output_point_id) <= len(s.input_point_id) for s in sets]
    if all(refs_out) or not any(refs_out):
        return [False] * len(sets)
    return [not r for r in refs_out]


def _prepared(s: FrfSet, idx, kind: str, transpose: bool) -> FrfSet:
    """The run on the common lines, in ``kind``, transposed by reciprocity when asked."""
    f = np.asarray(s.frequency_hz)[idx]
    H = convert_frf(np.asarray(s.frf)[idx], f, s.frf_kind, kind)
    C = np.asarray(s.coherence)[idx]
    n = np.asarray(s.n_averaged)
    outs, ins = s.output_point_id, s.input_point_id
    if transpose:
        H, C, n, outs, ins = H.transpose(0, 2, 1), C.transpose(0, 2, 1), n.T, ins, outs
    return replace(s, frequency_hz=f, frf=H, coherence=C, n_averaged=n, output_point_id=outs, input_point_id=ins,
                   frf_kind=kind, spectra=None, measured=None)


def _check_connected(runs, n_out, n_in):
    """Refuse runs that share no output and no input with the others (their shapes' scale is undetermined)."""
    parent = list(range(n_out + n_in))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for r in runs:
        nodes = [int(o) for o in r.output_index] + [n_out + int(i) for i in r.input_index]
        for a in nodes[1:]:
            parent[find(a)] = find(nodes[0])
    root = find(int(runs[0].output_index[0]))
    for r in runs[1:]:
        if find(int(r.output_index[0])) != root:
            others = ", ".join(x.name for x in runs if find(int(x.output_index[0])) == root)
            raise InputError(f"shares no reference and no roving point with {others}: the FRFs of the runs have no "
                             "point in common on the same side, so one set of shapes cannot be scaled over both; "
                             "measure a common reference (or a common roving point) in every run, or fit the runs "
                             "separately", file=r.name)
