"""Benchmark: the everyday commands as whole processes, each against a baseline timed in the same run.

    .venv/bin/python benchmarks/bench_commands.py [--repeat 5] [--demo] [--only NAME ...]

The everyday commands' figures (README, Speed), default settings, medians of ``--repeat`` runs (the command and its
baseline in turn, A B A B ..., so that a machine whose speed drifts drifts for both):

=================================  ==========================================================  ======
figure                             baseline (timed in the same run)                            target
=================================  ==========================================================  ======
``modalid --help``                 ``python -c pass``                                          0.2 s
``impact --help``                  ``python -c pass``                                          0.2 s
``impact predict --centerline``    ``python -c "import numpy, h5py"`` (what reading it needs)  0.4 s
1 mm grid to CSV                   ``numpy.savetxt`` of a table of the same shape, ``%.9g``    1.0 s
``modalid fit --plots DIR``        the same fit without ``--plots``                            1.5 x
``modalid stringbed`` (IS-10)      ``python -c "import scipy.optimize"``                       1 s
``modalid stringbed --plots``      the same fit without ``--plots``
``modalid campaign`` (IS-10)       ``python -c "import scipy.optimize"``
``make demo`` (``--demo``)         ``python -c "import numpy, scipy, matplotlib.pyplot"``      10 s
=================================  ==========================================================  ======

It prints, per figure, the command's median, the baseline's, their ratio and the target, and
the machine's load (``os.getloadavg``): the numbers of a shared machine are only comparable
as ratios.  The inputs (IS-10's model and FRF set) are made first from sample_data/is10 in a
temporary folder; nothing is written elsewhere.  No time is asserted.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
IS10 = ROOT / "sample_data" / "is10"
PY = sys.executable
BIN = Path(PY).parent

SAVETXT = """
import sys, numpy as np
n = int(sys.argv[1])
a = np.random.default_rng(0).normal(size=(n, 21))
np.savetxt(sys.argv[2], a, fmt="%.9g", delimiter=",", header=",".join(f"c{k}" for k in range(21)), comments="")
"""


def _tool(name):
    return str(BIN / name)


def _time(argv, env=None) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, cwd=ROOT)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"bench_commands: {' '.join(map(str, argv))} failed: {r.stderr.decode()[-500:]}")
    return dt


def paired(cmd, base, repeat: int, env=None) -> tuple[float, float, float]:
    """(median of cmd, median of base, median of the pairwise ratios), A B A B ... after one warm-up each."""
    _time(cmd, env), _time(base, env)
    a, b = [], []
    for _ in range(repeat):
        a.append(_time(cmd, env))
        b.append(_time(base, env))
    return statistics.median(a), statistics.median(b), statistics.median(x / y for x, y in zip(a, b))


def inputs(tmp: Path) -> dict:
    """IS-10's model and FRF set, made by the toolkit's own commands in ``tmp``."""
    model, frf = tmp / "is10.h5", tmp / "frf.h5"
    subprocess.run([_tool("modalid"), "campaign", str(IS10), "-o", str(model)], check=True, capture_output=True)
    subprocess.run([_tool("modalid"), "frf", str(IS10 / "hammer_test.uff"), "--points", str(IS10 / "points.csv"),
                    "-o", str(frf)], check=True, capture_output=True)
    return {"model": model, "frf": frf}


def figures(tmp: Path, files: dict, demo: bool) -> list[tuple]:
    """(name, command, baseline, target text)."""
    m, frf = str(files["model"]), str(files["frf"])
    n_grid = sum(1 for _ in open(_grid_csv(tmp, m))) - 1
    out = [
        ("modalid --help", [_tool("modalid"), "--help"], [PY, "-c", "pass"], "0.2 s"),
        ("impact --help", [_tool("impact"), "--help"], [PY, "-c", "pass"], "0.2 s"),
        ("impact predict --centerline", [_tool("impact"), "predict", m, "--centerline", "-o", str(tmp / "c.csv")],
         [PY, "-c", "import numpy, h5py"], "0.4 s"),
        ("1 mm grid to CSV", [_tool("impact"), "predict", m, "--grid-step-m", "0.001", "-o", str(tmp / "g.csv")],
         [PY, "-c", SAVETXT, str(n_grid), str(tmp / "savetxt.csv")], "1.0 s"),
        ("modalid fit --plots", [_tool("modalid"), "fit", frf, "--band-hz", "150", "700", "--plots", str(tmp / "P"),
                                 "-o", str(tmp / "m2.h5")],
         [_tool("modalid"), "fit", frf, "--band-hz", "150", "700", "-o", str(tmp / "m1.h5")], "1.5 x"),
        ("modalid stringbed (IS-10)", [_tool("modalid"), "stringbed", str(IS10 / "cor_tests.csv"), "--static",
                                       str(IS10 / "static_tests.csv"), "-o", str(tmp / "sb.h5")],
         [PY, "-c", "import scipy.optimize"], "1 s"),
        ("modalid stringbed --plots", [_tool("modalid"), "stringbed", str(IS10 / "cor_tests.csv"), "--static",
                                       str(IS10 / "static_tests.csv"), "--plots", str(tmp / "SP"),
                                       "-o", str(tmp / "sb2.h5")],
         [_tool("modalid"), "stringbed", str(IS10 / "cor_tests.csv"), "--static", str(IS10 / "static_tests.csv"),
          "-o", str(tmp / "sb3.h5")], ""),
        ("modalid campaign (IS-10)", [_tool("modalid"), "campaign", str(IS10), "-o", str(tmp / "camp.h5")],
         [PY, "-c", "import scipy.optimize"], ""),
    ]
    if demo:
        out.append(("make demo (warm)", [PY, str(ROOT / "sample_data" / "demo.py"), "--out", str(tmp / "demo")],
                    [PY, "-c", "import numpy, scipy, matplotlib.pyplot"], "10 s"))
    return out


def _grid_csv(tmp: Path, model: str) -> Path:
    p = tmp / "g0.csv"
    subprocess.run([_tool("impact"), "predict", model, "--grid-step-m", "0.001", "-o", str(p)], check=True,
                   capture_output=True)
    return p


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--demo", action="store_true", help="also time `make demo`'s script (about 10-60 s a run)")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="figures whose name contains one of these words")
    args = ap.parse_args(argv)
    env = dict(os.environ, MPLBACKEND="Agg")
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        env["MODALID_STATE_DIR"] = str(tmp / "state")       # the register of this run, not the user's
        os.environ["MODALID_STATE_DIR"] = env["MODALID_STATE_DIR"]
        files = inputs(tmp)
        print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} CPU(s); "
              f"medians of {args.repeat} runs, whole processes")
        print(f"{'figure':30s} {'command':>9s} {'baseline':>9s} {'ratio':>7s}  target")
        for name, cmd, base, target in figures(tmp, files, args.demo):
            if args.only and not any(w in name for w in args.only):
                continue
            a, b, r = paired([str(c) for c in cmd], [str(c) for c in base], args.repeat, env)
            print(f"{name:30s} {a:8.2f}s {b:8.2f}s {r:6.2f}x  {target}", flush=True)
        print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
