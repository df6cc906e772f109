"""Benchmark: the vectorised prediction chain on a 1 mm grid over the face vs the library's
approximate method called point by point in a Python loop.

    .venv/bin/python benchmarks/bench_predict.py [--step-m 0.001] [--loop-points 2000]

Prints points per second of both and their ratio (targets: the ~70 000-point grid
in under 1 s, at least 100 x the loop).  The loop is timed on a subset and
scaled per point; both run in this process, on the same racket.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))     # the repository: tests.support
from tests.support.impact_models import is10, is10_properties, modal_from_fields  # noqa: E402

from impact import Conditions, approximate  # noqa: E402
from impact.chain import predict  # noqa: E402
from impact.points import face_grid  # noqa: E402


def racket_with_modes():
    """IS-10 with four modes of plausible shapes (Table 2 frequencies), 27 face + 2 frame points."""
    p = is10_properties()
    xc = p.head_center_from_butt_m
    fields = [lambda x, y: 1.2 * (x - 0.52) / 0.2,                     # bending 1, node near the centre
              lambda x, y: 2.0 * y / 0.13,                             # torsion
              lambda x, y: 1.5 * ((x - xc) / 0.17) ** 2 - 0.5,         # bending 2
              lambda x, y: 1.5 * (y / 0.13) * (x - xc) / 0.17]
    return is10(modal=modal_from_fields(p, [205.0, 400.0, 493.0, 532.0], fields))


def loop_predict(model, xy, cond):
    """The library's approximate method called one point at a time (what a Python loop over points costs)."""
    out = []
    for p in xy:
        pred = approximate.predict(model, p[None, :], cond)
        out.append((pred["V_B"][0], pred["twist"][0]))
    return np.array(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step-m", type=float, default=0.001)
    ap.add_argument("--loop-points", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    model = racket_with_modes()
    cond = Conditions()
    xy = face_grid(model.properties, args.step_m)
    n = len(xy)
    best = np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        pred = predict(model, xy, cond)
        best = min(best, time.perf_counter() - t0)
    sub = xy[np.linspace(0, n - 1, min(args.loop_points, n)).astype(int)]
    t0 = time.perf_counter()
    ref = loop_predict(model, sub, cond)
    t_loop = (time.perf_counter() - t0) / len(sub)
    idx = np.linspace(0, n - 1, min(args.loop_points, n)).astype(int)
    same = np.allclose(ref[:, 0], pred["V_B"][idx], rtol=1e-12) and np.allclose(ref[:, 1], pred["twist"][idx])
    print(f"grid: {n} impacts, step {args.step_m * 1e3:g} mm, racket {model.name} with {model.modal.n_modes} modes")
    print(f"vectorised predict: {best:.3f} s  -> {n / best:,.0f} points/s (best of {args.repeat})")
    print(f"python loop       : {t_loop * 1e6:.1f} us/point -> {1 / t_loop:,.0f} points/s "
          f"(timed on {len(sub)} points; {t_loop * n:.1f} s for the grid)")
    print(f"speed-up: {t_loop * n / best:,.0f} x; loop and vectorised results agree: {same}")
    # the same grid with a power-law string bed (vectorised bisection instead of the closed form)
    from tests.support.impact_models import default_stringbed
    power = model.replace(stringbed=default_stringbed(law="power", params={"k_n_per_m_p": 3.0e6, "exponent": 1.7}))
    t0 = time.perf_counter()
    predict(power, xy, cond)
    t_pow = time.perf_counter() - t0
    print(f"power-law string bed (root solve): {t_pow:.3f} s -> {n / t_pow:,.0f} points/s")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
