"""The time domain's worker processes: a fork pool whose workers die with their parent.

``impact predict --method timedomain`` spreads a large batch of impacts over the cores with
a :class:`concurrent.futures.ProcessPoolExecutor` (fork start method where available: the
workers inherit the imported modules, so a pool of 2 starts in a few tens of milliseconds).
A plain pool's workers outlive a parent killed by SIGKILL or SIGTERM -- they wait on the
task queue forever (two orphans were measured so).  Here every worker, as it starts
(:func:`modalid.workers.die_with_parent`, shared with the plots' helper of ``modalid fit``):

* asks the Linux kernel for SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``),
  and exits at once if the parent is already gone (the race between fork and prctl);
* runs a watchdog thread that exits the process when its parent process changes (the
  portable fallback where prctl does not exist, e.g. macOS).

Why not Dask here (the engine of ``impact sweep``): a Dask ``LocalCluster`` of two worker
processes takes 1.5-4 s to start and about 1 s to close on this 2-core machine (measured in
``benchmarks/bench_timedomain.py``), against 0.15 s for the whole 100-impact centreline and
about 10 s for the 1 mm grid; its worker processes are spawned, which makes a user's script
that predicts without an ``if __name__ == "__main__":`` guard fail; and Dask is an optional
dependency.  Inside a sweep the time domain already runs on Dask: each task integrates its
impacts in its worker's own process (``workers=1``).
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor

from modalid.workers import die_with_parent as worker_init     # the initializer of every worker (module doc)


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes (fork where available) that die with this process."""
    import multiprocessing as mp
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=worker_init,
                               initargs=(os.getpid(),))


def run_in_pool(fn, args_list, workers: int, on_result=None) -> list:
    """``[fn(a) for a in args_list]`` over ``workers`` processes, in order.

    ``on_result(i, result)`` is called as results arrive (in order).  An interrupt
    (KeyboardInterrupt, SystemExit) cancels the tasks not started and re-raises; the pool
    is shut down before returning either way.
    """
    out = []
    pool = process_pool(workers)
    try:
        for i, r in enumerate(pool.map(fn, args_list)):
            out.append(r)
            if on_result is not None:
                on_result(i, r)
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return out
