"""The rebound report's figures and page (``impact report``): predicted vs measured e of both methods."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from impact.analysis.report import METHODS, REGIONS
from impact.views import html
from impact.views.plotting import CM, plot_rebound_centreline, plot_rebound_scatter
from modalid.io.table import write_table
from modalid.outputs import OutputSet

FILES = ("rebound_report.csv", "scatter.png", "centreline.png", "index.html")

LABELS = {"approximate": "approximate", "timedomain": "time domain"}


def figures(rep):
    """{file name: Figure} of the report (the caller closes them)."""
    import matplotlib.pyplot as plt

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
    for k, (s, p) in enumerate(rep.centreline["timedomain"]):
        ax2.plot(CM * np.asarray(p["x_m"]), p["rebound_power"], "--", color=f"C{k % 10}", lw=1)
    return {"scatter.png": fig1, "centreline.png": fig2}


def tests_html(rep, rows) -> str:
    """The table of tests, each row linked to its point on a drawing of the face (and back)."""
    from impact.views.face_links import SCRIPT, STYLE, face_svg, linked_table

    t = rep.tests
    d = rep.difference("approximate")
    titles = [f"line {r['line']}: x {r['x']}, y {r['y']}, ball {r['v']}; measured e {r['m']}, predicted "
              f"{r['pa']} (approximate), {r['pt']} (time domain)" for r in rows]
    colors = ["#d9534f" if v > 0 else "#4a90d9" for v in np.nan_to_num(d)]
    svg = face_svg(rep.model.properties, t.x_m, t.y_m, titles, colors)
    table = linked_table(rows, ["line", "x", "y", "region", "v", "m", "pa", "pt", "da", "dt", "flags"],
                         ["line", "x from the butt", "y", "region", "inbound speed", "measured e",
                          "predicted e (approximate)", "predicted e (time domain)", "difference (approximate)",
                          "difference (time domain)", "flags"], {"flags", "region"}, link_column="line")
    caption = ("the tests on the face (tip up); red: the approximate method predicts more than measured, blue: "
               "less. Click a point for its row, a row's line number for its point.")
    return (f"<style>{STYLE}</style><figure class=\"face\">{svg}<figcaption>{html.escape(caption)}</figcaption>"
            f"</figure>{table}<script>{SCRIPT}</script>")


def index_html(rep, images) -> str:
    """The report page (images: {file name: data URI})."""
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
            f"speed (racket speed 0, free racket): the approximate method on Kawazoe's string-bed law and the "
            f"time domain on the string bed's dynamic law.")),
        ("Agreement", html.items(items)
         + html.table(stats_rows, keys, heads, set())),
        ("Figures", img("scatter.png", "predicted vs measured e; dashed: 1:1")
         + img("centreline.png", "predicted e along the long axis with the measurements")),
        ("Tests (rebound_report.csv)", tests_html(rep, rows)),
    ]
    return html.page(f"Rebound report: {rep.racket}", sections)


def write_outputs(rep, out, table, figs) -> list[Path]:
    """Write the report folder ``out`` (:data:`FILES`) from its table and figures, all files or none."""
    import matplotlib.pyplot as plt

    out = Path(out)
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
    return [out / f for f in FILES]
