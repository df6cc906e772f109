"""Benchmark: a fit of several runs (``modalid fit RUN1 RUN2``) against the fit of one run, in the same process.

The runs of ``tests/support/run_sets.py`` (the tests' racket, 6 modes, 1 % noise, 2400 lines, band
60-1150 Hz, default settings): the baseline is one run (one accelerometer, 26 points hit); against it

- ``two references``: two runs with the same 26 points, two accelerometers (a complete 2 x 26 matrix:
  poly-reference, two references);
- ``face + frame``: a face run and a frame run with one shared reference (1 x 24, one reference);
- ``incomplete``: two runs, each its own accelerometer and points, six points in common (2 x 26 with 32
  FRFs measured: common denominator).

Every case is timed ``--repeat`` times (median), after one warm-up fit; the ratios are to the baseline timed
in the same run.  The combination itself (:func:`modalid.frf.combine.combine_runs`) is timed apart.

Usage::

    .venv/bin/python benchmarks/bench_runs.py [--repeat 3]
"""
from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))          # the repository: tests.support

BAND = (60.0, 1150.0)


def _median_time(fn, repeat):
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return float(np.median(out))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")          # the scaling warnings of the single run (its reference on a node)
    from modalid.frf.combine import combine_runs
    from modalid.identify.pipeline import identify
    from modalid.identify.runs import identify_runs
    from tests.support.run_sets import A, B, FACE, FRAME, run, truth
    ids = tuple(truth()[0])
    cases = {
        "one run (baseline)": [run([A], ids, seed=1)],
        "two references": [run([A], ids, seed=1), run([B], ids, seed=2)],
        "face + frame": [run(["P16"], FACE, seed=3), run(["P16"], FRAME + ("P16", "P1", "P7"), seed=4)],
        "incomplete": [run([A], FACE + (A, "P19", "P20"), seed=5), run([B], FRAME + (B, "P1", "P2", "P3", "P4"),
                                                                        seed=6)],
    }
    identify(cases["one run (baseline)"][0], BAND, progress=False)         # warm-up (imports, caches)
    base = None
    print(f"{'case':<22} {'FRFs':>5} {'fit [s]':>8} {'ratio':>6} {'combine [ms]':>13} modes")
    for name, sets in cases.items():
        t = _median_time(lambda: identify_runs(sets, BAND, progress=False), args.repeat)
        tc = _median_time(lambda: combine_runs(sets), args.repeat) * 1e3
        fitted = identify_runs(sets, BAND, progress=False)
        base = t if base is None else base
        n = int(fitted.combined.frf_set.measured_mask.sum())
        print(f"{name:<22} {n:>5} {t:8.3f} {t / base:6.2f} {tc:13.2f} {fitted.ident.n_modes}")


if __name__ == "__main__":
    main()
