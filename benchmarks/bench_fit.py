"""Benchmark: ``modalid.identify.pipeline`` (pLSCF + automatic selection + LSFD) against sdypy-EMA.

Two data sets, both estimators on the same FRFs:

- ``beam``: 60 FRFs (60 accelerometer points, one hammer point) x 3000 lines
  (0.5 Hz .. 1500 Hz) of a synthetic free-free beam (12 bending modes in the
  band, a mass line, seeded noise of 0.1 % of the RMS), band 10-1500 Hz;
- ``racket``: 60 FRFs (one accelerometer on the head's side, hammer roving over
  48 face and 11 frame points and the accelerometer) x 2400 lines (0.5 Hz .. 1200 Hz)
  of an EOS120A-like racket: 1st torsion at 391 Hz 3.3 % above the 2nd bending
  mode at 378.5 Hz (the torsion zero on the long axis), 1 % noise, band 60-1150 Hz.

Each estimator runs as a whole process (``python bench_fit.py --child ...``):
the parent times the process from start to exit and also prints the time
spent in the fit itself.  Two settings, each in the same run:

- *default*: both children as a user runs them, no thread variable set (the
  BLAS libraries' own default, every core; modalid limits its BLAS to one
  thread itself, :mod:`modalid.identify.threads`);
- *one thread*: both children with OPENBLAS/OMP/MKL_NUM_THREADS=1.

sdypy-EMA (pip package ``sdypy-EMA``, the ``bench`` extra) runs
``Model.get_poles()`` (LSCF), ``select_closest_poles(true frequencies)`` and
``get_constants()``; modalid runs ``identify(..., modes="auto")`` (poles,
stabilisation, clustering, evidence, refinement, LSFD, mass-normalised shapes).
Both use the same maximum order (sdypy-EMA's ``pol_order_high`` = modalid's
``max_order``, pole pairs).  The check "same physical modes": modalid finds
every true mode and nothing else, sdypy-EMA's poles (picked at the true
frequencies) and modalid's agree within 1e-3 in frequency.

Usage::

    .venv/bin/pip install -e '.[bench]'
    .venv/bin/python benchmarks/bench_fit.py [--orders 100 200] [--sets beam racket] [--repeat 1]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

N_POINTS = 60
DF = 0.5
F_MAX = 1500.0
LENGTH_M = 1.0
NOISE = 1e-3


def beam_truth():
    """Free-free Euler-Bernoulli beam (aluminium-like), modes below 1.5 kHz."""
    bl = np.array([4.730041, 7.853205, 10.995608, 14.137165, 17.278760, 20.420352, 23.561945, 26.703538,
                   29.845130, 32.986723, 36.128316, 39.269908, 42.411501, 45.553093])
    # EI / (rho A) chosen so that mode 1 is at 20 Hz
    c = 2 * np.pi * 20.0 / bl[0] ** 2
    fn = c * bl ** 2 / (2 * np.pi)
    fn = fn[fn < 0.95 * F_MAX]
    mass = 0.5
    x = np.linspace(0, LENGTH_M, N_POINTS)
    shapes = []
    for b in bl[:fn.size]:
        k = b / LENGTH_M
        s = (np.cosh(b) - np.cos(b)) / (np.sinh(b) - np.sin(b))
        w = np.cosh(k * x) + np.cos(k * x) - s * (np.sinh(k * x) + np.sin(k * x))
        shapes.append(w / np.sqrt(mass / N_POINTS * np.sum(w ** 2)))   # ~mass-normalised
    zeta = 0.004 + 0.006 * np.linspace(0, 1, fn.size)
    return fn, zeta, np.array(shapes).T, x, mass


def make_data(path, seed=7):
    """The beam set (module docstring) as .npz: f, H (n_points, n_freq), fn, zeta, x, y, j, band."""
    from modalid.synth import synthesize_real
    fn, zeta, phi, x, mass = beam_truth()
    f = np.arange(1, int(F_MAX / DF) + 1) * DF
    j = 0                                                  # hammer point (the free end: no mode has a node there)
    H = synthesize_real(f, fn, zeta, phi, phi[[j]], "accelerance", lower_residual=np.full((N_POINTS, 1), 1 / mass))
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(np.abs(H) ** 2))
    H = H + NOISE * rms * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    np.savez(path, f=f, H=H[:, :, 0].T, fn=fn, zeta=zeta, x=x, y=np.zeros_like(x), j=j, band=[10.0, F_MAX],
             roving=False)


def make_racket(path):
    """The racket set (module docstring) as .npz, the hammer roving (H rows: hammer points, one accelerometer)."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))     # the repository: tests.support
    from tests.support.racket_sets import EOS, racket_set
    s, truth = racket_set(EOS, n_face=48, n_frame=11)
    j = len(s.input_point_id) - 1                          # the accelerometer point is the last hammer point
    np.savez(path, f=s.frequency_hz, H=s.frf[:, 0, :].T, fn=truth["frequency_hz"], zeta=truth["damping_ratio"],
             x=s.point_xy_m[:, 0], y=s.point_xy_m[:, 1], j=j, band=[60.0, 1150.0], roving=True)


def child(which, data, order, out):
    d = np.load(data)
    f, H, band = d["f"], d["H"], tuple(d["band"])
    t0 = time.perf_counter()
    if which == "sdypy":
        import sdypy.EMA as EMA
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            m = EMA.Model(H, f, lower=band[0], upper=band[1], pol_order_high=order, frf_form="accelerance",
                          driving_point=int(d["j"]))
            m.get_poles(show_progress=False)
            m.select_closest_poles(list(d["fn"]), f_window=20)
            m.get_constants(whose_poles="own")
            fn, zeta = np.asarray(m.nat_freq, float), np.asarray(m.nat_xi, float)
    else:
        from modalid.data import FrfSet
        from modalid.identify.pipeline import identify
        from modalid.settings import FitSettings
        ids = [str(i + 1) for i in range(H.shape[0])]
        xy = np.c_[d["x"], d["y"]]
        if bool(d["roving"]):                               # one accelerometer (the point j), hammer at every point
            Hs = H.T[:, None, :]
            outs, ins = [ids[int(d["j"])]], ids
        else:                                               # one hammer point j, accelerometer at every point
            Hs = H.T[:, :, None]
            outs, ins = ids, [ids[int(d["j"])]]
        s = FrfSet(f, Hs, np.ones(Hs.shape), outs, ins, ids, xy, ["frame"] * len(ids), frf_kind="accelerance",
                   estimator="imported")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = identify(s, FitSettings(band_hz=band, max_order=order), progress=False)
        fn, zeta = r.natural_frequency_hz, r.damping_ratio
    t = time.perf_counter() - t0
    Path(out).write_text(json.dumps(dict(fit_s=t, fn=list(map(float, fn)), zeta=list(map(float, zeta)))))


def run_child(which, data, order, threads):
    """One child process; ``threads`` None: the environment as it is (minus any thread pinning)."""
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARS}
    if threads is not None:
        env.update({k: str(threads) for k in THREAD_VARS})
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as tmp:
        out = tmp.name
    try:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, __file__, "--child", which, "--data", str(data), "--order", str(order),
                        "--out", out], check=True, env=env, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        res = json.loads(Path(out).read_text())
    finally:
        os.unlink(out)
    res["wall_s"] = wall
    return res


THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def compare(ref, ours, truth_fn):
    """(ok, worst |df|/f): modalid found every true mode and nothing else, and agrees with sdypy-EMA."""
    fo = np.array(ours["fn"])
    ok = fo.size == len(truth_fn) and bool(np.all(np.abs(fo - truth_fn) / truth_fn <= 3e-3))
    worst = 0.0
    for f in ref["fn"]:
        if fo.size:
            worst = max(worst, float(np.min(np.abs(fo - f)) / f))
    ok &= worst <= 1e-3
    return ok, worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orders", type=int, nargs="+", default=[100, 200])
    ap.add_argument("--sets", nargs="+", default=["beam", "racket"], choices=["beam", "racket"])
    ap.add_argument("--repeat", type=int, default=1, help="runs of each process (the best time counts)")
    ap.add_argument("--no-one-thread", action="store_true", help="time the default settings only")
    ap.add_argument("--child", choices=["sdypy", "modalid"])
    ap.add_argument("--data")
    ap.add_argument("--order", type=int)
    ap.add_argument("--out")
    a = ap.parse_args()
    if a.child:
        child(a.child, a.data, a.order, a.out)
        return 0
    all_ok = True
    settings = [("default", None)] + ([] if a.no_one_thread else [("one thread", 1)])
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.sets:
            data = Path(tmp) / f"{name}.npz"
            (make_data if name == "beam" else make_racket)(data)
            d = np.load(data)
            print(f"\n{name}: {d['H'].shape[0]} FRFs x {d['f'].size} lines ({d['f'][0]:g}..{d['f'][-1]:g} Hz), "
                  f"{d['fn'].size} modes; band {d['band'][0]:g}..{d['band'][1]:g} Hz")
            for order in a.orders:
                row = []
                for label, threads in settings:
                    best = {}
                    for which in ("sdypy", "modalid"):
                        runs = [run_child(which, data, order, threads) for _ in range(a.repeat)]
                        best[which] = min(runs, key=lambda r: r["wall_s"])
                    ok, worst = compare(best["sdypy"], best["modalid"], d["fn"])
                    all_ok &= ok
                    s, m = best["sdypy"], best["modalid"]
                    row.append(f"{label}: sdypy {s['wall_s']:.2f} s, modalid {m['wall_s']:.2f} s, "
                               f"ratio {s['wall_s'] / m['wall_s']:.2f}x (fit {s['fit_s'] / m['fit_s']:.2f}x), "
                               f"same modes {'yes' if ok else 'NO'} (worst |df|/f {worst:.1e}, modalid "
                               f"{len(m['fn'])} modes)")
                print(f"  max order {order}:")
                for r in row:
                    print(f"    {r}")
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
