"""Tables whose rows link to their points on a drawing of the face (HTML anchors, a few lines of script).

:func:`face_svg` draws the head ellipse upright (tip up, as the maps of
``impact map``) with one circle per point; :func:`linked_table` writes a table
whose rows carry ``id="row-<k>"`` and a link to ``#pt-<k>``, the circle of the
same point, which links back to its row.  The CSS ``:target`` rule highlights the
one followed, with no script at all; :data:`SCRIPT` adds highlighting on hover
(row <-> point).  Used by the page of ``impact report``.
"""
from __future__ import annotations

import numpy as np

STYLE = """
svg.face circle { stroke: #222; stroke-width: 0.6; fill-opacity: 0.85; cursor: pointer; }
svg.face circle:target, svg.face circle.hot { stroke: #d00; stroke-width: 2.4; r: 7px; }
tr:target, tr.hot { background: #ffe9a8; }
figure.face { float: right; margin: 0 0 1em 1em; }
"""

SCRIPT = """
document.querySelectorAll("tr[data-point]").forEach(function (tr) {
  var c = document.getElementById(tr.dataset.point);
  if (!c) return;
  tr.addEventListener("mouseenter", function () { c.classList.add("hot"); });
  tr.addEventListener("mouseleave", function () { c.classList.remove("hot"); });
  c.addEventListener("mouseenter", function () { tr.classList.add("hot"); });
  c.addEventListener("mouseleave", function () { tr.classList.remove("hot"); });
});
"""

MM = 1000.0


def face_svg(props, x_m, y_m, titles, colors=None, width_px=300) -> str:
    """An inline SVG of the head ellipse with circle ``pt-<k>`` at point k, linking to ``#row-<k>``.

    Parameters
    ----------
    props : modalid.data.Properties     the head ellipse (x_c, a, b) [m]
    x_m, y_m : arrays (n,)              the points, x from the butt, y across [m]
    titles : sequence of str (n,)       tooltip of each point
    colors : sequence of str (n,), optional   fill of each point
    width_px : int                      drawn width

    Notes
    -----
    Drawing units are millimetres: horizontal = y, vertical = x_c + a - x (the tip up).
    """
    from impact.views.html import escape

    xc, a, b = props.head_center_from_butt_m, props.head_semi_axis_long_m, props.head_semi_axis_cross_m
    pad = 0.012
    w, h = MM * 2 * (b + pad), MM * 2 * (a + pad)
    x0, top = -MM * (b + pad), MM * (xc + a + pad)
    parts = [f'<svg class="face" xmlns="http://www.w3.org/2000/svg" viewBox="{x0:.1f} 0 {w:.1f} {h:.1f}" '
             f'width="{width_px}" height="{width_px * h / w:.0f}" role="img" aria-label="test points on the face">',
             f'<ellipse cx="0" cy="{top - MM * xc:.2f}" rx="{MM * b:.2f}" ry="{MM * a:.2f}" fill="#f4f4f4" '
             f'stroke="#333" stroke-width="1.5"/>',
             f'<line x1="{-MM * b:.2f}" x2="{MM * b:.2f}" y1="{top - MM * xc:.2f}" y2="{top - MM * xc:.2f}" '
             f'stroke="#bbb" stroke-dasharray="3 3"/>']
    colors = ["#4a90d9"] * len(x_m) if colors is None else colors
    for k, (x, y, t, c) in enumerate(zip(np.asarray(x_m, float), np.asarray(y_m, float), titles, colors)):
        parts.append(f'<a href="#row-{k}"><circle id="pt-{k}" cx="{MM * y:.2f}" cy="{top - MM * x:.2f}" r="4.5" '
                     f'fill="{c}" data-x-m="{float(x)!r}" data-y-m="{float(y)!r}"><title>{escape(t)}</title></circle></a>')
    parts.append("</svg>")
    return "".join(parts)


def linked_table(rows, columns, headers, text_columns=(), link_column=None) -> str:
    """:func:`impact.html.table` with row k as ``id="row-<k>"`` and ``link_column`` linking to ``#pt-<k>``."""
    from impact.views.html import escape

    text_columns = set(text_columns)
    link_column = columns[0] if link_column is None else link_column
    head = "".join(f'<th class="{"text" if c in text_columns else ""}">{escape(h)}</th>'
                   for c, h in zip(columns, headers))
    body = []
    for k, r in enumerate(rows):
        cells = []
        for c in columns:
            v = escape(r.get(c, ""))
            if c == link_column:
                v = f'<a href="#pt-{k}" title="show the point on the face">{v}</a>'
            cells.append(f'<td class="{"text" if c in text_columns else ""}">{v}</td>')
        body.append(f'<tr id="row-{k}" data-point="pt-{k}">{"".join(cells)}</tr>')
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"
