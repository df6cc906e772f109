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
  portable fallback where prctl does not exist, e.g. macOS);
* takes SIGINT and SIGTERM at their default (they end it; ignored if the command ignores them,
  as a command started in the background by a script does), after the fork was made with them
  held (:func:`modalid.workers.signals_held`): a signal arriving just after the fork cannot run
  the command's handler in the worker, raise there before multiprocessing's own guard, and
  carry the worker back into the command's code as a second command.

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

from modalid.workers import pool_worker_init, signals_held     # the initializer of every worker (module doc)


def process_pool(workers: int, held=None) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes (fork where available) that die with this process.

    ``held``: what :func:`modalid.workers.signals_held` yielded, the signal mask and the ignored signals its
    workers take as they start.
    """
    import multiprocessing as mp
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    mask, ignored = (None, frozenset()) if held is None else held
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=pool_worker_init,
                               initargs=(os.getpid(), mask, ignored))


def run_in_pool(fn, args_list, workers: int, on_result=None) -> list:
    """``[fn(a) for a in args_list]`` over ``workers`` processes, in order.

    ``on_result(i, result)`` is called as results arrive (in order).  An interrupt
    (KeyboardInterrupt, SystemExit) cancels the tasks not started and re-raises; the pool
    is shut down before returning either way.
    """
    out = []
    pool = None
    try:
        # the workers are forked as the tasks are submitted: with Ctrl-C and SIGTERM held, so that no handler
        # of the command's runs in a worker before it is one (and carries the worker back into the command)
        with signals_held() as held:
            pool = process_pool(workers, held)
            results = pool.map(fn, args_list)
        for i, r in enumerate(results):
            out.append(r)
            if on_result is not None:
                on_result(i, r)
    except BaseException:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return out
