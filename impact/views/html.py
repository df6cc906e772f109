"""Self-contained HTML pages: images embedded as base64 PNG, tables, display units.

A page needs no server and no other file: every figure is a ``data:image/png``
URI in an ``<img>`` tag.  Values are SI inside; the helpers here convert for
display only (cm^2 next to m^2, km/h next to m/s, degrees next to radians).
"""
from __future__ import annotations

import base64
import datetime as _dt
import html as _html
import io
import math

from modalid import __version__
from modalid.outputs import FAST_PNG

_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto; max-width: 72em;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.92em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th { background: #eee; } td.text, th.text { text-align: left; }
figure { display: inline-block; margin: 0.6em; vertical-align: top; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #555; max-width: 40em; }
p.small { font-size: 0.85em; color: #666; }
"""


def escape(text) -> str:
    return _html.escape(str(text), quote=True)


# --------------------------------------------------------------------------- display units


def _finite(value):
    """``value`` as a float, or None when it is None, NaN or infinite (shown as "-")."""
    if value is None:
        return None
    v = float(value)
    return v if math.isfinite(v) else None


def fmt(value, digits=4) -> str:
    """A number with ``digits`` significant digits; "-" for NaN / None."""
    v = _finite(value)
    return "-" if v is None else f"{v:.{digits}g}"


def speed(v_m_per_s, digits=4) -> str:
    """'31.64 m/s (113.9 km/h)'."""
    v = _finite(v_m_per_s)
    if v is None:
        return "-"
    return f"{fmt(v, digits)} m/s ({v * 3.6:.1f} km/h)"


def area(a_m2, digits=4) -> str:
    """'412.3 cm^2 (0.04123 m^2)'."""
    a = _finite(a_m2)
    if a is None:
        return "-"
    return f"{a * 1e4:.1f} cm\u00b2 ({fmt(a, digits)} m\u00b2)"


def angle(theta_rad, digits=3) -> str:
    """'4.25\u00b0 (0.0742 rad)'."""
    t = _finite(theta_rad)
    if t is None:
        return "-"
    return f"{math.degrees(t):.2f}\u00b0 ({fmt(t, digits)} rad)"


def length(x_m) -> str:
    """'50.9 cm'."""
    x = _finite(x_m)
    return "-" if x is None else f"{x * 100:.1f} cm"


def display(column, value) -> str:
    """A value of a predictions column in display form, by the column's unit suffix."""
    if column.endswith("_m_per_s"):
        return speed(value)
    if column.endswith("_m2"):
        return area(value)
    if column.endswith("_rad"):
        return angle(value)
    if column.endswith("_s"):
        v = _finite(value)
        return "-" if v is None else f"{v * 1e3:.3g} ms"
    if column.endswith("_j"):
        return "-" if _finite(value) is None else f"{fmt(value)} J"
    if column in ("x_m", "y_m") or column.endswith("_m"):
        return length(value)
    return fmt(value)


# --------------------------------------------------------------------------- pieces


def png_bytes(fig, dpi=110) -> bytes:
    """The figure rendered as PNG bytes."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", pil_kwargs=FAST_PNG)
    return buf.getvalue()


def data_uri(png: bytes) -> str:
    """PNG bytes as a ``data:image/png;base64,...`` URI."""
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def png_data_uri(fig, dpi=110) -> str:
    """The figure as a ``data:image/png;base64,...`` URI."""
    return data_uri(png_bytes(fig, dpi))


def figure(fig, caption="", alt="", close=True, dpi=110) -> str:
    """A ``<figure>`` with the matplotlib figure embedded as PNG (the figure is closed)."""
    try:
        uri = png_data_uri(fig, dpi=dpi)
    finally:
        if close:
            import matplotlib.pyplot as plt
            plt.close(fig)
    cap = f"<figcaption>{escape(caption)}</figcaption>" if caption else ""
    return f'<figure><img src="{uri}" alt="{escape(alt or caption)}">{cap}</figure>'


def table(rows, columns, headers=None, text_columns=()) -> str:
    """An HTML table.

    Parameters
    ----------
    rows : sequence of mappings (column -> already formatted value or any object)
    columns : sequence of str          which keys, in order
    headers : sequence of str, optional  header labels (default: the keys)
    text_columns : set of str          left-aligned columns
    """
    headers = list(headers) if headers is not None else list(columns)
    text_columns = set(text_columns)
    head = "".join(f'<th class="{"text" if c in text_columns else ""}">{escape(h)}</th>'
                   for c, h in zip(columns, headers))
    body = []
    for r in rows:
        cells = "".join(f'<td class="{"text" if c in text_columns else ""}">{escape(r.get(c, ""))}</td>'
                        for c in columns)
        body.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def paragraph(text) -> str:
    return f"<p>{escape(text)}</p>"


def items(lines) -> str:
    return "<ul>" + "".join(f"<li>{escape(s)}</li>" for s in lines) + "</ul>"


def page(title, sections) -> str:
    """A complete HTML document.

    Parameters
    ----------
    title : str
    sections : sequence of (heading or None, html fragment)
    """
    parts = [f"<h1>{escape(title)}</h1>"]
    for heading, body in sections:
        if heading:
            parts.append(f"<h2>{escape(heading)}</h2>")
        parts.append(body)
    stamp = _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()
    parts.append(f'<p class="small">Written by impact (modalid-impact {escape(__version__)}) at {stamp}. '
                 f"Values are computed in SI units and shown in display units.</p>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{escape(title)}</title><style>{_STYLE}</style></head><body>\n"
            + "\n".join(parts) + "\n</body></html>\n")


def write_page(path, text) -> None:
    """Write ``text`` (UTF-8) to ``path`` (give it a temporary path of an OutputSet)."""
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)


def conditions_text(cond, grip_axis_m=None) -> str:
    """The impact conditions in words, display units (for prints, captions and pages)."""
    if cond is None:
        return ""
    parts = [f"ball {speed(cond.ball_speed_m_per_s, 3)}"]
    if cond.racket_speed_m_per_s is not None:
        parts.append(f"racket speed {speed(cond.racket_speed_m_per_s, 3)}")
    else:
        sw = cond.swing
        xg = sw.grip_axis_m if sw.grip_axis_m is not None else grip_axis_m
        grip = f", grip axis {length(xg)}" if xg is not None else ""
        parts.append(f"racket speed from the swing model (N_s = {sw.torque_n_m:g} N m, "
                     f"I_arm = {sw.arm_inertia_kg_m2:g} kg m\u00b2, shoulder to grip {length(sw.shoulder_to_grip_m)}"
                     f"{grip})")
    parts.append("free racket" if cond.grip == "free" else f"hand-held (hand mass {cond.hand_mass_kg:g} kg)")
    parts.append(f"{cond.method} method")
    return "; ".join(parts)
