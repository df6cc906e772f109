"""Racket comparison: centreline profiles, common-threshold sweet areas, summary.csv, ``impact compare``."""
from __future__ import annotations

import base64
import re

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from tests.support.impact_models import is10, is10_properties, modal_from_fields  # noqa: E402

from impact.analysis import compare, maps  # noqa: E402
from impact.chain import predict  # noqa: E402
from impact.cli import main  # noqa: E402
from impact.conditions import Conditions  # noqa: E402
from modalid.model.file import write_model  # noqa: E402

STEP = 0.006


def light():
    """A lighter racket than IS-10 (TSL-like mass and inertias), rigid frame."""
    return is10(name="light", mass_kg=0.205, cg_from_butt_m=0.372, inertia_cg_kg_m2=0.0093,
                inertia_grip_kg_m2=None, inertia_long_axis_kg_m2=0.00131)


def flexible():
    props = is10_properties()
    return is10(modal=modal_from_fields(props, [150.0], [lambda x, y: 5.0 * (x - 0.47)]))


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_reference_ratios_locations_and_common_threshold():
    models = [is10(), light(), flexible()]
    comp = compare.compare_rackets(models, reference=0, step_m=STEP, n_centreline=21)
    assert comp.reference == "IS-10"
    assert comp.names == ("IS-10", "light", "IS-10 (2)")
    ref_rows = [r for r in comp.summary if r["racket"] == comp.reference]
    assert all(r["ratio_to_reference"] == pytest.approx(1.0, rel=1e-15) for r in ref_rows)
    # the threshold is the reference's V_B at its own head centre, as predict gives it
    p0 = predict(models[0], np.array([[0.5089, 0.0]]), Conditions())
    assert comp.threshold_m_per_s == pytest.approx(float(p0["V_B"][0]), rel=1e-12)
    # every summary value is the prediction at its location, every ratio the quotient
    for name, model in zip(comp.names, models):
        pts = np.array([compare.location_points(model.properties)[k] for k in compare.LOCATIONS])
        p = predict(model, pts, Conditions())
        for r in (r for r in comp.summary if r["racket"] == name and r["location"] != "face"):
            assert r["value"] == pytest.approx(float(p[r["quantity"]][compare.LOCATIONS.index(r["location"])]),
                                               rel=1e-12)
            ref = comp.value(comp.reference, r["location"], r["quantity"])
            assert r["ratio_to_reference"] == pytest.approx(r["value"] / ref, rel=1e-12)
    # the sweet areas use that threshold: recomputing a map with it gives the same area
    fm = maps.face_map(models[1], "V_B", threshold=comp.threshold_m_per_s, step_m=STEP, spots=False)
    assert comp.maps["light"].sweet_area_m2 == pytest.approx(fm.sweet_area_m2, rel=1e-12)
    # top = x_c + 0.6 a, throat = x_c - 0.6 a
    loc = compare.location_points(models[0].properties)
    assert loc["top"][0] == pytest.approx(0.5089 + 0.6 * 0.175) and loc["throat"][0] == pytest.approx(0.5089 - 0.105)


def test_a_racket_against_itself_and_a_separate_reference():
    m = light()
    comp = compare.compare_rackets([m], reference=is10(), step_m=STEP, n_centreline=11)
    assert comp.names == ("IS-10", "light") and comp.reference == "IS-10"
    same = compare.compare_rackets([m, m], reference=1, step_m=STEP, n_centreline=11)
    for r in same.summary:
        assert r["ratio_to_reference"] == pytest.approx(1.0, rel=1e-12)
    # the reference's own sweet area contains its centre, where V_B equals the threshold
    assert same.maps["light"].sweet_area_m2 > 0


def _data_pngs(text):
    return re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)


def test_impact_compare_writes_the_folder_and_a_self_contained_page(tmp_path, capsys):
    import matplotlib.pyplot as plt

    a = write_model(tmp_path / "a.h5", is10())
    b = write_model(tmp_path / "b.h5", light())
    out = tmp_path / "cmp"
    rc = main(["compare", str(a), str(b), "--reference", str(a), "--grid-step-m", str(STEP), "-o", str(out)])
    assert rc == 0
    assert plt.get_fignums() == []
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["e_r_centreline.png", "e_centreline.png", "V_B_centreline.png", "sweet_areas.png", "summary.csv",
         "index.html"])
    s = pd.read_csv(out / "summary.csv")
    assert list(s.columns) == ["racket", "location", "quantity", "value", "ratio_to_reference"]
    assert set(s["location"]) == {"centre", "top", "throat", "face"}
    assert len(s) == 2 * (3 * 3 + 1)
    page = (out / "index.html").read_text()
    pngs = _data_pngs(page)
    assert len(pngs) == 4 and all(base64.b64decode(p)[:4] == b"\x89PNG" for p in pngs)
    assert "<table>" in page and "km/h" in page and "cm\u00b2" in page
    assert not re.search(r'src="(?!data:)', page)          # nothing outside the page
    assert "ratio to reference" in page
    text = capsys.readouterr().out
    assert "light" in text and "sweet area" in text


def test_impact_compare_refusals_leave_no_folder(tmp_path, capsys):
    a = write_model(tmp_path / "a.h5", is10())
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not an hdf5 file")
    out = tmp_path / "cmp"
    assert main(["compare", str(a), str(bad), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "bad.h5" in err and len(err.strip().splitlines()) == 1
    assert main(["compare", str(a), "--reference", str(tmp_path / "missing.h5"), "-o", str(out)]) == 2
    assert "missing.h5" in capsys.readouterr().err
    assert not out.exists()


def test_comparison_plot_draws_every_racket_s_centreline():
    """Comparison.plot() hands itself to its view: one curve per racket with the predicted values."""
    import matplotlib.pyplot as plt
    comp = compare.compare_rackets([is10(), light()], reference=0, step_m=STEP, n_centreline=11)
    figs = comp.plot()
    try:
        assert set(figs) == {"e_r_centreline.png", "e_centreline.png", "V_B_centreline.png", "sweet_areas.png"}
        lines = [ln for ln in figs["V_B_centreline.png"].axes[0].get_lines() if len(ln.get_ydata()) == 11]
        drawn = sorted(np.asarray(ln.get_ydata(), float).tolist() for ln in lines)
        want = sorted(np.asarray(comp.centreline[n]["ball_exit_speed_m_per_s"], float).tolist() for n in comp.names)
        np.testing.assert_allclose(drawn, want, rtol=1e-12)
        assert len(figs["sweet_areas.png"].axes) >= len(comp.names)     # one map per racket (+ colour bar)
    finally:
        for f in figs.values():
            plt.close(f)


def test_face_map_plot_returns_its_axes_with_the_map():
    fm = maps.face_map(is10(), "V_B", step_m=STEP, spots=False)
    ax = fm.plot()
    assert ax.collections, "the map is drawn as filled contours"
