"""The racket comparison's figures and page (``impact compare``): centreline curves (Kawazoe Figs. 9-10),
sweet areas side by side (Fig. 11), the summary table and the differences with their uncertainty."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from impact.analysis.compare import LOCATION_FRACTION
from impact.views import html
from impact.views.plotting import plot_centreline, plot_face_map, round_levels
from modalid.io.table import write_table
from modalid.outputs import OutputSet

FILES = ("e_r_centreline.png", "e_centreline.png", "V_B_centreline.png", "sweet_areas.png", "summary.csv",
         "index.html")
#: the symbols of the summary's quantities
SYMBOLS = {"cor": "e_r", "rebound_power": "e", "ball_exit_speed_m_per_s": "V_B", "sweet_area_m2": "sweet area"}


def figures(comp):
    """The comparison's figures: {file name: matplotlib Figure} (caller closes them)."""
    import matplotlib.pyplot as plt

    figs = {}
    for sym, col in (("e_r", "cor"), ("e", "rebound_power"), ("V_B", "ball_exit_speed_m_per_s")):
        fig, ax = plt.subplots(figsize=(6.8, 4.4))
        profiles = [(n, comp.centreline[n]["x_m"], comp.centreline[n][col], n == comp.reference)
                    for n in comp.names]
        plot_centreline(profiles, sym, ax=ax, title=f"{sym} along the centreline")
        figs[f"{sym}_centreline.png"] = fig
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
    cells = [{"racket": r["racket"], "location": r["location"], "quantity": SYMBOLS.get(r["quantity"], r["quantity"]),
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
    rows = []
    for r in comp.summary:
        rows.append({"racket": r["racket"], "location": r["location"],
                     "quantity": f"{SYMBOLS.get(r['quantity'], r['quantity'])} ({r['quantity']})",
                     "value": html.display(r["quantity"], r["value"]), "ratio": f"{r['ratio_to_reference']:.3f}"})
    ref_props = comp.models[comp.reference].properties
    cond = html.conditions_text(comp.conditions, ref_props.grip_axis_from_butt_m)
    def img(name, caption):
        return f'<figure><img src="{images[name]}" alt="{html.escape(caption)}"><figcaption>' \
               f'{html.escape(caption)}</figcaption></figure>'
    sections = [
        (None, html.paragraph(f"Rackets: {', '.join(comp.names)}; reference: {comp.reference}. Conditions: {cond}.")),
        ("Along the centreline (Kawazoe Figs. 9 and 10)",
         img("e_r_centreline.png", "coefficient of restitution e_r along the long axis")
         + img("e_centreline.png", "rebound power coefficient e along the long axis")
         + img("V_B_centreline.png", "post-impact ball speed V_B along the long axis")),
        ("Sweet areas in terms of V_B (Kawazoe Fig. 11)",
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


def write_outputs(comp, out, summary, columns, uncertainty_rows=None, confidence=None) -> list[Path]:
    """Write the comparison folder ``out`` (:data:`FILES`), all files or none.

    ``summary``: the rows of summary.csv (with the uncertainty columns when ``uncertainty_rows``
    are given, the rows of :func:`impact.views.uncertainty.compare_uncertainty` at ``confidence``).
    """
    import matplotlib.pyplot as plt

    out = Path(out)
    figs = figures(comp)
    try:
        pngs = {name: html.png_bytes(f, dpi=120) for name, f in figs.items()}
        images = {name: html.data_uri(b) for name, b in pngs.items()}
        with OutputSet() as outs:
            for name, png in pngs.items():
                outs.add(out / name).write_bytes(png)
            write_table(outs.add(out / "summary.csv"), {c: [r[c] for r in summary] for c in columns})
            unc_html = None if uncertainty_rows is None else uncertainty_html(uncertainty_rows, confidence)
            html.write_page(outs.add(out / "index.html"), index_html(comp, images, unc_html))
    finally:
        for f in figs.values():
            plt.close(f)
    return [out / f for f in FILES]
