"""Run every benchmark of benchmarks/ in turn (``make bench``).

Each benchmark times the toolkit against a baseline in the same run and prints
the ratio; nothing here asserts a time.  ``bench_commands.py`` times the everyday
commands (``--help``, a centreline prediction, the 1 mm grid to CSV, ``fit --plots``,
``stringbed``, ``campaign``, the demo) as whole processes against their baselines.  ``bench_fit.py`` needs sdypy-EMA, which
``make bench`` installs through the ``bench`` extra.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
BENCHES = [
    ("the everyday commands as whole processes (README, Speed), each against a baseline",
     ["bench_commands.py", "--demo"]),
    ("predictions CSV of the 1 mm grid: write_table vs pandas", ["bench_csv.py"]),
    ("impact predict, 1 mm face grid vs a Python loop", ["bench_predict.py"]),
    ("time-domain impacts, batched vs one solve_ivp per impact", ["bench_timedomain.py"]),
    ("modalid stringbed: the dynamic law vs a solve_ivp fit, start-up, a 10^5-test campaign", ["bench_stringbed.py"]),
    ("modalid fit vs sdypy-EMA, 60 FRFs: a beam and a racket with a close pair", ["bench_fit.py", "--orders", "100", "200"]),
]


def main() -> int:
    failed = []
    for title, args in BENCHES:
        print(f"\n=== {title} ===", flush=True)
        rc = subprocess.call([sys.executable, str(HERE / args[0]), *args[1:]])
        if rc != 0:
            failed.append(args[0])
    if failed:
        print(f"\nbenchmarks that failed to run: {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
