"""`make demo`: the whole pipeline on the sample lab campaigns, into out/.

For every racket folder of sample_data/ (IS-10, TSL, EOS120A and the 375 g
wooden reference racket):

1. ``modalid campaign sample_data/<name> -o out/<name>.h5``  (hammer records ->
   checked hits -> FRFs -> modes; COR + static tests -> string bed; + properties)
2. ``impact predict out/<name>.h5 --centerline`` at the seed's figure conditions
   (shoulder torque N_s = 56.9 N m, ball 10 m/s) -> out/<name>_centreline.csv
3. ``impact map out/<name>.h5 --quantity V_B`` (same conditions) -> out/<name>_map.png + .csv
4. ``impact report out/<name>.h5 --rebound-tests sample_data/<name>/rebound_tests.csv``
   -> out/report_<name>/

IS-10's campaign.toml asks for a 40-replica bootstrap ([bootstrap] replicas = 40,
docs/uncertainty.rst), so its model carries /modal/replicas and /stringbed/replicas and
its predict, map and report steps add ``--confidence 0.95`` (intervals, the hatched
uncertain sweet area, error bars);

then ``impact compare`` of the three modern rackets against the wooden one ->
out/compare/, ``impact explore`` of all four (ball 10, 20 and 30 m/s, the wooden racket
as the reference) -> out/explore.html, ``impact compare-methods out/is10.h5`` (the seed's approximate
method against the time-domain simulation) -> out/methods_is10/, and a table of the numbers the seed gives: identified
frequencies against Table 2, centre reduced masses against Table 1, IS-10's
V_B against the wooden racket at the centre and the top against +5 % / +14 %.

Each step is the command a user would type; the script prints it and runs it
(the same ``main`` the console script calls).  Every step runs once, and the steps
that do not wait for each other run side by side on the machine's cores
(``--jobs``, default all of them; ``--jobs 1`` runs them one after the other in this
process): the four campaigns, then each racket's predict, map and report as soon as its
model is written, ``compare`` once every model is, ``compare-methods`` once IS-10's is.
Each step's output is printed whole, with its time, when it ends.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import os
import shlex
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

HERE = Path(__file__).resolve().parent
CONDITIONS = ["--torque-n-m", "56.9", "--ball-speed-m-per-s", "10"]   # the seed's figure conditions
REFERENCE = "wood"
METHODS_RACKET = "is10"   # the racket whose two methods the demo compares
CONFIDENCE_RACKET = "is10"   # its campaign.toml has [bootstrap] replicas: predictions with intervals
CONFIDENCE = ["--confidence", "0.95"]
EXPLORE_SPEEDS = "10,20,30"   # the ball speeds the explorer page offers
SEED_TABLE1_REDUCED_MASS_G = {"is10": 179.0, "tsl": 152.0, "eos120a": 206.0}
SEED_TABLE2_HZ = {"is10": (205, 400, 493, 532), "tsl": (200, 474, 557, 581), "eos120a": (137, 322, 391, 605)}
SEED_IS10_OVER_WOOD = {"centre": 0.05, "top": 0.14}


def run_step(prog: str, args, quiet=False) -> tuple[int, str]:
    """Run one command (in this process) and return (exit status, what it printed, with the command and its time)."""
    if prog == "modalid":
        from modalid.cli import main
    else:
        from impact.cli import main
    argv = [str(a) for a in args]
    text = io.StringIO()
    text.write(f"$ {prog} {' '.join(shlex.quote(a) for a in argv)}\n")
    buf = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
        rc = main(argv)
    out = buf.getvalue()
    if not quiet or rc not in (0, None):
        text.write(out)
    text.write(f"  ({time.perf_counter() - t0:.2f} s)\n")
    return (0 if rc is None else int(rc)), text.getvalue()


def racket_steps(d: Path, out: Path) -> list[tuple]:
    """The impact steps of one racket, after its campaign: (prog, args, quiet)."""
    name = d.name
    model = out / f"{name}.h5"
    ci = CONFIDENCE if name == CONFIDENCE_RACKET else []
    return [("impact", ["predict", model, "--centerline", *CONDITIONS, *ci, "-o", out / f"{name}_centreline.csv"], True),
            ("impact", ["map", model, "--quantity", "V_B", *CONDITIONS, *ci, "-o", out / f"{name}_map.png"], False),
            ("impact", ["report", model, "--rebound-tests", d / "rebound_tests.csv", *ci, "-o", out / f"report_{name}"],
             False)]


def run_all(dirs, out: Path, jobs: int) -> None:
    """Every step of the demo, each once; steps that do not depend on each other run in parallel (``jobs`` processes)."""
    names = [d.name for d in dirs]
    campaigns = {d.name: ("modalid", ["campaign", d, "-o", out / f"{d.name}.h5"], False) for d in dirs}
    others = [out / f"{n}.h5" for n in names if n != REFERENCE]
    compare = ("impact", ["compare", *others, "--reference", out / f"{REFERENCE}.h5", *CONDITIONS, "-o",
                          out / "compare"], False)
    methods = ("impact", ["compare-methods", out / f"{METHODS_RACKET}.h5", *CONDITIONS, "-o",
                          out / f"methods_{METHODS_RACKET}"], False)
    explore = ("impact", ["explore", *others, "--reference", out / f"{REFERENCE}.h5", "--torque-n-m", "56.9",
                          "--ball-speeds", EXPLORE_SPEEDS, "-o", out / "explore.html"], True)
    with_explore = REFERENCE in names and _explore_available()
    # the longest campaign (the bootstrap's) first, so that it does not finish last alone
    order = sorted(names, key=lambda n: (n != CONFIDENCE_RACKET, names.index(n)))

    def failed(step, rc):
        raise SystemExit(f"demo: step failed with exit status {rc}: {step[0]} {' '.join(map(str, step[1]))}")

    if jobs <= 1:
        for n in order:
            for step in [campaigns[n]] + racket_steps(_dir(dirs, n), out):
                rc, text = run_step(*step)
                print(text, end="", flush=True)
                if rc:
                    failed(step, rc)
        for step in ([compare] if REFERENCE in names else []) + ([methods] if METHODS_RACKET in names else []) + \
                ([explore] if with_explore else []):
            rc, text = run_step(*step)
            print(text, end="", flush=True)
            if rc:
                failed(step, rc)
        return
    _preload()
    done_models: set = set()
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        running = {pool.submit(run_step, *campaigns[n]): ("campaign", n, campaigns[n]) for n in order}
        later = {"compare": REFERENCE in names, "methods": METHODS_RACKET in names}
        while running:
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in finished:
                kind, name, step = running.pop(fut)
                rc, text = fut.result()
                print(text, end="", flush=True)
                if rc:
                    pool.shutdown(cancel_futures=True)
                    failed(step, rc)
                if kind != "campaign":
                    continue
                done_models.add(name)
                for st in racket_steps(_dir(dirs, name), out):
                    running[pool.submit(run_step, *st)] = ("impact", name, st)
                if later["methods"] and name == METHODS_RACKET:
                    later["methods"] = False
                    running[pool.submit(run_step, *methods)] = ("impact", name, methods)
                if later["compare"] and done_models == set(names):
                    later["compare"] = False
                    running[pool.submit(run_step, *compare)] = ("impact", "compare", compare)
                    if with_explore:
                        running[pool.submit(run_step, *explore)] = ("impact", "explore", explore)


#: what the steps import, loaded once before the worker processes fork (each would import it again)
PRELOAD = ("numpy", "scipy.linalg", "scipy.optimize", "scipy.signal", "h5py", "pandas", "matplotlib.pyplot", "tqdm",
           "modalid.cli", "impact.cli", "impact.chain", "impact.analysis.maps", "impact.analysis.report",
           "impact.analysis.compare", "impact.analysis.uncertainty", "impact.timedomain.predict",
           "modalid.identify.pipeline", "modalid.pipeline.campaign")


def _preload() -> None:
    import importlib
    os.environ.setdefault("MPLBACKEND", "Agg")
    for name in PRELOAD:
        try:
            importlib.import_module(name)
        except ImportError:          # a module that moved: its step imports it itself
            pass


def _dir(dirs, name):
    return next(d for d in dirs if d.name == name)


def _explore_available() -> bool:
    """Whether the explorer can run (the explore extra, plotly); says why not otherwise."""
    import importlib.util
    if importlib.util.find_spec("plotly") is None:
        print("note: out/explore.html skipped: impact explore needs the explore extra "
              "(pip install 'modalid-impact[explore]')")
        return False
    return True


def rackets():
    return sorted((d for d in HERE.iterdir() if (d / "campaign.toml").exists()),
                  key=lambda d: (d.name == REFERENCE, d.name))


def _centre_prediction(csv_path: Path, x_c: float):
    import pandas as pd
    df = pd.read_csv(csv_path)
    return df.iloc[(df["x_m"] - x_c).abs().argmin()]


def numbers(out: Path, names) -> list[str]:
    """The comparison with the seed's tables, from the files the demo wrote."""
    import pandas as pd

    from modalid.model.file import read_model
    lines = ["", "identified frequencies [Hz] (Table 2 of the seed in brackets):"]
    for n in names:
        m = read_model(out / f"{n}.h5", require=("properties", "modal"))
        f = m.modal.natural_frequency_hz
        ref = SEED_TABLE2_HZ.get(n)
        if ref:
            cells = [f"{fi:7.1f} ({r}, {100 * (fi - r) / r:+.2f} %)" for fi, r in zip(f, ref)]
        else:
            cells = [f"{fi:7.1f}" for fi in f]
        lines.append(f"  {m.name:8s} " + "  ".join(cells))
    lines.append("free-racket reduced mass at the head centre [g] (Table 1 in brackets):")
    for n in names:
        m = read_model(out / f"{n}.h5", require=("properties",))
        row = _centre_prediction(out / f"{n}_centreline.csv", m.properties.head_center_from_butt_m)
        mr = 1e3 * float(row["reduced_mass_kg"])
        ref = SEED_TABLE1_REDUCED_MASS_G.get(n)
        lines.append(f"  {m.name:8s} {mr:6.1f}" + (f" ({ref:.0f}, {100 * (mr - ref) / ref:+.1f} %)" if ref else
                                                   "  (no Table-1 value)")
                     + f" at x = {float(row['x_m']):.3f} m")
    summary = out / "compare" / "summary.csv"
    if summary.exists():
        s = pd.read_csv(summary)
        lines.append("IS-10 against the wooden racket, V_B (N_s = 56.9 N m, ball 10 m/s):")
        for loc in ("centre", "top"):
            row = s[(s.racket == "IS-10") & (s.location == loc) & (s.quantity == "ball_exit_speed_m_per_s")]
            ref = s[(s.racket != "IS-10") & (s.location == loc) & (s.quantity == "ball_exit_speed_m_per_s")
                    & (s.ratio_to_reference == 1.0)]
            if len(row):
                r = float(row.ratio_to_reference.iloc[0])
                lines.append(f"  {loc:6s} IS-10 {float(row.value.iloc[0]):.2f} m/s, wood "
                             f"{float(ref.value.iloc[0]) if len(ref) else float('nan'):.2f} m/s: {100 * (r - 1):+.1f} % "
                             f"(seed: {100 * SEED_IS10_OVER_WOOD[loc]:+.0f} %)")
    ci = out / f"{CONFIDENCE_RACKET}_centreline.csv"
    if ci.exists():
        df = pd.read_csv(ci)
        if "rebound_power_lo" in df:
            m = read_model(out / f"{CONFIDENCE_RACKET}.h5", require=("properties",))
            row = _centre_prediction(ci, m.properties.head_center_from_butt_m)
            w = (df["rebound_power_hi"] - df["rebound_power_lo"]).median()
            lines.append(f"{m.name} with 95 % intervals from its 40 bootstrap replicas (modes and string bed jointly): "
                         f"V_B at the centre {row['ball_exit_speed_m_per_s']:.2f} m/s "
                         f"[{row['ball_exit_speed_m_per_s_lo']:.2f}, {row['ball_exit_speed_m_per_s_hi']:.2f}], "
                         f"e {row['rebound_power']:.4f} "
                         f"[{row['rebound_power_lo']:.4f}, {row['rebound_power_hi']:.4f}]; "
                         f"median width of e along the centreline {w:.4f} ({ci})")
    cols = {}
    for n in ("is10", "tsl"):
        p = out / f"{n}_centreline.csv"
        if p.exists() and n in names:
            m = read_model(out / f"{n}.h5", require=("properties",))
            df = pd.read_csv(p)
            cols[n] = ((df["x_m"] - m.properties.head_center_from_butt_m).to_numpy(), df["cor"].to_numpy())
    if len(cols) == 2:
        import numpy as np
        lo = max(cols["is10"][0].min(), cols["tsl"][0].min())
        hi = min(cols["is10"][0].max(), cols["tsl"][0].max())
        d = np.linspace(lo, hi, 81)
        diff = np.interp(d, *cols["is10"]) - np.interp(d, *cols["tsl"])
        lines.append(f"IS-10's e_r above TSL's along the long axis (seed, Fig. 9): at {int(np.sum(diff > 0))} of {d.size} "
                     f"points from {1e3 * lo:+.0f} to {1e3 * hi:+.0f} mm about the head centre, smallest margin "
                     f"{diff.min():+.4f} at {1e3 * d[np.argmin(diff)]:+.0f} mm")
    lines.append("rebound power coefficient e, predicted - measured (sample rebound tests), per method:")
    for n in names:
        rep = out / f"report_{n}" / "rebound_report.csv"
        if not rep.exists():
            continue
        df = pd.read_csv(rep)
        cells = []
        for method in ("approximate", "timedomain"):
            col = f"difference_{method}"
            if col in df:
                d = df[col]
                cells.append(f"{method} RMS {float((d ** 2).mean() ** 0.5):.3f} (bias {float(d.mean()):+.3f}, "
                             f"largest {float(d.abs().max()):.3f})")
        lines.append(f"  {n:8s} " + "; ".join(cells) + f" over {len(df)} test(s)  ({rep})")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out", type=Path)
    ap.add_argument("--jobs", type=int, default=len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
                    else (os.cpu_count() or 1),
                    help="steps run side by side (default: the machine's cores; 1: one after the other)")
    args = ap.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    dirs = rackets()
    names = [d.name for d in dirs]
    run_all(dirs, out, max(1, args.jobs))
    written = []
    for name in names:
        mp = out / f"{name}_map.png"
        written += [out / f"{name}.h5", out / f"{name}_centreline.csv", mp, mp.with_suffix(".csv"),
                    out / f"report_{name}"]
    written += [p for p in (out / "compare", out / f"methods_{METHODS_RACKET}", out / "explore.html") if p.exists()]
    print("\n".join(numbers(out, names)))
    print(f"\ndemo finished in {time.perf_counter() - t0:.1f} s; outputs in {out}/:")
    for w in written:
        print(f"  {w}{'/' if w.is_dir() else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
