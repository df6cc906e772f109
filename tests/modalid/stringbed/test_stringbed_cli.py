"""`modalid stringbed`: the model file it writes, the default, and every refusal (exit 2, one line, no file)."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.cli import main
from modalid.data import same
from modalid.errors import PhysicsWarning
from modalid.io.table import write_table
from modalid.inputs import sha256_of
from modalid.model.file import read_model
from modalid.physics.contact import contact_time_of_law as contact_time
from modalid.io.stringbed_tests import read_cor_tests, read_static_tests
from modalid.stringbed.fit import identify_stringbed, synthesize_cor_tests, synthesize_static_tests
from tests.support.paths import DATA

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

COR = DATA / "stringbed" / "cor_tests.csv"
STATIC = DATA / "stringbed" / "static_tests.csv"
HEADER = "inbound_speed_m_per_s,rebound_speed_m_per_s,contact_time_s,peak_force_n"
GOOD_ROWS = ["20.0,16.6,0.00390,830", "25.0,20.8,0.00330,1230", "30.0,24.9,0.00285,1680", "22.0,18.3,0.00365,960"]


def run(argv, capsys):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def test_fit_writes_stringbed_and_ball_with_provenance(tmp_path, capsys):
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", COR, "--static", STATIC, "--ball-mass-kg", 0.058, "--plots", tmp_path / "plots",
                      "-o", out], capsys)
    assert rc == 0, err
    m = read_model(out, require=("stringbed",))
    sb = m.stringbed
    assert m.properties is None and m.modal is None and m.ball.mass_kg == 0.058 and sb.ball_mass_kg == 0.058
    assert m.name == "cor_tests"
    # the CSVs were synthesised from alpha 98 N, beta 57.7 1/m, e_BG 0.83, ball alpha 139 N, beta 70 1/m
    truth = {"alpha_n": 98.0, "beta_per_m": 57.7}
    for k, v in truth.items():
        assert abs(sb.params[k] - v) < 3 * sb.standard_errors[k]
    assert abs(sb.e_bg_intercept - 0.83) < 3 * sb.standard_errors["e_bg_intercept"]
    assert sb.ball_law == "exponential"
    assert abs(sb.ball_params["beta_per_m"] - 70.0) < 3 * sb.standard_errors["ball_beta_per_m"]
    assert sb.covariance_names == ("alpha_n", "beta_per_m", "e_bg_intercept", "ball_alpha_n", "ball_beta_per_m")
    assert np.allclose(np.sqrt(np.diag(sb.covariance)), [sb.standard_errors[n] for n in sb.covariance_names])
    cor = read_cor_tests(COR)
    assert sb.speed_min_m_per_s == cor.inbound_speed_m_per_s.min()
    assert sb.speed_max_m_per_s == cor.inbound_speed_m_per_s.max()
    assert np.array_equal(sb.tests["line"], cor.line) and sb.tests["e_bg"].shape == (len(cor),)
    roles = {s.role: s for s in m.provenance.sources}
    assert roles["cor_tests"].sha256 == sha256_of(COR) and roles["static_tests"].sha256 == sha256_of(STATIC)
    assert m.provenance.settings["law"] == "exponential" and m.provenance.settings["ball_mass_kg"] == 0.058
    assert m.provenance.fit_quality["law_source"] == "combined"
    # the summary names e_BG, the law with errors, the range and the static-vs-dynamic distance
    assert "e_BG = " in o and "alpha_n = " in o and "+-" in o and "tested speeds" in o and "static vs dynamic" in o
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == [
        "stringbed_e_bg.png", "stringbed_force_stiffness.png", "stringbed_static.png",
        "stringbed_timedomain_law.png"]
    # the time domain's law came along, fitted by integrating the same tests
    assert sb.dynamic is not None and "time-domain law (fitted by integrating the tests)" in o
    # the library result is what the file holds, exactly
    fit = identify_stringbed(cor, read_static_tests(STATIC), ball_mass_kg=0.058)
    assert same(fit.stringbed, sb)


def test_default_stringbed_file_reproduces_kawazoe(tmp_path, capsys):
    out = tmp_path / "default.h5"
    rc, o, err = run(["stringbed", "--default", "-o", out], capsys)
    assert rc == 0 and err == ""
    sb = read_model(out, require=("stringbed",)).stringbed
    assert sb.law == "exponential" and sb.params == {"alpha_n": 98.0, "beta_per_m": 57.7}
    assert sb.e_bg_model == "constant" and sb.e_bg_intercept == 0.83
    assert (sb.speed_min_m_per_s, sb.speed_max_m_per_s) == (20.0, 30.0)
    assert "Kawazoe" in sb.source
    for U, Tc in ((20.0, 3.8e-3), (30.0, 2.8e-3)):
        assert abs(float(contact_time(sb.law, sb.params, U, sb.e_bg(U), 0.057, 0.2)) - Tc) <= 1e-4


def test_power_law_and_linear_e_bg(tmp_path, capsys):
    truth = {"k_n_per_m_p": 2.0e6, "exponent": 1.8}
    cols = synthesize_cor_tests("power", truth, (0.88, -0.002), np.linspace(15, 35, 16), seed=2)
    cor = tmp_path / "cor.csv"
    write_table(cor, cols)
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", cor, "--law", "power", "--e-bg-model", "linear", "-o", out], capsys)
    assert rc == 0, err
    sb = read_model(out, require=("stringbed",)).stringbed
    assert sb.law == "power" and sb.e_bg_model == "linear"
    for k, v in truth.items():
        assert abs(sb.params[k] - v) < 3 * sb.standard_errors[k]
    assert abs(sb.e_bg_slope_s_per_m + 0.002) < 3 * sb.standard_errors["e_bg_slope_s_per_m"]
    assert "law power from the dynamic fit" in o


def test_outliers_are_flagged_and_kept_or_excluded(tmp_path, capsys):
    cols = synthesize_cor_tests("exponential", {"alpha_n": 98.0, "beta_per_m": 57.7}, 0.83, np.linspace(16, 34, 14),
                                seed=4, contact_time_noise_s=4e-5)
    cols["contact_time_s"][5] *= 1.25            # a mistriggered timing: 25 % long
    cor = tmp_path / "cor.csv"
    write_table(cor, cols)
    bad_line = 2 + 5                              # header is line 1
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", cor, "-o", out], capsys)
    assert rc == 0 and f"line {bad_line}: contact_time_s" in o and "kept in the fit" in o
    kept = read_model(out, require=("stringbed",)).stringbed
    assert kept.tests["contact_time_outlier"][5] and kept.tests["contact_time_outlier"].sum() == 1
    assert not kept.tests["excluded"].any()
    rc, o, err = run(["stringbed", cor, "--exclude-outliers", "-o", out], capsys)
    assert rc == 0 and "excluded from the fit" in o
    ex = read_model(out, require=("stringbed",)).stringbed
    assert ex.tests["excluded"][5] and ex.tests["excluded"].sum() == 1
    # without the bad test the law is back at the truth and tighter
    assert abs(ex.params["beta_per_m"] - 57.7) < 3 * ex.standard_errors["beta_per_m"]
    assert ex.standard_errors["beta_per_m"] < kept.standard_errors["beta_per_m"]


def test_static_dynamic_disagreement_is_reported_and_warned(tmp_path):
    cols = synthesize_cor_tests("exponential", {"alpha_n": 98.0, "beta_per_m": 57.7}, 0.83, np.linspace(16, 34, 14),
                                seed=4)
    write_table(tmp_path / "cor.csv", cols)
    st = synthesize_static_tests("exponential", {"alpha_n": 98.0, "beta_per_m": 48.0}, np.linspace(0.002, 0.05, 12),
                                 seed=5)
    write_table(tmp_path / "st.csv", st)
    with pytest.warns(PhysicsWarning, match="sigma apart"):
        fit = identify_stringbed(read_cor_tests(tmp_path / "cor.csv"), read_static_tests(tmp_path / "st.csv"))
    d = fit.disagreement
    assert d.sigma > 5 and d.contact_time_relative > 0.03
    assert fit.law_source == "combined" and "static vs dynamic" in fit.summary()
    # choosing the dynamic fit alone ignores the static ball_on_strings points
    fit = identify_stringbed(read_cor_tests(tmp_path / "cor.csv"), read_static_tests(tmp_path / "st.csv"),
                             law_source="dynamic")
    assert fit.static_fit is None and fit.disagreement is None


def test_static_only_law_when_no_contact_times(tmp_path, capsys):
    cor = tmp_path / "cor.csv"
    cor.write_text("inbound_speed_m_per_s,rebound_speed_m_per_s\n20,16.6\n25,20.7\n30,25.0\n")
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", cor, "--static", STATIC, "-o", out], capsys)
    assert rc == 0, err
    sb = read_model(out, require=("stringbed",)).stringbed
    assert "law from the static fit" in sb.source
    assert abs(sb.params["beta_per_m"] - 57.7) < 3 * sb.standard_errors["beta_per_m"]
    assert np.all(np.isnan(sb.tests["contact_time_s"]))


# --------------------------------------------------------------------------- refusals


BAD_COR = [
    # (rows after the header, the line named, words of the message)
    (["0,0,0.004,800"], 2, "speed must be positive"),
    (["20,16.6,0.0039,830", "-21,17,0.0037,900"], 3, "speed must be positive"),
    (["20,0,0.0039,830"], 2, "speed must be positive"),
    (["20,21,0.0039,830"], 2, "faster than the inbound"),
    (["20,16.6,0,830"], 2, "contact time must be positive"),
    (["20,16.6,-0.004,830"], 2, "contact time must be positive"),
    (["20,16.6,3.9,830"], 2, "milliseconds"),
    (["108,90,0.0039,830"], 2, "km/h"),
    (["20,16.6,0.0039,-5"], 2, "peak force must be positive"),
    (["20,16.6,nan,830"], 2, "not a finite number"),
    (["20,NaN,0.0039,830"], 2, "not a finite number"),
    (["20,abc,0.0039,830"], 2, "not a number"),
    (["20,,0.0039,830"], 2, "empty cell"),
]


@pytest.mark.parametrize("rows,line,words", BAD_COR)
def test_bad_cor_rows_are_refused_naming_the_line(tmp_path, capsys, rows, line, words):
    cor = tmp_path / "cor.csv"
    cor.write_text("\n".join([HEADER] + rows + GOOD_ROWS) + "\n")
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", cor, "--plots", tmp_path / "plots", "-o", out], capsys)
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"modalid: error: {cor}: line {line}") and words in err
    assert not out.exists() and not (tmp_path / "plots").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cor.csv"]


def test_missing_cor_column_is_refused(tmp_path, capsys):
    cor = tmp_path / "cor.csv"
    cor.write_text("inbound_speed_m_per_s,contact_time_s\n20,0.004\n")
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", cor, "-o", out], capsys)
    assert rc == 2 and err.count("\n") == 1
    assert f"{cor}: line 1: missing column(s) 'rebound_speed_m_per_s'" in err and not out.exists()


BAD_STATIC = [
    ("force_n,deflection_m,specimen\n10,0.002,ball_on_strings\n20,-0.004,ball_on_strings\n", 3, "deflection"),
    ("force_n,deflection_m,specimen\n10,0.002,ball_on_strings\n20,0.004,strings\n", 3, "specimen 'strings'"),
    ("force_n,deflection_m,specimen\n10,0.002,ball_on_strings\n-90,0.004,ball_on_strings\n", 3, "negative"),
    ("force_n,deflection_m,specimen\nnan,0.002,ball_on_strings\n", 2, "not a finite number"),
    ("force_n,deflection_m\n10,0.002\n", 1, "missing column(s) 'specimen'"),
]


@pytest.mark.parametrize("text,line,words", BAD_STATIC)
def test_bad_static_rows_are_refused_naming_the_line(tmp_path, capsys, text, line, words):
    st = tmp_path / "static.csv"
    st.write_text(text)
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", COR, "--static", st, "-o", out], capsys)
    assert rc == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert f"{st}: line {line}" in err and words in err and not out.exists()


def test_small_negative_load_cell_reading_is_accepted(tmp_path):
    st = tmp_path / "static.csv"
    st.write_text("force_n,deflection_m,specimen\n-0.8,0,ball_on_strings\n70,0.01,ball_on_strings\n"
                  "200,0.02,ball_on_strings\n500,0.03,ball_on_strings\n")
    assert read_static_tests(st).force_n[0] == -0.8


@pytest.mark.parametrize("argv,words", [
    (["--default", COR], "takes no COR.csv"),
    (["--default", "--static", STATIC], "takes no --static"),
    (["--default", "--law", "power"], "takes no --law"),
    ([], "give a COR.csv file of tests, or --default"),
    ([COR, "--ball-mass-kg", "0"], "--ball-mass-kg"),
    ([COR, "--ball-mass-kg", "nan"], "--ball-mass-kg"),
    ([COR, "--law-source", "static"], "needs static ball_on_strings points"),
    ([COR, "--e-bg-model", "quadratic"], "invalid choice"),
    ([COR, "--bootstrap", "1"], "option --bootstrap: needs at least 2 replicas, got 1"),
    ([COR, "--bootstrap", "0"], "option --bootstrap: needs at least 2 replicas, got 0"),
])
def test_bad_arguments_are_refused(tmp_path, capsys, argv, words):
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", *argv, "-o", out], capsys)
    assert rc == 2 and err.count("\n") == 1 and words in err and not out.exists()


def test_no_data_for_the_law_is_refused(tmp_path, capsys):
    cor = tmp_path / "cor.csv"
    cor.write_text("inbound_speed_m_per_s,rebound_speed_m_per_s\n20,16.6\n25,20.7\n30,25.0\n")
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", cor, "-o", out], capsys)
    assert rc == 2 and err.count("\n") == 1
    assert f"{cor}: no contact_time_s values" in err and "--default" in err and not out.exists()


def test_too_few_tests_are_refused(tmp_path, capsys):
    cor = tmp_path / "cor.csv"
    cor.write_text(HEADER + "\n20,16.6,0.0039,830\n25,20.8,0.0033,1230\n")
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", cor, "-o", out], capsys)
    assert rc == 2 and f"{cor}: " in err and "at least 3" in err and not out.exists()


def test_tests_at_one_speed_cannot_determine_the_law(tmp_path, capsys):
    cor = tmp_path / "cor.csv"
    cor.write_text(HEADER + "\n25,20.8,0.00330,1230\n25,20.7,0.00332,1225\n25,20.9,0.00329,1240\n"
                   "25,20.8,0.00331,1228\n")
    out = tmp_path / "sb.h5"
    rc, o, err = run(["stringbed", cor, "-o", out], capsys)
    assert rc == 2 and err.count("\n") == 1 and "degenerate" in err and "wider range of speeds" in err
    assert not out.exists()


def test_a_ball_softer_than_ball_on_strings_is_warned(tmp_path):
    st = synthesize_static_tests("exponential", {"alpha_n": 98.0, "beta_per_m": 57.7}, np.linspace(0.002, 0.044, 12),
                                 seed=1)
    soft = synthesize_static_tests("exponential", {"alpha_n": 60.0, "beta_per_m": 50.0}, np.linspace(0.002, 0.05, 10),
                                   "ball", seed=2)
    write_table(tmp_path / "st.csv", {k: np.concatenate([st[k], soft[k]]) for k in st})
    with pytest.warns(PhysicsWarning, match="ball's own law deflects as much as ball"):
        fit = identify_stringbed(read_cor_tests(COR), read_static_tests(tmp_path / "st.csv"))
    assert fit.stringbed.ball_law == "exponential"


def test_plot_functions_draw_the_fit_on_the_given_axes():
    import matplotlib.pyplot as plt

    from modalid.stringbed.plots import plot_e_bg, plot_force_stiffness, plot_static
    fit = identify_stringbed(read_cor_tests(COR), read_static_tests(STATIC))
    sb = fit.stringbed
    fig, axes = plt.subplots(1, 3)
    assert plot_e_bg(fit, ax=axes[0]) is axes[0]
    fit_line = [ln for ln in axes[0].get_lines() if ln.get_label().startswith("fit")][0]
    np.testing.assert_allclose(fit_line.get_ydata(), sb.e_bg_intercept)
    assert plot_force_stiffness(fit, ax=axes[1]) is axes[1]
    law_line = [ln for ln in axes[1].get_lines() if "(stored)" in ln.get_label()][0]
    K = np.asarray(law_line.get_xdata()) * 1e3
    np.testing.assert_allclose(law_line.get_ydata(), K / sb.params["beta_per_m"] - sb.params["alpha_n"], rtol=1e-9)
    assert plot_static(fit, ax=axes[2]) is axes[2]
    pts = [ln for ln in axes[2].get_lines() if ln.get_label() == "ball (static)"][0]
    assert len(pts.get_xdata()) == int(fit.static.mask("ball").sum())
    plt.close(fig)


def test_stringbed_fit_plot_draws_every_cor_test():
    """StringBedFit.plot(): the e_BG diagnostic holds every COR test at its speed and e_BG."""
    import matplotlib.pyplot as plt
    fit = identify_stringbed(read_cor_tests(COR), read_static_tests(STATIC), ball_mass_kg=0.058, timedomain_law=False)
    ax = fit.plot("e_bg")
    pts = np.concatenate([np.c_[ln.get_xdata(), ln.get_ydata()] for ln in ax.get_lines()
                          if ln.get_linestyle() == "None"])
    want = np.c_[fit.cor.inbound_speed_m_per_s, fit.cor.e_bg]
    assert all(np.any(np.all(np.isclose(pts, w, rtol=1e-12), axis=1)) for w in want)
    assert fit.plot("static", ax=plt.subplots()[1]).get_lines()
    with pytest.raises(ValueError, match="e_bg"):
        fit.plot("sideways")
