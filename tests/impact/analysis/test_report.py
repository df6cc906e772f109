"""Measured vs predicted rebound power coefficients: ``impact.analysis.report`` and ``impact report``."""
from __future__ import annotations

import math
import re

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from tests.support.impact_models import is10, is10_properties, modal_from_fields  # noqa: E402

from impact.analysis import report  # noqa: E402
from impact.io import read_rebound_tests  # noqa: E402
from impact.chain import predict  # noqa: E402
from impact.cli import main  # noqa: E402
from impact.conditions import Conditions  # noqa: E402
from impact.timedomain.predict import predict_timedomain  # noqa: E402
from modalid.model.file import write_model  # noqa: E402

# the models here have no dynamic law: the time domain runs on the seed's law (warning expected)
pytestmark = pytest.mark.filterwarnings("ignore:.*has no dynamic law:modalid.errors.PhysicsWarning")

POINTS = np.array([[0.45, 0.0], [0.50, 0.0], [0.55, 0.0], [0.60, 0.0], [0.50, 0.04], [0.52, -0.03]])
SPEEDS = np.array([20.0, 20.0, 25.0, 25.0, 30.0, 30.0])
OFFSETS = np.array([0.02, -0.01, 0.03, 0.0, -0.04, 0.015])


def flexible():
    props = is10_properties()
    return is10(modal=modal_from_fields(props, [150.0, 400.0],
                                        [lambda x, y: 5.0 * (x - 0.47), lambda x, y: 0.9 * y / 0.1346]))


def at_rest(model, points, speeds):
    """e predicted by predict() at each point and speed, racket at rest, free."""
    e = np.empty(len(points))
    for i, (p, v) in enumerate(zip(points, speeds)):
        cond = Conditions(ball_speed_m_per_s=v, racket_speed_m_per_s=0.0, grip="free")
        e[i] = predict(model, p[None, :], cond)["rebound_power"][0]
    return e


def write_tests(path, points, speeds, rebound):
    rows = ["x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s"]
    rows += [f"{float(x)!r},{float(y)!r},{float(v)!r},{float(r)!r}" for (x, y), v, r in zip(points, speeds, rebound)]
    path.write_text("\n".join(rows) + "\n")
    return path


def test_predicted_column_equals_predict_and_the_statistics_are_exact(tmp_path):
    model = flexible()
    e_true = at_rest(model, POINTS, SPEEDS)
    measured = e_true - OFFSETS            # so that difference = predicted - measured = OFFSETS
    csv = write_tests(tmp_path / "reb.csv", POINTS, SPEEDS, measured * SPEEDS)
    tests = read_rebound_tests(csv, model.properties)
    np.testing.assert_allclose(tests.measured_rebound_power, measured, rtol=1e-14)
    rep = report.rebound_report(model, tests)
    np.testing.assert_allclose(rep.predicted["approximate"], e_true, rtol=1e-12)
    np.testing.assert_allclose(rep.difference("approximate"), OFFSETS, atol=1e-12)
    st = rep.stats("approximate")
    assert st["rms"] == pytest.approx(math.sqrt(np.mean(OFFSETS ** 2)), rel=1e-9)
    assert st["bias"] == pytest.approx(np.mean(OFFSETS), abs=1e-12)
    assert st["largest"] == pytest.approx(-0.04, rel=1e-9) and st["index"] == 4
    # the time domain at the same points and speeds
    td = np.concatenate([predict_timedomain(model, POINTS[SPEEDS == v], Conditions(
        ball_speed_m_per_s=v, racket_speed_m_per_s=0.0))["rebound_power"] for v in (20.0, 25.0, 30.0)])
    np.testing.assert_allclose(rep.predicted["timedomain"], td, rtol=1e-12)
    # regions: throat, centre, tip on the axis, off-axis off it
    assert rep.region == ("throat", "centre", "centre", "tip", "off-axis", "centre")
    assert rep.stats("approximate", "throat")["rms"] == pytest.approx(0.02, rel=1e-9)
    # e along the centreline: one curve per distinct speed, each equal to predict at rest
    assert [s for s, _ in rep.centreline["approximate"]] == [20.0, 25.0, 30.0]
    s, p = rep.centreline["approximate"][1]
    cl = np.column_stack([p["x_m"], p["y_m"]])
    np.testing.assert_allclose(p["rebound_power"][::25], at_rest(model, cl[::25], np.full(len(cl[::25]), s)),
                               rtol=1e-12)


def test_a_perfect_model_has_zero_difference(tmp_path):
    model = is10()
    e = at_rest(model, POINTS, SPEEDS)
    rep = report.rebound_report(model, read_rebound_tests(
        write_tests(tmp_path / "r.csv", POINTS, SPEEDS, e * SPEEDS)))
    assert rep.stats("approximate")["rms"] < 1e-12 and abs(rep.stats("approximate")["largest"]) < 1e-12


def reported(tmp_path):
    """The flexible racket, the folder ``impact report`` wrote for its tests, and the predicted e (measured = e -
    OFFSETS)."""
    model = flexible()
    mfile = write_model(tmp_path / "racket.h5", model)
    e = at_rest(model, POINTS, SPEEDS)
    csv = write_tests(tmp_path / "reb.csv", POINTS, SPEEDS, (e - OFFSETS) * SPEEDS)
    out = tmp_path / "rep"
    assert main(["report", str(mfile), "--rebound-tests", str(csv), "-o", str(out)]) == 0
    return model, out, e


def test_impact_report_writes_csv_figures_and_page(tmp_path, capsys):
    import matplotlib.pyplot as plt

    model, out, e = reported(tmp_path)
    assert plt.get_fignums() == []
    assert sorted(p.name for p in out.iterdir()) == ["centreline.png", "index.html", "rebound_report.csv",
                                                     "scatter.png"]
    r = pd.read_csv(out / "rebound_report.csv")
    assert list(r.columns) == ["x_m", "y_m", "inbound_speed_m_per_s", "measured_rebound_power",
                               "predicted_rebound_power_approximate", "predicted_rebound_power_timedomain",
                               "difference_approximate", "difference_timedomain"]
    np.testing.assert_allclose(r["predicted_rebound_power_approximate"], e, rtol=1e-8)
    for m in ("approximate", "timedomain"):
        np.testing.assert_allclose(r[f"difference_{m}"], r[f"predicted_rebound_power_{m}"]
                                   - r["measured_rebound_power"], atol=1e-8)
    page = (out / "index.html").read_text()
    rms = math.sqrt(np.mean(OFFSETS ** 2))
    assert f"approximate: RMS difference (predicted - measured) {rms:.4f}" in page
    assert "largest difference -0.0400" in page
    assert "time domain: RMS difference" in page
    # one statistics table (all tests + 4 regions) and the tests table
    assert page.count("<table>") == 2 and page.count("<tr>") == 2 + 5
    assert page.count('<tr id="row-') == len(POINTS)          # the tests' rows, each linked to its point
    assert len(re.findall(r'src="data:image/png;base64,', page)) == 2
    assert "km/h" in page
    printed = capsys.readouterr().out
    assert f"approximate: RMS {rms:.4f}" in printed and "time domain: RMS" in printed


@pytest.mark.parametrize("body, message", [
    ("x_m,y_m,inbound_speed_m_per_s\n0.5,0,20\n", "missing column(s) 'rebound_speed_m_per_s'"),
    ("x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s\n0.5,0,20,8\n0.5,0,0,1\n",
     "line 3, column 'inbound_speed_m_per_s': must be > 0"),
    ("x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s\n0.5,0,20,-8\n", "must be >= 0"),
    ("x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s\n0.5,0,20,21\n", "cannot give the ball energy"),
    ("x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s\n0.5,0.2,20,8\n", "outside the head ellipse"),
    ("x_m,y_m,inbound_speed_m_per_s,rebound_speed_m_per_s\n0.5,0,abc,8\n", "not a number"),
])
def test_impact_report_refusals_write_nothing(tmp_path, capsys, body, message):
    mfile = write_model(tmp_path / "racket.h5", is10())
    csv = tmp_path / "reb.csv"
    csv.write_text(body)
    out = tmp_path / "rep"
    assert main(["report", str(mfile), "--rebound-tests", str(csv), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "reb.csv" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_centreline_curves_group_shots_at_one_nominal_speed():
    assert report.line_speeds([29.8, 30.3, 30.0, 20.1, 19.9]) == pytest.approx((20.0, 30.0333333333))
    assert report.line_speeds([10, 20, 30, 40, 50, 60]) == (10.0, 35.0, 60.0)


LINKS_JS = """
out.rows = Array.from(document.querySelectorAll("tr[data-point]")).map(tr => {
  const a = tr.querySelector("a[href^='#pt-']"), c = document.getElementById(tr.dataset.point);
  return {row: tr.id, line: a.textContent, href: a.getAttribute("href"), x_m: Number(c.dataset.xM),
          y_m: Number(c.dataset.yM), back: c.parentNode.getAttribute("href"),
          inside: (() => { const b = c.getBBox(); return [b.x + b.width / 2, b.y + b.height / 2]; })()};
});
const e = document.querySelector("svg.face ellipse").getBBox();
out.ellipse = [e.x, e.y, e.width, e.height];
// following a row's link targets its point; hovering the row lights it
const tr = document.querySelectorAll("tr[data-point]")[2];
tr.querySelector("a").click();
await new Promise(r => setTimeout(r, 50));
out.target = document.querySelector(":target") ? document.querySelector(":target").id : null;
tr.dispatchEvent(new Event("mouseenter"));
out.hot = Array.from(document.querySelectorAll("circle.hot")).map(c => c.id);
"""


def test_report_rows_link_to_their_points_on_the_face(tmp_path, capsys):
    from tests.support.browser import run_page

    model, out, _ = reported(tmp_path)
    got = run_page(out / "index.html", LINKS_JS, tmp_path / "browser")
    assert "exception" not in got, got.get("exception")
    assert got["errors"] == []
    rows = got["rows"]
    assert [r["row"] for r in rows] == [f"row-{k}" for k in range(len(POINTS))]
    assert [r["href"] for r in rows] == [f"#pt-{k}" for k in range(len(POINTS))]
    assert [r["back"] for r in rows] == [f"#row-{k}" for k in range(len(POINTS))]
    np.testing.assert_allclose([[r["x_m"], r["y_m"]] for r in rows], POINTS, rtol=0, atol=1e-12)
    # drawn where they are: tip up, across to the right, in millimetres about the head's centre
    props = model.properties
    xc = props.head_center_from_butt_m
    ex, ey, ew, eh = got["ellipse"]
    assert ew == pytest.approx(2000 * props.head_semi_axis_cross_m, rel=1e-4)
    assert eh == pytest.approx(2000 * props.head_semi_axis_long_m, rel=1e-4)
    for r, (x, y) in zip(rows, POINTS):
        cx, cy = r["inside"]
        assert cx == pytest.approx(1000 * y, abs=0.05)
        assert (ey + eh / 2) - cy == pytest.approx(1000 * (x - xc), abs=0.05)
    assert got["target"] == "pt-2" and got["hot"] == ["pt-2"]


def test_report_plot_draws_the_predicted_against_the_measured(tmp_path):
    """ReboundReport.plot(): the scatter holds (measured, predicted) of both methods."""
    import matplotlib.pyplot as plt
    model = flexible()
    e_true = at_rest(model, POINTS, SPEEDS)
    csv = write_tests(tmp_path / "reb.csv", POINTS, SPEEDS, (e_true - OFFSETS) * SPEEDS)
    rep = report.rebound_report(model, read_rebound_tests(csv, model.properties), n_centreline=11)
    figs = rep.plot()
    try:
        assert set(figs) == {"scatter.png", "centreline.png"}
        pts = {(round(float(x), 12), round(float(y), 12)) for ln in figs["scatter.png"].axes[0].get_lines()
               for x, y in zip(ln.get_xdata(), ln.get_ydata())}
        for m in ("approximate", "timedomain"):
            for x, y in zip(rep.measured, rep.predicted[m]):
                assert (round(float(x), 12), round(float(y), 12)) in pts
    finally:
        for f in figs.values():
            plt.close(f)
