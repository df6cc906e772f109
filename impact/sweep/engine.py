"""Run a sweep on Dask: every variant x condition x point, one row each, in resumable chunks.

The rows are numbered variant-major: row r is point r mod n_points of case r // n_points,
case = variant index x n_conditions + condition index (the spec's order; the last condition
list varies fastest).  A chunk is a range of ``chunk_rows`` consecutive rows, one Dask task:
the worker builds the variants it touches from the base model (shipped once to every
worker, so workers need no access to the files) with :func:`impact.whatif.apply_edits` --
the function ``impact whatif`` uses -- and predicts its points with
:func:`impact.chain.predict` (or :func:`impact.timedomain.predict.predict_timedomain` in
the worker's own process) -- the functions ``impact predict`` uses.  Finished chunks are
written by the client as they arrive (:mod:`impact.sweep.store`).

Scheduler: a :class:`distributed.LocalCluster` of one single-threaded worker process per core
by default (``workers``), or an existing cluster (``scheduler`` address, e.g.
``tcp://10.0.0.5:8786`` from ``dask scheduler``; its workers need ``modalid-impact[sweep]``).
"""
from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import json
import logging
import os
import uuid
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from impact.result import COLUMNS
from impact.chain import BATCH_OPTIONS, predict
from impact.racket import load_racket
from impact.sweep.store import ChunkStore
from impact.whatif import apply_edits, check_masses
from impact.whatif.edit import LATERAL_CG_WARNING_M
from impact.whatif.masses import lateral_cg_offset_m
from impact.whatif.tension import check_retension
from modalid import __version__
from modalid.inputs import sha256_of

#: each method's options in a sweep's workers: the batch options, and one process a worker (Dask spreads them)
METHOD_OPTIONS = {**BATCH_OPTIONS, "timedomain": {**BATCH_OPTIONS["timedomain"], "workers": 1}}
from impact.sweep.spec import Variant, conditions_of, default_chunk_rows, fingerprint, resolve_points
from modalid.errors import InputError, PhysicsWarning

TEXT_COLUMNS = ("variant", "grip", "flags")
SWEEP_HINT = "pip install 'modalid-impact[sweep]' (Dask and pyarrow)"
#: how long to try to reach a scheduler given with --scheduler [s]
CONNECT_TIMEOUT_S = 10.0
#: environment of the local cluster's workers.  Dask's nanny sets ``MALLOC_TRIM_THRESHOLD_`` to
#: 64 KiB (to hand memory back to the system early); the prediction loops allocate many
#: arrays of 16-100 KiB, and with that threshold each free trims the heap and each allocation
#: faults its pages in again: the time-domain integration ran 2 x slower in CPU time per
#: chunk.  128 MiB keeps the worker as fast as a plain process (benchmarks/bench_sweep.py).
WORKER_ENV = {"MALLOC_TRIM_THRESHOLD_": str(128 << 20)}


def require_sweep_dependencies() -> None:
    """Refuse in one line when Dask distributed or pyarrow is missing."""
    missing = []
    for mod in ("distributed", "pyarrow"):
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if missing:
        raise InputError(f"impact sweep needs {' and '.join(missing)}: {SWEEP_HINT}", place="dependencies")


@dataclass(frozen=True)
class Plan:
    """What every task needs: the points, the conditions, the variants and the columns."""

    method: str
    xy: np.ndarray
    variants: tuple
    condition_names: tuple
    condition_rows: tuple
    columns: tuple

    @property
    def n_points(self) -> int:
        return len(self.xy)

    @property
    def n_cases(self) -> int:
        return len(self.variants) * len(self.condition_rows)

    @property
    def n_rows(self) -> int:
        return self.n_cases * self.n_points


def output_columns(condition_names) -> tuple:
    """``variant``, the swept conditions, ``x_m``, ``y_m``, then the other prediction columns."""
    conds = tuple(condition_names)
    return ("variant",) + conds + ("x_m", "y_m") + tuple(c for c in COLUMNS[2:] if c not in conds)


def plan_of(spec, props) -> Plan:
    xy = resolve_points(spec, props)
    return Plan(method=spec.method, xy=np.asarray(xy, float), variants=tuple(spec.variants),
                condition_names=spec.condition_names, condition_rows=tuple(spec.condition_rows()),
                columns=output_columns(spec.condition_names))


def schema_of(plan: Plan, metadata: dict | None = None):
    """The pyarrow schema of the results: strings for variant, grip and flags, float64 otherwise."""
    import pyarrow as pa
    fields = [pa.field(c, pa.string() if c in TEXT_COLUMNS else pa.float64()) for c in plan.columns]
    meta = None if metadata is None else {b"impact.sweep": json.dumps(metadata, default=str).encode()}
    return pa.schema(fields, metadata=meta)


def variant_model(base, variant: Variant, warn=False):
    """The model of a variant (:func:`impact.whatif.apply_edits`; the base itself without edits)."""
    if not variant.add_mass and variant.string_tension_n is None:
        return base
    model, _ = apply_edits(base, variant.add_mass, variant.string_tension_n, name=variant.name, warn=warn,
                           place=f"variant '{variant.name}' add_mass")
    return model


def check_variants(base, variants) -> list[str]:
    """Refuse impossible edits before any task runs; return warnings (one line each)."""

    props = base.properties
    off_axis = []
    for v in variants:
        try:
            masses = check_masses(props, v.add_mass, place="add_mass")
            if v.string_tension_n is not None:
                check_retension(base.stringbed, props.string_tension_n, v.string_tension_n)
        except InputError as exc:
            raise InputError(exc.problem, place=f"variant '{v.name}' {exc.place}") from None
        if masses and abs(lateral_cg_offset_m(props, masses)) > LATERAL_CG_WARNING_M:
            off_axis.append(v.name)
    out = []
    if off_axis:
        out.append(f"{len(off_axis)} variant(s) move the CG more than {LATERAL_CG_WARNING_M * 1e3:g} mm off the long "
                   f"axis (the reduced mass neglects the product of inertia), e.g. {off_axis[0]!r}")
    return out


def compute_rows(base, plan: Plan, r0: int, r1: int):
    """Rows [r0, r1) of a sweep as a pyarrow Table (runs on a worker)."""
    import pyarrow as pa

    n_pts, n_cond = plan.n_points, len(plan.condition_rows)
    parts = {c: [] for c in plan.columns}
    models = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        for case in range(r0 // n_pts, (r1 - 1) // n_pts + 1):
            iv, ic = divmod(case, n_cond)
            p0, p1 = max(r0 - case * n_pts, 0), min(r1 - case * n_pts, n_pts)
            variant = plan.variants[iv]
            if iv not in models:
                models = {iv: variant_model(base, variant)}       # cases of a variant are consecutive
            row = plan.condition_rows[ic]
            cond = conditions_of(row, plan.method)
            xy = plan.xy[p0:p1]
            pred = predict(models[iv], xy, cond, method=plan.method, **METHOD_OPTIONS[plan.method])
            n = len(xy)
            for c in plan.columns:
                if c == "variant":
                    parts[c].append(np.full(n, variant.name, dtype=object))
                elif c in row:
                    parts[c].append(np.full(n, row[c], dtype=object if c == "grip" else float))
                elif c == "flags":
                    parts[c].append(np.array([";".join(f) for f in pred.flags], dtype=object))
                else:
                    parts[c].append(pred.columns[c])
    arrays = [pa.array(np.concatenate(parts[c]), type=pa.string() if c in TEXT_COLUMNS else pa.float64())
              for c in plan.columns]
    return pa.Table.from_arrays(arrays, schema=schema_of(plan))


@contextlib.contextmanager
def dask_client(scheduler=None, workers=None):
    """A Dask client: on ``scheduler`` (an address), or on a new LocalCluster of ``workers`` processes."""
    from distributed import Client

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach a Dask scheduler there ({type(exc).__name__}: {exc})",
                             place=f"--scheduler {scheduler}") from None
        try:
            yield client
        finally:
            client.close()
        return
    if workers is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    with warnings.catch_warnings():
        # distributed's own chatter (a socket it leaves to the collector) is not the user's business
        warnings.simplefilter("ignore", ResourceWarning)
        with local_cluster(workers) as cluster, Client(cluster, set_as_default=False) as client:
            yield client


def local_cluster(workers: int):
    """The local cluster: single-threaded worker processes on the loopback interface only, the HTTP
    server on a free port (no clash with another cluster's 8787), quiet logs, and
    :data:`WORKER_ENV` set before the workers are spawned (Dask's ``pre-spawn-environ``: the C
    library reads ``MALLOC_TRIM_THRESHOLD_`` when the process starts, too early for ``env=``)."""
    import dask
    from distributed import LocalCluster

    spawn_env = {**dask.config.get("distributed.nanny.pre-spawn-environ", {}), **WORKER_ENV}
    with dask.config.set({"distributed.nanny.pre-spawn-environ": spawn_env}):
        return LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address=":0", silence_logs=logging.ERROR)


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did: the output, its rows and chunks, how many were resumed."""

    output: Path
    n_rows: int
    n_chunks: int
    n_resumed: int
    columns: tuple
    warnings: tuple = ()


def _metadata(spec, racket_sha, fp):
    return {"spec": spec.as_dict(), "spec_file": str(spec.file), "racket_sha256": racket_sha, "fingerprint": fp,
            "package_version": __version__,
            "created_utc": _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()}


def run_sweep(spec, output, *, scheduler=None, workers=None, client=None, progress=None) -> SweepResult:
    """Run a sweep (module doc) into ``output`` (Parquet).

    Parameters
    ----------
    spec : impact.sweep.spec.SweepSpec
    output : path
        The results file (``.parquet``); its chunk folder is ``OUTPUT.chunks`` beside it.
    scheduler : str, optional
        Address of an existing Dask scheduler.
    workers : int, optional
        Worker processes of the local cluster (default: the cores available).
    client : distributed.Client, optional
        An existing client (instead of ``scheduler`` / a local cluster).
    progress : bool or None
        tqdm progress bar on stderr (None: only when stderr is a terminal).
    """
    from tqdm import tqdm

    require_sweep_dependencies()
    base = load_racket(spec.racket)
    notes = check_variants(base, spec.variants)
    plan = plan_of(spec, base.properties)
    if spec.chunk_rows is None:
        spec = dataclasses.replace(spec, chunk_rows=default_chunk_rows(plan.n_points))
    racket_sha = sha256_of(spec.racket)
    fp = fingerprint(spec, racket_sha, plan.xy)
    store = ChunkStore(output, fp, plan.n_rows, spec.chunk_rows)
    done = set(store.open())
    todo = [i for i in range(store.n_chunks) if i not in done]
    bar = tqdm(total=plan.n_rows, unit="row", desc="sweep", leave=False,
               initial=sum(store.rows(i)[1] - store.rows(i)[0] for i in done),
               disable=(None if progress is None else not progress))
    try:
        if todo:
            ctx = contextlib.nullcontext(client) if client is not None else dask_client(scheduler, workers)
            with ctx as cl:
                _run_chunks(cl, base, plan, store, todo, bar)
    finally:
        bar.close()
    schema = schema_of(plan, _metadata(spec, racket_sha, fp))
    store.merge(schema)
    store.remove()
    return SweepResult(Path(output), plan.n_rows, store.n_chunks, len(done), plan.columns, tuple(notes))


def warm_up() -> bool:
    """Import the prediction modules in a worker (client.run: every worker at once, before the
    first task rather than inside it)."""
    import impact.chain  # noqa: F401
    import impact.timedomain.predict  # noqa: F401
    import impact.whatif  # noqa: F401
    from scipy.interpolate import RBFInterpolator  # noqa: F401
    return True


def _run_chunks(client, base, plan, store, todo, bar):
    from distributed import as_completed

    try:
        client.run(warm_up)
    except (ModuleNotFoundError, ImportError) as exc:
        raise InputError(f"the Dask workers cannot run the sweep ({exc}): install modalid-impact[sweep] on every "
                         f"worker", place="scheduler") from None
    token = uuid.uuid4().hex[:8]
    base_f, plan_f = client.scatter([base, plan], broadcast=True, hash=False)
    futures, chunk_of = [], {}
    for i in todo:
        r0, r1 = store.rows(i)
        f = client.submit(compute_rows, base_f, plan_f, r0, r1, key=f"impact-sweep-{token}-{i:06d}", pure=False)
        futures.append(f)
        chunk_of[f.key] = i
    ac = as_completed(futures, with_results=True, loop=client.loop)
    try:
        for fut, table in ac:
            store.write(chunk_of[fut.key], table)
            bar.update(table.num_rows)
            fut.release()
    except (ModuleNotFoundError, ImportError) as exc:
        raise InputError(f"the Dask workers cannot run the sweep ({exc}): install modalid-impact[sweep] on every "
                         f"worker", place="scheduler") from None
    finally:
        client.cancel(futures)
