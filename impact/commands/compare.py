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
(:func:`impact.uncertainty_views.compare_uncertainty`, docs/uncertainty.rst).  Default conditions: the
seed's figures (N_s = 56.9 N m, ball 10 m/s).
"""
from __future__ import annotations

import os
from pathlib import Path

from impact.commands.options import add_condition_arguments, conditions_from_args

FILES = ("e_r_centreline.png", "e_centreline.png", "V_B_centreline.png", "sweet_areas.png", "summary.csv",
         "index.html")


def configure(p):
    from impact.maps import DEFAULT_STEP_M
    p.add_argument("rackets", nargs="+", metavar="RACKET.h5", help="racket model files to compare")
    p.add_argument("--reference", metavar="REF.h5",
                   help="the reference racket (default: the first racket); it may be one of the rackets")
    p.add_argument("--grid-step-m", type=float, default=DEFAULT_STEP_M, metavar="S",
                   help=f"grid step of the sweet-area maps (default {DEFAULT_STEP_M:g} m)")
    add_condition_arguments(p)
    from impact.commands.predict import add_confidence_argument
    add_confidence_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")


def _same_file(a, b) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def figures(comp):
    """The comparison's figures: {file name: matplotlib Figure} (caller closes them)."""
    import matplotlib.pyplot as plt

    from impact.plotting import plot_centreline, plot_face_map, round_levels

    figs = {}
    for sym, col in (("e_r", "cor"), ("e", "rebound_power"), ("V_B", "ball_exit_speed_m_per_s")):
        fig, ax = plt.subplots(figsize=(6.8, 4.4))
        profiles = [(n, comp.centreline[n]["x_m"], comp.centreline[n][col], n == comp.reference)
                    for n in comp.names]
        plot_centreline(profiles, sym, ax=ax, title=f"{sym} along the centreline")
        figs[f"{sym}_centreline.png"] = fig
    import numpy as np

    n = len(comp.names)
    lo = min(float(np.nanmin(comp.maps[k].values)) for k in comp.names)
    hi = max(float(np.nanmax(comp.maps[k].values)) for k in comp.names)
    levels = round_levels(lo, hi, 14) if hi > lo else 14      # one colour scale for every racket, round ticks
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n + 1.2, 5.6), squeeze=False, layout="constrained",
                             sharex=True, sharey=True)      # one length scale: head sizes compare at a glance
    for k, (ax, name) in enumerate(zip(axes[0], comp.names)):
        plot_face_map(comp.maps[name], ax=ax, spots=False, colorbar=k == n - 1, levels=levels,
                      title=f"{name}{' (reference)' if name == comp.reference else ''}\nsweet area "
                            f"{comp.maps[name].sweet_area_m2 * 1e4:.0f} cm\u00b2")
    fig.suptitle(f"Sweet areas: V_B \u2265 {comp.threshold_m_per_s:.2f} m/s (the reference's V_B at its centre)",
                 fontsize=11)
    figs["sweet_areas.png"] = fig
    return figs


def uncertainty_html(rows, confidence) -> str:
    """The comparison page's section on uncertainty (rows of compare_uncertainty)."""
    from impact import html
    sym = {"cor": "e_r", "rebound_power": "e", "ball_exit_speed_m_per_s": "V_B", "sweet_area_m2": "sweet area"}
    cells = [{"racket": r["racket"], "location": r["location"], "quantity": sym.get(r["quantity"], r["quantity"]),
              "ratio": f"{r['ratio_lo']:.3f} to {r['ratio_hi']:.3f}", "exceeds": r["exceeds_uncertainty"]}
             for r in rows if r["exceeds_uncertainty"]]
    return (html.paragraph(f"{100 * confidence:g} % intervals of the ratio to the reference, from the bootstrap "
                           f"replicas of both rackets propagated jointly through the chain; a difference exceeds "
                           f"its uncertainty when the interval of the difference excludes 0.")
            + html.table(cells, ["racket", "location", "quantity", "ratio", "exceeds"],
                         ["racket", "location", "quantity", "ratio interval", "exceeds its uncertainty"],
                         {"racket", "location", "quantity", "exceeds"}))


def index_html(comp, images, uncertainty=None) -> str:
    """The comparison page (images: {file name: data URI})."""
    from impact import html
    from impact.compare import LOCATION_FRACTION

    rows = []
    for r in comp.summary:
        sym = {"cor": "e_r", "rebound_power": "e", "ball_exit_speed_m_per_s": "V_B", "sweet_area_m2": "sweet area"}
        rows.append({"racket": r["racket"], "location": r["location"],
                     "quantity": f"{sym.get(r['quantity'], r['quantity'])} ({r['quantity']})",
                     "value": html.display(r["quantity"], r["value"]), "ratio": f"{r['ratio_to_reference']:.3f}"})
    ref_props = comp.models[comp.reference].properties
    cond = html.conditions_text(comp.conditions, ref_props.grip_axis_from_butt_m)
    def img(name, caption):
        return f'<figure><img src="{images[name]}" alt="{html.escape(caption)}"><figcaption>' \
               f'{html.escape(caption)}</figcaption></figure>'
    sections = [
        (None, html.paragraph(f"Rackets: {', '.join(comp.names)}; reference: {comp.reference}. Conditions: {cond}.")),
        ("Along the centreline (seed Figs. 9 and 10)",
         img("e_r_centreline.png", "coefficient of restitution e_r along the long axis")
         + img("e_centreline.png", "rebound power coefficient e along the long axis")
         + img("V_B_centreline.png", "post-impact ball speed V_B along the long axis")),
        ("Sweet areas in terms of V_B (seed Fig. 11)",
         html.paragraph(f"Threshold: {html.speed(comp.threshold_m_per_s)}, the V_B of the reference racket "
                        f"{comp.reference} at its own head centre; the sweet area is where V_B reaches it.")
         + img("sweet_areas.png", "V_B maps; the white line bounds the sweet area")
         + html.table([{"racket": n, "area": html.area(comp.maps[n].sweet_area_m2),
                        "face": f"{100 * comp.maps[n].sweet_fraction:.1f} %"} for n in comp.names],
                      ["racket", "area", "face"], ["racket", "sweet area", "share of the face"], {"racket"})),
        ("Summary (summary.csv)",
         html.paragraph(f"Locations on each racket's long axis: centre = the head centre x_c; top = x_c + "
                        f"{LOCATION_FRACTION:g} a toward the tip; throat = x_c - {LOCATION_FRACTION:g} a (a = the "
                        f"head's semi-axis along the racket); face = the whole head. Ratio = value / the "
                        f"reference racket's value at the same location.")
         + html.table(rows, ["racket", "location", "quantity", "value", "ratio"],
                      ["racket", "location", "quantity", "value", "ratio to reference"],
                      {"racket", "location", "quantity"})),
    ]
    if uncertainty is not None:
        sections.append(("Differences and their uncertainty", uncertainty))
    return html.page("Racket comparison", sections)


def run(args):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from impact import html
    from impact.racket import load_racket
    from impact.compare import SUMMARY_COLUMNS, compare_rackets
    from modalid.errors import InputError
    from modalid.io.table import write_table
    from modalid.outputs import OutputSet

    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", file=out, place="option -o")
    from modalid.outputs import check_outputs
    check_outputs(out / f for f in FILES)
    cond = conditions_from_args(args)
    models = [load_racket(p) for p in args.rackets]
    reference = 0
    if args.reference:
        same = [i for i, p in enumerate(args.rackets) if _same_file(p, args.reference)]
        reference = same[0] if same else load_racket(args.reference)
    from modalid.errors import ToolkitError
    try:
        comp = compare_rackets(models, reference=reference, conditions=cond, step_m=args.grid_step_m)
    except ToolkitError as exc:      # a refusal about one racket names its file
        files = {f"racket '{m.name}'": p for m, p in zip(models, args.rackets)}
        if not isinstance(reference, int):
            files.setdefault(f"racket '{reference.name}'", args.reference)
        where = next((p for k, p in files.items() if (exc.place or "").startswith(k)), None)
        raise (exc.at(file=where) if where else exc) from None
    unc_rows = None
    columns = list(SUMMARY_COLUMNS)
    summary = [dict(r) for r in comp.summary]
    if args.confidence is not None:
        from impact.uncertainty_views import compare_uncertainty
        from modalid.data.replicas import check_confidence
        check_confidence(args.confidence)
        unc_rows, with_reps = compare_uncertainty(comp, args.confidence, step_m=args.grid_step_m)
        extra = ("difference_lo", "difference_hi", "ratio_lo", "ratio_hi", "exceeds_uncertainty")
        for row, u in zip(summary, unc_rows):
            row.update({k: u[k] for k in extra})
        columns += list(extra)
    figs = figures(comp)
    try:
        pngs = {name: html.png_bytes(f, dpi=120) for name, f in figs.items()}
        images = {name: html.data_uri(b) for name, b in pngs.items()}
        with OutputSet() as outs:
            for name, png in pngs.items():
                outs.add(out / name).write_bytes(png)
            write_table(outs.add(out / "summary.csv"), {c: [r[c] for r in summary] for c in columns})
            unc_html = None if unc_rows is None else uncertainty_html(unc_rows, args.confidence)
            html.write_page(outs.add(out / "index.html"), index_html(comp, images, unc_html))
    finally:
        for f in figs.values():
            plt.close(f)
    print(f"compared {len(comp.names)} racket(s) with the reference {comp.reference} "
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
