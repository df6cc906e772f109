"""Compare rackets along the centreline and their sweet areas against a reference -> DIR.

``impact compare A.h5 B.h5 ... [--reference REF.h5] [--grid-step-m S] [conditions] -o DIR``

Writes into DIR: ``e_r_centreline.png``, ``e_centreline.png``,
``V_B_centreline.png`` (the seed's Figs. 9-10), ``sweet_areas.png`` (Fig. 11:
V_B maps side by side, threshold = the reference racket's V_B at its own head
centre), ``summary.csv`` (racket, location, quantity, value,
ratio_to_reference) and a self-contained ``index.html``.  Without
``--reference`` the first racket is the reference.  With ``--confidence C``
(rackets built with bootstrap replicas) summary.csv gains ``difference_lo``,
``difference_hi``, ``ratio_lo``, ``ratio_hi`` and ``exceeds_uncertainty`` (yes
when the interval of the difference from the reference excludes 0), and the
command says which differences exceed their uncertainty
(:func:`impact.views.uncertainty.compare_uncertainty`, docs/uncertainty.rst).  Default conditions: the
conditions of Kawazoe's figures (N_s = 56.9 N m, ball 10 m/s).
"""
from __future__ import annotations

from impact.commands.options import (add_condition_arguments, at_racket_file, conditions_from_args, output_folder,
                                     rackets_and_reference)


def configure(p):
    from impact.defaults import DEFAULT_MAP_STEP_M as DEFAULT_STEP_M
    p.add_argument("rackets", nargs="+", metavar="RACKET.h5", help="racket model files to compare")
    p.add_argument("--reference", metavar="REF.h5",
                   help="the reference racket (default: the first racket); it may be one of the rackets")
    p.add_argument("--grid-step-m", type=float, default=DEFAULT_STEP_M, metavar="S",
                   help=f"grid step of the sweet-area maps (default {DEFAULT_STEP_M:g} m)")
    add_condition_arguments(p)
    from impact.commands.options import add_confidence_argument
    add_confidence_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")


def run(args):
    import matplotlib
    matplotlib.use("Agg")

    from impact.analysis.compare import SUMMARY_COLUMNS, compare_rackets
    from impact.views import html
    from impact.views.compare_page import FILES, write_outputs

    out = output_folder(args.output, FILES)
    cond = conditions_from_args(args)
    models, reference = rackets_and_reference(args)
    from modalid.errors import ToolkitError
    try:
        comp = compare_rackets(models, reference=reference, conditions=cond, step_m=args.grid_step_m)
    except ToolkitError as exc:      # a refusal about one racket names its file
        raise at_racket_file(exc, models, reference, args) from None
    unc_rows = None
    columns = list(SUMMARY_COLUMNS)
    summary = [dict(r) for r in comp.summary]
    if args.confidence is not None:
        from impact.views.uncertainty import compare_uncertainty
        from modalid.data.replicas import check_confidence
        check_confidence(args.confidence)
        unc_rows, with_reps = compare_uncertainty(comp, args.confidence, step_m=args.grid_step_m)
        extra = ("difference_lo", "difference_hi", "ratio_lo", "ratio_hi", "exceeds_uncertainty")
        for row, u in zip(summary, unc_rows):
            row.update({k: u[k] for k in extra})
        columns += list(extra)
    write_outputs(comp, out, summary, columns, unc_rows, args.confidence)
    print(f"compared {len(comp.names) - 1} racket(s) with the reference {comp.reference} "
          f"({html.conditions_text(cond)}):")
    for name in comp.names:
        vb = [r for r in comp.summary if r["racket"] == name and r["quantity"] == "ball_exit_speed_m_per_s"]
        parts = [f"V_B {r['location']} {r['value']:.2f} m/s ({100 * (r['ratio_to_reference'] - 1):+.1f} %)"
                 for r in vb]
        fm = comp.maps[name]
        print(f"  {name}: {', '.join(parts)}; sweet area {fm.sweet_area_m2 * 1e4:.1f} cm^2 ({fm.sweet_area_m2:.5g} m^2)")
    if unc_rows is not None:
        print(f"differences from {comp.reference} within their {100 * args.confidence:g} % uncertainty (replicas of "
              f"{', '.join(with_reps)}; rackets without replicas held fixed):")
        for r in unc_rows:
            if r["exceeds_uncertainty"] and r["quantity"] in ("ball_exit_speed_m_per_s", "sweet_area_m2"):
                what = "V_B" if r["quantity"] == "ball_exit_speed_m_per_s" else "sweet area"
                verdict = "exceeds its uncertainty" if r["exceeds_uncertainty"] == "yes" else "within its uncertainty"
                print(f"  {r['racket']}: {what} {r['location']}: ratio {r['ratio_lo']:.3f}-{r['ratio_hi']:.3f}, "
                      f"{verdict}")
    print(f"sweet-area threshold: V_B >= {comp.threshold_m_per_s:.3f} m/s "
          f"({comp.threshold_m_per_s * 3.6:.1f} km/h), the reference's V_B at its head centre")
    print(f"wrote {', '.join(str(out / f) for f in FILES)}")
