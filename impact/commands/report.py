"""Measured vs predicted rebound power coefficients of a free racket at rest -> DIR.

``impact report RACKET.h5 --rebound-tests REBOUND.csv -o DIR``

REBOUND.csv has columns ``x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s``
(a ball shot at a free racket at rest); e_measured = rebound / inbound.  Both
methods predict e at the same point and ball speed with racket speed 0: the
approximate method (Kawazoe's string-bed law) and the time domain (the string
bed's dynamic law).  Writes into DIR: ``rebound_report.csv`` (x_m, y_m,
inbound_speed_m_per_s, measured_rebound_power,
predicted_rebound_power_approximate, predicted_rebound_power_timedomain,
difference_approximate, difference_timedomain; difference = predicted -
measured), ``scatter.png`` (predicted vs measured with the 1:1 line),
``centreline.png`` (predicted e along the centreline with the measurements) and
a self-contained ``index.html`` with the RMS, the bias and the largest
difference of each method, over all tests and by region (throat, centre, tip,
off-axis; :func:`impact.analysis.report.regions`).
With ``--confidence C`` (a model with bootstrap replicas) the approximate
method's predicted e gets its percentile interval: error bars on scatter.png,
a band on centreline.png, ``predicted_rebound_power_approximate_lo`` / ``_hi``
in the CSV, and how many measurements fall inside
(:func:`impact.views.uncertainty.report_uncertainty`).
"""
from __future__ import annotations

from impact.commands.options import output_folder

def configure(p):
    p.add_argument("racket", metavar="RACKET.h5", help="racket model file (with /properties and /stringbed)")
    p.add_argument("--rebound-tests", required=True, metavar="REBOUND.csv",
                   help="rebound tests on the free racket: x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s")
    from impact.commands.options import add_confidence_argument
    add_confidence_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")


def run(args):
    import matplotlib
    matplotlib.use("Agg")

    from impact.analysis.report import rebound_report
    from impact.io import read_rebound_tests
    from impact.racket import load_racket
    from impact.views.report_page import FILES, LABELS, figures, write_outputs

    out = output_folder(args.output, FILES)
    model = load_racket(args.racket)
    if args.confidence is not None:
        from impact.analysis.uncertainty import require_replicas
        from modalid.data.replicas import check_confidence
        check_confidence(args.confidence)
        require_replicas(model, file=args.racket)
    tests = read_rebound_tests(args.rebound_tests, model.properties)
    rep = rebound_report(model, tests)
    figs = figures(rep)
    ru = None
    table = rep.table()
    if args.confidence is not None:
        from impact.views.uncertainty import draw_report_intervals, report_uncertainty
        ru = report_uncertainty(rep, args.confidence)
        draw_report_intervals(figs, rep, ru)
        table = {**table, "predicted_rebound_power_approximate_lo": ru.lo,
                 "predicted_rebound_power_approximate_hi": ru.hi}
    write_outputs(rep, out, table, figs)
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
