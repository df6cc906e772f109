"""Maps over the head ellipse: exact cell areas, sweet areas, sweet spots, ``impact map``."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from tests.support.impact_models import is10, is10_properties, modal_from_fields  # noqa: E402

from impact.analysis import maps, sweetspots  # noqa: E402
from impact.chain import predict  # noqa: E402
from impact.cli import main  # noqa: E402
from impact.conditions import Conditions  # noqa: E402
from modalid.model.file import write_model  # noqa: E402

XC, A, B = 0.5089, 0.175, 0.1346
NODE_X = 0.47          # node of the synthetic first mode on the long axis


def flexible():
    """IS-10 with a first mode linear in x (node at NODE_X) and a second mode odd in y."""
    props = is10_properties()
    modal = modal_from_fields(props, [160.0, 420.0],
                              [lambda x, y: 9.0 * (x - NODE_X), lambda x, y: 0.8 * y / B])
    return is10(modal=modal)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("models")
    return {"rigid": write_model(d / "rigid.h5", is10()), "flex": write_model(d / "flex.h5", flexible())}


# --------------------------------------------------------------------------- geometry


def test_cell_areas_add_up_to_the_ellipse_and_match_closed_forms():
    g = maps.map_grid(XC, A, B, 0.004)
    w = maps.ellipse_cell_areas(g.x_m, g.y_m, XC, A, B)
    assert math.fsum(w.ravel()) == pytest.approx(math.pi * A * B, rel=1e-12)
    # a quarter of the ellipse, and the segment beyond x_c + d a: a b (acos d - d sqrt(1 - d^2))
    q = maps.ellipse_cell_areas([XC, XC + 2 * A], [0.0, 2 * B], XC, A, B)
    assert q[0, 0] == pytest.approx(math.pi * A * B / 4, rel=1e-13)
    for d in (-0.7, 0.0, 0.35, 0.9):
        seg = maps.ellipse_cell_areas([XC + d * A, XC + A], [-B, B], XC, A, B)[0, 0]
        assert seg == pytest.approx(A * B * (math.acos(d) - d * math.sqrt(1 - d * d)), rel=1e-12)
    # a cell well inside has its full area, one outside none
    inside = maps.ellipse_cell_areas([XC, XC + 0.01], [0.0, 0.01], XC, A, B)[0, 0]
    assert inside == pytest.approx(1e-4, rel=1e-12)
    assert maps.ellipse_cell_areas([XC + A, XC + A + 0.01], [B, B + 0.01], XC, A, B)[0, 0] == 0.0


def test_grid_nodes_centre_axis_and_evaluation_points_on_the_face():
    props = is10_properties()
    g = maps.grid_for(props, 0.005)
    assert np.any(np.isclose(g.x_m, XC, atol=1e-15)) and np.any(g.y_m == 0.0)
    pts = g.points()
    assert props.on_face(pts[:, 0], pts[:, 1]).all()
    # inside nodes are evaluated where they are
    assert np.array_equal(g.eval_x_m[g.inside], np.broadcast_to(g.x_m, g.inside.shape)[g.inside])
    assert g.needed[g.inside].all()


@pytest.mark.parametrize("step", [0.0025, 0.005, 0.011])
@pytest.mark.parametrize("sense", ["above", "below"])
def test_constant_quantity_has_the_ellipse_as_sweet_area(step, sense):
    g = maps.map_grid(XC, A, B, step)
    vals = np.where(g.needed, 31.7, np.nan)
    area = maps.sweet_area_m2(g, vals, 31.7, sense)
    # stated tolerance: relative 1e-12 (the exact sub-cell areas add up to pi a b to rounding)
    assert area == pytest.approx(math.pi * A * B, rel=1e-12)
    assert maps.sweet_area_m2(g, vals, 31.8 if sense == "above" else 31.6, sense) == 0.0


@pytest.mark.parametrize("r0", [0.3, 0.6, 0.9])
def test_radial_quantity_sweet_area_is_the_inner_ellipse(r0):
    g = maps.map_grid(XC, A, B, 0.0025)
    r2 = ((g.eval_x_m - XC) / A) ** 2 + (g.eval_y_m / B) ** 2
    area_above = maps.sweet_area_m2(g, np.where(g.needed, -r2, np.nan), -r0 ** 2, "above")
    area_below = maps.sweet_area_m2(g, np.where(g.needed, r2, np.nan), r0 ** 2, "below")
    exact = math.pi * A * B * r0 ** 2
    assert area_above == pytest.approx(exact, rel=2e-3)     # stated: 0.2 % at h = 2.5 mm, 4 sub-cells
    assert area_below == pytest.approx(area_above, rel=1e-12)


def test_linear_quantity_sweet_area_is_the_segment_and_converges():
    d = 0.5
    exact = A * B * (math.acos(d) - d * math.sqrt(1 - d * d))
    errs = []
    for step in (0.01, 0.005, 0.0025):
        g = maps.map_grid(XC, A, B, step)
        area = maps.sweet_area_m2(g, np.where(g.needed, g.eval_x_m, np.nan), XC + d * A + 1e-4 * step)
        errs.append(abs(area / exact - 1))
    assert errs[-1] < 2e-4
    assert errs[-1] < errs[0]


def test_threshold_rules():
    q = np.array([10.0, 20.0, 30.0])
    assert maps.resolve_threshold(q, "V_B")[0] == pytest.approx(27.0)          # default 0.9 of the best
    assert maps.resolve_threshold(q, "V_B", fraction=0.5)[0] == pytest.approx(15.0)
    assert maps.resolve_threshold(-q, "twist")[0] == pytest.approx(15.0)       # 0.5 of the largest |twist|
    assert maps.resolve_threshold(q, "e", threshold=12.5) == (12.5, "absolute threshold")
    from modalid.errors import InputError
    with pytest.raises(InputError):
        maps.resolve_threshold(q, "V_B", threshold=1.0, fraction=0.5)
    with pytest.raises(InputError):
        maps.resolve_threshold(q, "V_B", fraction=1.5)


# --------------------------------------------------------------------------- with the engine


def test_rigid_map_of_e_r_is_constant_and_its_sweet_area_is_the_face():
    fm = maps.face_map(is10(), "e_r", threshold_fraction=1.0, step_m=0.005)
    assert np.nanmax(fm.values) == pytest.approx(0.83, abs=1e-12)
    assert fm.sweet_area_m2 == pytest.approx(math.pi * A * B, rel=1e-12)
    node = [s for s in fm.spots if s.key == "mode1_node"]
    assert len(node) == 1 and not node[0].found and "rigid" in node[0].note
    max_cor = [s for s in fm.spots if s.key == "max_cor"][0]
    assert not max_cor.found and "everywhere on the face" in max_cor.note and max_cor.value == pytest.approx(0.83)


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_map_values_are_the_predictions_at_the_grid_points():
    model = flexible()
    cond = Conditions(ball_speed_m_per_s=12.0)
    fm = maps.face_map(model, "V_B", cond, step_m=0.006)
    p = predict(model, fm.grid.points(), cond)
    np.testing.assert_array_equal(fm.prediction["x_m"], fm.grid.points()[:, 0])
    np.testing.assert_allclose(fm.prediction["V_B"], p["V_B"], rtol=1e-12)
    np.testing.assert_allclose(fm.values[fm.grid.needed], p["ball_exit_speed_m_per_s"], rtol=1e-12)


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
@pytest.mark.filterwarnings("ignore:.*has no dynamic law:modalid.errors.PhysicsWarning")
def test_a_time_domain_map_is_the_time_domain_at_the_grid_points():
    """A map by either method goes through the registry with that method's own batch options."""
    model = flexible()
    cond = Conditions(ball_speed_m_per_s=12.0, method="timedomain")
    fm = maps.face_map(model, "V_B", cond, step_m=0.03, spots=False)
    p = predict(model, fm.grid.points(), cond)
    assert fm.prediction.method == "timedomain"
    np.testing.assert_allclose(fm.prediction["V_B"], p["V_B"], rtol=1e-12)


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_sweet_spots_of_a_flexible_racket():
    model = flexible()
    cond = Conditions()
    fm = maps.face_map(model, "V_B", cond, step_m=0.004)
    spots = {s.key: s for s in fm.spots}
    assert spots["mode1_node"].x_m == pytest.approx(NODE_X, abs=1e-6)
    p = model.properties
    x_cop = p.grip_axis_from_butt_m + p.inertia_grip_kg_m2 / (p.mass_kg * (p.cg_from_butt_m - p.grip_axis_from_butt_m))
    assert spots["centre_of_percussion"].x_m == pytest.approx(x_cop, rel=1e-12)
    assert "from the model file" in spots["centre_of_percussion"].note
    # the maxima are the largest predicted values on the face
    for key, col in (("max_cor", "cor"), ("max_rebound_power", "rebound_power"),
                     ("max_ball_exit_speed", "ball_exit_speed_m_per_s")):
        assert spots[key].value == pytest.approx(np.nanmax(fm.prediction[col]), rel=0, abs=0)
    # e_r is largest at the node of the only mode that is zero on the axis there (mode 2 is odd in y)
    assert abs(spots["max_cor"].x_m - NODE_X) <= 0.004 and spots["max_cor"].y_m == 0.0
    # dead spot toward the tip: e = 0 there, e > 0 just inside it
    tip = spots["dead_spot_tip"]
    assert tip.found
    e = predict(model, np.array([[tip.x_m, 0.0], [tip.x_m - 0.005, 0.0]]), cond)["e"]
    assert abs(e[0]) < 1e-6 and e[1] > 0
    assert not spots["dead_spot_throat"].found and "above 0" in spots["dead_spot_throat"].note


def test_centre_of_percussion_without_grip_inertia_uses_the_parallel_axis_rule():
    p = is10_properties(inertia_grip_kg_m2=None)
    s = sweetspots.centre_of_percussion(p)
    d = p.cg_from_butt_m - p.grip_axis_from_butt_m
    # x_grip + (I_GY + M d^2) / (M d) = x_G + I_GY / (M d)
    assert s.x_m == pytest.approx(p.cg_from_butt_m + p.inertia_cg_kg_m2 / (p.mass_kg * d), rel=1e-12)
    assert "parallel-axis" in s.note


# --------------------------------------------------------------------------- the command


def test_impact_map_writes_png_and_csv_equal_to_impact_predict(files, tmp_path, capsys):
    import matplotlib.pyplot as plt

    out = tmp_path / "m" / "MAP.png"
    rc = main(["map", str(files["flex"]), "--grid-step-m", "0.006", "--ball-speed-m-per-s", "15", "-o", str(out)])
    assert rc == 0
    assert plt.get_fignums() == []                      # the figure was closed
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = capsys.readouterr().out
    assert "sweet area:" in text and "cm^2" in text and "m^2" in text and "V_B >=" in text
    assert "node of mode 1 on the long axis: x = 0.4700 m" in text
    assert "centre of percussion" in text and "dead spot toward the tip" in text
    csv = out.with_suffix(".csv")
    m = pd.read_csv(csv)
    assert list(m.columns) == ["x_m", "y_m", "ball_exit_speed_m_per_s"]
    pred_csv = tmp_path / "p.csv"
    assert main(["predict", str(files["flex"]), "--points", str(csv), "--ball-speed-m-per-s", "15",
                 "-o", str(pred_csv)]) == 0
    p = pd.read_csv(pred_csv)
    np.testing.assert_allclose(m["ball_exit_speed_m_per_s"], p["ball_exit_speed_m_per_s"], rtol=1e-8)
    assert not p["flags"].fillna("").str.contains("outside_face").any()


def test_impact_map_rigid_e_r_prints_the_face_area(files, tmp_path, capsys):
    rc = main(["map", str(files["rigid"]), "--quantity", "e_r", "--threshold", "0.83", "--grid-step-m", "0.006",
               "-o", str(tmp_path / "r.png")])
    assert rc == 0
    text = capsys.readouterr().out
    assert f"sweet area: {math.pi * A * B * 1e4:.1f} cm^2" in text and "100.0 % of the face" in text
    assert "none (rigid model" in text
    assert list(pd.read_csv(tmp_path / "r.csv").columns) == ["x_m", "y_m", "cor"]


@pytest.mark.parametrize("argv, message", [
    (["--threshold", "1", "--threshold-fraction", "0.5"], "not allowed with"),
    (["--threshold-fraction", "1.5"], "threshold fraction"),
    (["--quantity", "power"], "invalid choice"),
    (["--grid-step-m", "-0.01"], "grid step"),
    (["--ball-speed-m-per-s", "-3"], "--ball-speed-m-per-s"),
])
def test_impact_map_refusals_write_nothing(files, tmp_path, capsys, argv, message):
    out = tmp_path / "o" / "MAP.png"
    rc = main(["map", str(files["flex"]), *argv, "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not out.parent.exists() or not any(out.parent.iterdir())


def test_impact_map_refuses_a_csv_output_and_a_model_without_string_bed(files, tmp_path, capsys):
    assert main(["map", str(files["flex"]), "-o", str(tmp_path / "MAP.csv")]) == 2
    assert "must end in .png" in capsys.readouterr().err
    bare = write_model(tmp_path / "bare.h5", is10().replace(stringbed=None))
    assert main(["map", str(bare), "-o", str(tmp_path / "b.png")]) == 2
    assert "stringbed" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bare.h5"]


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=40, deadline=None)
@given(a=st.floats(0.08, 0.25), ratio=st.floats(0.5, 1.0), xc=st.floats(0.3, 0.6), rel_step=st.floats(0.02, 0.2),
       gx=st.floats(-50, 50), gy=st.floats(-50, 50), t1=st.floats(-1, 1), t2=st.floats(-1, 1))
def test_sweet_area_bounds_and_monotonicity(a, ratio, xc, rel_step, gx, gy, t1, t2):
    b = a * ratio
    g = maps.map_grid(xc, a, b, rel_step * b)
    w = maps.ellipse_cell_areas(g.x_m, g.y_m, xc, a, b)
    assert math.fsum(w.ravel()) == pytest.approx(math.pi * a * b, rel=1e-12)
    q = np.where(g.needed, gx * (g.eval_x_m - xc) + gy * g.eval_y_m, np.nan)
    span = abs(gx) * a + abs(gy) * b
    lo, hi = sorted((t1 * span, t2 * span))
    a_lo, a_hi = maps.sweet_area_m2(g, q, lo), maps.sweet_area_m2(g, q, hi)
    assert 0.0 <= a_hi <= a_lo <= math.pi * a * b * (1 + 1e-12)
    # the areas above and below a threshold make up the face (a linear field is exact under bilinear interpolation)
    below = maps.sweet_area_m2(g, np.where(g.needed, -q, np.nan), -lo)
    assert a_lo + below >= math.pi * a * b * (1 - 1e-12)
