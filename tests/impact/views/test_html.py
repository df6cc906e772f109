"""Self-contained HTML pages, display units, and the plot functions (Agg, ax=, closed figures)."""
from __future__ import annotations

import base64
import math
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from tests.support.impact_models import is10_properties  # noqa: E402

from impact.views import html, plotting
from impact.analysis import maps  # noqa: E402
from impact.conditions import Conditions  # noqa: E402


def test_display_units():
    assert html.speed(10.0) == "10 m/s (36.0 km/h)"
    assert html.speed(31.6351) == "31.64 m/s (113.9 km/h)"
    assert html.area(0.0074) == "74.0 cm\u00b2 (0.0074 m\u00b2)"
    assert html.angle(math.radians(4.25)) .startswith("4.25\u00b0 (")
    assert html.length(0.5089) == "50.9 cm"
    assert html.display("contact_time_s", 0.00279344) == "2.79 ms"
    assert html.display("ball_exit_speed_m_per_s", float("nan")) == "-"
    assert html.display("sweet_area_m2", 1e-3) == "10.0 cm\u00b2 (0.001 m\u00b2)"
    assert html.display("cor", 0.83) == "0.83"
    text = html.conditions_text(Conditions(ball_speed_m_per_s=20.0, racket_speed_m_per_s=5.0))
    assert "ball 20 m/s (72.0 km/h)" in text and "racket speed 5 m/s (18.0 km/h)" in text


def test_page_holds_the_table_and_its_images_and_nothing_external():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    fig_html = html.figure(fig, caption="a <line>")
    assert not plt.fignum_exists(fig.number)              # figure() closes it
    rows = [{"racket": "IS-10 & co", "value": html.speed(30.0)}]
    page = html.page("Test <page>", [("Table", html.table(rows, ["racket", "value"], text_columns={"racket"})),
                                     ("Figure", fig_html)])
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert "<table>" in page and "IS-10 &amp; co" in page and "30 m/s (108.0 km/h)" in page
    assert "Test &lt;page&gt;" in page and "a &lt;line&gt;" in page
    uris = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert len(uris) == 1 and base64.b64decode(uris[0])[:8] == b"\x89PNG\r\n\x1a\n"
    assert not re.search(r'(src|href)="(?!data:)', page)


def _synthetic_map(quantity="V_B"):
    """A FaceMap from a synthetic field (no engine): q = 30 - 200 ((x - x_c)^2 + y^2)."""
    props = is10_properties()
    g = maps.grid_for(props, 0.005)
    q = 30.0 - 200.0 * ((g.eval_x_m - props.head_center_from_butt_m) ** 2 + g.eval_y_m ** 2)
    q = np.where(g.needed, q, np.nan)
    T = 27.0
    area = maps.sweet_area_m2(g, q, T)
    from impact.analysis.sweetspots import SweetSpot, centre_of_percussion
    spots = (centre_of_percussion(props), SweetSpot("max_ball_exit_speed", "maximum V_B",
                                                     props.head_center_from_butt_m, 0.0, 30.0, "m/s"),
             SweetSpot("mode1_node", "node of mode 1", math.nan, math.nan, note="rigid"))
    return maps.FaceMap(racket="synthetic", quantity=quantity, column="ball_exit_speed_m_per_s", grid=g, values=q,
                        prediction=None, threshold=T, threshold_rule="absolute threshold", sense="above",
                        sweet_area_m2=area, face_area_m2=g.ellipse_area_m2, spots=spots, properties=props)


def test_the_synthetic_sweet_area_is_the_circle_of_the_threshold():
    fm = _synthetic_map()
    # 30 - 200 r^2 >= 27  <=>  r <= sqrt(0.015) = 0.1225 m, a circle inside the ellipse (r < b < a)
    r = math.sqrt(3.0 / 200.0)
    assert r < fm.grid.semi_axis_cross_m
    assert fm.sweet_area_m2 == pytest.approx(math.pi * r * r, rel=2e-3)


def test_plot_functions_draw_on_the_given_axes():
    fm = _synthetic_map()
    fig, ax = plt.subplots()
    assert plotting.plot_face_map(fm, ax=ax) is ax
    assert ax.get_xlabel() == "y across the face [cm]" and "sweet area" in ax.get_title()
    labels = [t.get_text().rsplit(" (", 1)[0] for t in ax.texts]      # the spots' labels beside the head
    assert "centre of percussion" in labels and "max V_B" in labels and "node of mode 1" not in labels
    fig2, (a1, a2, a3) = plt.subplots(1, 3)
    x = np.linspace(0.33, 0.68, 11)
    assert plotting.plot_centreline([("A", x, 30 - x, True), ("B", x, 29 - x, False)], "V_B", ax=a1) is a1
    assert len(a1.get_lines()) == 2 and a1.get_legend().get_texts()[0].get_text() == "A (reference)"
    assert plotting.plot_rebound_scatter([0.3, 0.4], [0.32, 0.41], ax=a2) is a2
    assert plotting.plot_rebound_centreline([(20.0, x, 0.5 - x / 2)], [0.45, 0.5], [0.27, 0.25], [20.0, 20.0],
                                            [True, False], ax=a3) is a3
    page = html.page("plots", [(None, html.figure(fig)), (None, html.figure(fig2))])
    assert len(re.findall(r'data:image/png;base64,', page)) == 2
    assert plt.get_fignums() == []
