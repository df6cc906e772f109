"""BLAS threads during identification.

The products and solves of pLSCF, the stabilisation and the LSFD act on
matrices of a few hundred rows, one order after another: on such sizes a
threaded BLAS spends more time waking and synchronising its threads than
computing, and when another process holds a core its spinning threads make
the fit many times slower.  :func:`blas_threads` limits every BLAS library
loaded in the process -- numpy and scipy each ship their own OpenBLAS -- for
the duration of a ``with`` block (threadpoolctl), and restores them after.

References
----------
threadpoolctl, https://github.com/joblib/threadpoolctl (BSD licence).
"""
from __future__ import annotations

import contextlib

from modalid.settings.fit import DEFAULT_BLAS_THREADS  # noqa: F401  (the fit setting's default)


@contextlib.contextmanager
def blas_threads(n: int | None = DEFAULT_BLAS_THREADS):
    """Limit the BLAS threads of numpy's and scipy's libraries to ``n`` inside the block (None: unchanged)."""
    if n is None:
        yield
        return
    import scipy.linalg  # noqa: F401  (load scipy's own BLAS now, so that the limit reaches it)
    from threadpoolctl import threadpool_limits
    with threadpool_limits(limits=int(n), user_api="blas"):
        yield


#: the environment variables by which the BLAS libraries take their number of threads as they load
START_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def limit_at_start(n: int | None) -> bool:
    """Before numpy is loaded: let the BLAS libraries start with ``n`` threads (0 or None: their default).

    Sets :data:`START_VARIABLES` (one the user set is kept).  A BLAS that starts with its threads
    keeps them spinning on the other core while scipy loads (0.15-0.2 s of CPU measured on a 2-core
    machine): ``modalid fit --plots`` calls it, since its fit runs on ``n`` threads anyway and its
    helper prepares the figures on that core meanwhile.  Returns False (and changes nothing) when
    numpy is loaded already.
    """
    import os
    import sys
    if not n or "numpy" in sys.modules:
        return False
    for var in START_VARIABLES:
        os.environ.setdefault(var, str(int(n)))
    return True
