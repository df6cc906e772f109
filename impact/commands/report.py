"""Measured vs predicted rebound power coefficients of a free racket at rest -> DIR.

``impact report RACKET.h5 --rebound-tests REBOUND.csv -o DIR``

REBOUND.csv has columns ``x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s``
(a ball shot at a free racket at rest); e_measured = rebound / inbound.  Both
methods predict e at the same point and ball speed with racket speed 0: the
approximate method (the seed's string-bed law) and the time domain (the string
bed's dynamic law).  Writes into DIR: ``rebound_report.csv`` (x_m, y_m,
inbound_speed_m_per_s, measured_rebound_power,
predicted_rebound_power_approximate, predicted_rebound_power_timedomain,
difference_approximate, difference_timedomain; difference = predicted -
measured), ``scatter.png`` (predicted vs measured with the 1:1 line),
``centreline.png`` (predicted e along the centreline with the measurements) and
a self-contained ``index.html`` with the RMS, the bias and the largest
difference of each method, over all tests and by region (throat, centre, tip,
off-axis; :func:`impact.report.regions`).
With ``--confidence C`` (a model with bootstrap replicas) the approximate
method's predicted e gets its percentile interval: error bars on scatter.png,
a band on centreline.png, ``predicted_rebound_power_approximate_lo`` / ``_hi``
in the CSV, and how many measurements fall inside
(:func:`impact.uncertainty_views.report_uncertainty`).
"""
from __future__ import annotations

from pathlib import Path

FILES = ("rebound_report.csv", "scatter.png", "centreline.png", "index.html")


def configure(p):
    p.add_argument("racket", metavar="RACKET.h5", help="racket model file (with /properties and /stringbed)")
    p.add_argument("--rebound-tests", required=True, metavar="REBOUND.csv",
                   help="rebound tests on the free racket: x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s")
    from impact.commands.predict import add_confidence_argument
    add_confidence_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")


LABELS = {"approximate": "approximate", "timedomain": "time domain"}


def figures(rep):
    """{file name: Figure} of the report (the caller closes them)."""
    import matplotlib.pyplot as plt
    import numpy as np

    from impact.plotting import plot_rebound_centreline, plot_rebound_scatter

    a, t = rep.stats("approximate"), rep.stats("timedomain")
    fig1, ax1 = plt.subplots(figsize=(5.0, 5.0))
    plot_rebound_scatter(rep.measured, rep.predicted["approximate"], ax=ax1,
                         title=f"{rep.racket}: RMS difference {a['rms']:.3f} approximate, {t['rms']:.3f} time domain")
    ax1.plot(rep.measured, rep.predicted["timedomain"], "s", color="C1", mfc="none", label="time domain")
    ax1.lines[0].set_label("approximate")
    ax1.legend(fontsize=8)
    fig2, ax2 = plt.subplots(figsize=(6.8, 4.4))
    lines = [(s, p["x_m"], p["rebound_power"]) for s, p in rep.centreline["approximate"]]
    on_axis = np.abs(rep.tests.y_m) < 1e-9
    plot_rebound_centreline(lines, rep.tests.x_m, rep.measured, rep.tests.inbound_speed_m_per_s, on_axis, ax=ax2,
                            title=f"{rep.racket}: e along the centreline, free racket at rest "
                                  f"(solid approximate, dashed time domain)")
    from impact.plotting import CM
    for k, (s, p) in enumerate(rep.centreline["timedomain"]):
        ax2.plot(CM * np.asarray(p["x_m"]), p["rebound_power"], "--", color=f"C{k % 10}", lw=1)
    return {"scatter.png": fig1, "centreline.png": fig2}


def index_html(rep, images) -> str:
    from impact import html
    from impact.report import METHODS, REGIONS

    t = rep.tests
    rows = []
    d = {m: rep.difference(m) for m in METHODS}
    for i in range(len(t)):
        flags = sorted(set(rep.flags["approximate"][i]) | set(rep.flags["timedomain"][i]))
        rows.append({"line": str(int(t.line[i])), "x": html.length(t.x_m[i]), "y": html.length(t.y_m[i]),
                     "region": rep.region[i], "v": html.speed(t.inbound_speed_m_per_s[i]),
                     "m": f"{rep.measured[i]:.4f}", "pa": f"{rep.predicted['approximate'][i]:.4f}",
                     "pt": f"{rep.predicted['timedomain'][i]:.4f}", "da": f"{d['approximate'][i]:+.4f}",
                     "dt": f"{d['timedomain'][i]:+.4f}", "flags": ";".join(flags)})

    def fmt(v, signed=True):
        return "-" if v != v else (f"{v:+.4f}" if signed else f"{v:.4f}")

    stats_rows = []
    for where in ("all tests",) + REGIONS:
        row = {"where": where}
        for m in METHODS:
            st = rep.stats(m, None if where == "all tests" else where)
            row["n"] = str(st["n"])
            row[f"rms_{m}"] = fmt(st["rms"], False)
            row[f"bias_{m}"] = fmt(st["bias"])
            row[f"max_{m}"] = fmt(st["largest"])
        stats_rows.append(row)
    keys = ["where", "n"] + [f"{q}_{m}" for m in METHODS for q in ("rms", "bias", "max")]
    heads = ["region", "tests"] + [f"{q} ({LABELS[m]})" for m in METHODS
                                   for q in ("RMS difference", "bias", "largest difference")]
    items = [f"tests: {len(t)} from {t.path}"]
    for m in METHODS:
        st = rep.stats(m)
        k = st["index"]
        items.append(f"{LABELS[m]}: RMS difference (predicted - measured) {st['rms']:.4f}, bias {st['bias']:+.4f}, "
                     f"largest difference {st['largest']:+.4f} at x = {html.length(t.x_m[k])}, "
                     f"y = {html.length(t.y_m[k])}, ball {html.speed(t.inbound_speed_m_per_s[k])} "
                     f"(line {int(t.line[k])})")

    def img(name, caption):
        return f'<figure><img src="{images[name]}" alt="{html.escape(caption)}"><figcaption>' \
               f'{html.escape(caption)}</figcaption></figure>'
    sections = [
        (None, html.paragraph(
            f"Racket {rep.racket}: rebound power coefficients measured on the free racket at rest "
            f"(e = rebound speed / inbound speed) against both methods' predictions at the same point and ball "
            f"speed (racket speed 0, free racket): the approximate method on the seed's string-bed law and the "
            f"time domain on the string bed's dynamic law.")),
        ("Agreement", html.items(items)
         + html.table(stats_rows, keys, heads, set())),
        ("Figures", img("scatter.png", "predicted vs measured e; dashed: 1:1")
         + img("centreline.png", "predicted e along the long axis with the measurements")),
        ("Tests (rebound_report.csv)",
         html.table(rows, ["line", "x", "y", "region", "v", "m", "pa", "pt", "da", "dt", "flags"],
                    ["line", "x from the butt", "y", "region", "inbound speed", "measured e",
                     "predicted e (approximate)", "predicted e (time domain)", "difference (approximate)",
                     "difference (time domain)", "flags"], {"flags", "region"})),
    ]
    return html.page(f"Rebound report: {rep.racket}", sections)


def run(args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from impact import html
    from impact.racket import load_racket
    from impact.report import read_rebound_tests, rebound_report
    from modalid.errors import InputError
    from modalid.io.table import write_table
    from modalid.outputs import OutputSet

    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", file=out, place="option -o")
    from modalid.outputs import check_outputs
    check_outputs(out / f for f in FILES)
    model = load_racket(args.racket)
    if args.confidence is not None:
        from impact.uncertainty import require_replicas
        from modalid.data.replicas import check_confidence
        check_confidence(args.confidence)
        require_replicas(model, file=args.racket)
    tests = read_rebound_tests(args.rebound_tests, model.properties)
    rep = rebound_report(model, tests)
    figs = figures(rep)
    ru = None
    table = rep.table()
    if args.confidence is not None:
        from impact.uncertainty_views import draw_report_intervals, report_uncertainty
        ru = report_uncertainty(rep, args.confidence)
        draw_report_intervals(figs, rep, ru)
        table = {**table, "predicted_rebound_power_approximate_lo": ru.lo,
                 "predicted_rebound_power_approximate_hi": ru.hi}
    try:
        pngs = {name: html.png_bytes(f, dpi=120) for name, f in figs.items()}
        images = {name: html.data_uri(b) for name, b in pngs.items()}
        with OutputSet() as outs:
            write_table(outs.add(out / "rebound_report.csv"), table)
            for name, png in pngs.items():
                outs.add(out / name).write_bytes(png)
            html.write_page(outs.add(out / "index.html"), index_html(rep, images))
    finally:
        for f in figs.values():
            plt.close(f)
    print(f"{rep.racket}: {len(tests)} rebound test(s); difference of e (predicted - measured):")
    for m in ("approximate", "timedomain"):
        st = rep.stats(m)
        k = st["index"]
        by = ", ".join(f"{r} {rep.stats(m, r)['rms']:.4f}" for r in ("throat", "centre", "tip", "off-axis")
                       if rep.stats(m, r)["n"])
        print(f"  {LABELS[m]:>12}: RMS {st['rms']:.4f}, bias {st['bias']:+.4f}, largest {st['largest']:+.4f} at "
              f"({tests.x_m[k]:.4f}, {tests.y_m[k]:.4f}) m (line {int(tests.line[k])}); RMS by region: {by}")
    if ru is not None:
        import numpy as np
        print(f"{100 * ru.confidence:g} % intervals of the approximate method's e from {ru.n_replicas} bootstrap "
              f"replicas: the measured e lies inside at {int(ru.inside.sum())} of {len(tests)} test(s); median width "
              f"{float(np.nanmedian(ru.hi - ru.lo)):.4f} (the intervals cover the fit's sampling uncertainty, not "
              f"the method's model error: docs/uncertainty.rst)")
    n_out = sum("speed_outside_tested_range" in f for f in rep.flags["approximate"])
    if n_out:
        print(f"note: {n_out} test(s) outside the string bed's tested speed range (flag speed_outside_tested_range)")
    print(f"wrote {', '.join(str(out / f) for f in FILES)}")
