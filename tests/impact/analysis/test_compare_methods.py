"""impact compare-methods: the computation, the page and the CLI (outputs and refusals)."""
from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest

from tests.impact.timedomain.test_engine import is10_props, linear_bed, racket, stringbed  # noqa: E402

from impact.cli import main  # noqa: E402
from impact.analysis.compare_methods import SYMBOLS, compare_methods, quantity, with_beam_modes  # noqa: E402
from impact.conditions import Conditions  # noqa: E402
from modalid.model.file import write_model  # noqa: E402

# these tests exercise the fallback contact law of a string bed without a dynamic law (schema v1)
pytestmark = [pytest.mark.numerics, pytest.mark.filterwarnings("ignore:.*has no dynamic law:modalid.errors.PhysicsWarning")]

COND = Conditions(ball_speed_m_per_s=20.0, racket_speed_m_per_s=0.0)


@pytest.fixture(scope="module")
def beam_cmp():
    m = with_beam_modes(racket(stringbed()), 205.0)
    return compare_methods(m, COND, n_centreline=9, grid_step_m=0.04)


def test_rigid_linear_spring_methods_agree_everywhere():
    cmp = compare_methods(racket(linear_bed(4.0e4)), COND, n_centreline=7, grid_step_m=0.05)
    assert cmp.rigid
    t = cmp.table()
    for sym in ("contact_time_s", "cor", "rebound_power", "ball_exit_speed_m_per_s"):
        ok = np.isfinite(t[f"{sym}_approximate"])
        np.testing.assert_allclose(t[f"{sym}_timedomain"][ok], t[f"{sym}_approximate"][ok], rtol=2e-6)
    assert np.all(np.abs(t["e1_over_e0_timedomain"].dropna()) < 1e-12)
    from impact.views.methods_page import summary_lines
    lines = [ln for ln in summary_lines(cmp) if "E1/E0" in ln]          # no energy in modes a rigid frame has not
    assert lines and all(ln.endswith("(no ratio: both zero)") for ln in lines), lines


def test_beam_like_racket_differences(beam_cmp):
    """Integrated contact lasts longer than Kawazoe's estimate and leaves less energy in the modes."""
    loc = beam_cmp.sets["locations"]
    tc_a, tc_t = quantity(loc["approximate"], "Tc"), quantity(loc["timedomain"], "Tc")
    assert np.all(tc_t > 1.2 * tc_a)
    e1_a, e1_t = quantity(loc["approximate"], "E1/E0"), quantity(loc["timedomain"], "E1/E0")
    assert e1_t[2] < e1_a[2]          # the throat
    assert np.all(e1_t > 0)
    rows = beam_cmp.summary()
    assert {r["quantity"] for r in rows} == set(SYMBOLS)
    assert {"centre", "top", "throat", "face mean", "face, largest |difference|"} <= {r["where"] for r in rows}
    t = beam_cmp.table()
    assert set(t["set"]) == {"centreline", "grid", "locations"}
    np.testing.assert_allclose(t["cor_difference"], t["cor_timedomain"] - t["cor_approximate"])


def test_cli_writes_a_self_contained_page(tmp_path, capsys):
    path = write_model(tmp_path / "r.h5", racket(stringbed()))
    out = tmp_path / "cmp"
    rc = main(["compare-methods", str(path), "--ball-speed-m-per-s", "20", "--racket-speed-m-per-s", "0",
               "--centerline", "7", "--grid-step-m", "0.05", "--beam-modes-hz", "205", "-o", str(out)])
    assert rc == 0
    page = (out / "index.html").read_text()
    assert page.count("data:image/png;base64,") == 12 + 3 + 3     # + force pulses and mode-1 amplitudes
    assert "String bed on the clamped frame" in page
    assert not re.search(r'src="(?!data:)', page)        # nothing external
    table = pd.read_csv(out / "comparison.csv")
    assert {"contact_time_s_approximate", "contact_time_s_timedomain", "e1_over_e0_difference"} <= set(table)
    summary = pd.read_csv(out / "summary.csv")
    assert len(summary) == 5 * 5
    tc = summary[summary.quantity == "Tc"]
    assert set(tc.unit) == {"s"} and tc.approximate.between(1e-3, 1e-2).all()   # SI seconds, not ms
    printed = capsys.readouterr().out
    assert "Tc at throat" in printed and "replaced by a uniform free-free beam's (--beam-modes-hz 205" in printed


@pytest.mark.parametrize("extra,msg", [(["--grid-step-m", "-1"], "--grid-step-m"),
                                       (["--method", "timedomain"], "drop --method"),
                                       (["--centerline", "1"], "--centerline"),
                                       (["--beam-modes-hz", "0"], "--beam-modes-hz"),
                                       (["--ball-speed-m-per-s", "-3"], "--ball-speed-m-per-s")])
def test_cli_refusals_leave_no_output(tmp_path, capsys, extra, msg):
    path = write_model(tmp_path / "r.h5", racket(stringbed()))
    out = tmp_path / "cmp"
    rc = main(["compare-methods", str(path), *extra, "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and msg in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_refuses_a_file_that_is_not_a_model(tmp_path, capsys):
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    rc = main(["compare-methods", str(bad), "-o", str(tmp_path / "o")])
    assert rc == 2 and "bad.h5" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_clamped_check_linear_spring_and_tests():
    """Elastic linear spring on the clamped bed: both methods give pi sqrt(m_B / K); the COR tests are carried."""
    import dataclasses
    sb = dataclasses.replace(linear_bed(3.0e4), tests={"inbound_speed_m_per_s": np.array([10.0, 20.0]),
                                                       "rebound_speed_m_per_s": np.array([9.9, 19.8]),
                                                       "contact_time_s": np.array([0.0043, 0.0044])})
    from impact.analysis.compare_methods import clamped_check
    cl = clamped_check(racket(sb), n_speeds=4)
    tc = np.pi * np.sqrt(0.057 / 3.0e4)
    np.testing.assert_allclose(cl["approximate_contact_time_s"], tc, rtol=1e-6)
    np.testing.assert_allclose(cl["timedomain_contact_time_s"], tc, rtol=1e-6)
    np.testing.assert_allclose(cl["timedomain_cor"], 1.0, atol=1e-8)
    np.testing.assert_allclose(cl["test_cor"], [0.99, 0.99])
    assert np.all(np.isnan(cl["test_peak_force_n"]))


def test_clamped_check_damped_exponential_returns_e_bg():
    from impact.analysis.compare_methods import clamped_check
    cl = clamped_check(racket(stringbed(e_bg=0.8, slope=0.002)))
    np.testing.assert_allclose(cl["timedomain_cor"], cl["e_bg"], rtol=1e-6)
    # the stiffening law integrated lasts longer than its linear-spring approximation, more so at speed
    ratio = cl["timedomain_contact_time_s"] / cl["approximate_contact_time_s"]
    assert np.all(ratio > 1.0) and np.all(ratio[cl["speed_m_per_s"] >= 15] > 1.2) and np.all(np.diff(ratio) > 0)


def test_properties_are_the_racket_s(beam_cmp):
    assert beam_cmp.properties.mass_kg == is10_props().mass_kg


def test_method_comparison_plot_draws_both_methods(beam_cmp):
    """MethodComparison.plot(): both methods' centreline curves, and a refusal of an unknown view."""
    ax = beam_cmp.plot("V_B")
    ys = [np.asarray(ln.get_ydata(), float) for ln in ax.get_lines() if len(ln.get_ydata()) == 9]
    for method in ("approximate", "timedomain"):
        want = beam_cmp.values("centreline", "V_B", method)
        assert any(np.allclose(y, want, rtol=1e-9) for y in ys), method
    with pytest.raises(ValueError, match="centreline"):
        beam_cmp.plot("V_B", what="sideways")
