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
in this process (the same ``main`` the console script calls).
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import shlex
import sys
import time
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


def sh(prog: str, *args, quiet=False) -> str:
    """Print and run one command in process; refuse the demo if it fails."""
    if prog == "modalid":
        from modalid.cli import main
    else:
        from impact.cli import main
    argv = [str(a) for a in args]
    print("$", prog, " ".join(shlex.quote(a) for a in argv), flush=True)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf) if quiet else contextlib.nullcontext():
        rc = main(argv)
    if rc not in (0, None):
        if quiet:
            print(buf.getvalue())
        raise SystemExit(f"demo: step failed with exit status {rc}: {prog} {' '.join(argv)}")
    return buf.getvalue()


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
    args = ap.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    written = []
    names = []
    for d in rackets():
        name = d.name
        names.append(name)
        model = out / f"{name}.h5"
        sh("modalid", "campaign", d, "-o", model)
        ci = CONFIDENCE if name == CONFIDENCE_RACKET else []
        pred = out / f"{name}_centreline.csv"
        sh("impact", "predict", model, "--centerline", *CONDITIONS, *ci, "-o", pred, quiet=True)
        mp = out / f"{name}_map.png"
        sh("impact", "map", model, "--quantity", "V_B", *CONDITIONS, *ci, "-o", mp)
        rep = out / f"report_{name}"
        sh("impact", "report", model, "--rebound-tests", d / "rebound_tests.csv", *ci, "-o", rep)
        written += [model, pred, mp, mp.with_suffix(".csv"), rep]
    others = [out / f"{n}.h5" for n in names if n != REFERENCE]
    if (out / f"{REFERENCE}.h5").exists():
        cmp_dir = out / "compare"
        sh("impact", "compare", *others, "--reference", out / f"{REFERENCE}.h5", *CONDITIONS, "-o", cmp_dir)
        written.append(cmp_dir)
    if (out / f"{REFERENCE}.h5").exists():
        import importlib.util
        if importlib.util.find_spec("plotly") is None:
            print("note: out/explore.html skipped: impact explore needs the explore extra "
                  "(pip install 'modalid-impact[explore]')")
        else:
            page = out / "explore.html"
            sh("impact", "explore", *others, "--reference", out / f"{REFERENCE}.h5", "--torque-n-m", "56.9",
               "--ball-speeds", EXPLORE_SPEEDS, "-o", page)
            written.append(page)
    if (out / f"{METHODS_RACKET}.h5").exists():
        methods_dir = out / f"methods_{METHODS_RACKET}"
        sh("impact", "compare-methods", out / f"{METHODS_RACKET}.h5", *CONDITIONS, "-o", methods_dir)
        written.append(methods_dir)
    print("\n".join(numbers(out, names)))
    print(f"\ndemo finished in {time.perf_counter() - t0:.1f} s; outputs in {out}/:")
    for w in written:
        print(f"  {w}{'/' if w.is_dir() else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
