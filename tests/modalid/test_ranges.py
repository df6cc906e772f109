"""Physical ranges: what no racket, ball, swing or lab test can have is refused in one line naming the likely
unit mistake; the unusual but possible is warned; docs/ranges.rst and modalid.ranges agree."""
from __future__ import annotations

import re
import shutil
import warnings

import h5py
import numpy as np
import pytest

from tests.support.paths import DATA, REPO, SAMPLE, golden_variant
from tests.support.hammer_truth import FS, POINTS, PULSE_S, REGION, RIGID, TRUTH, XY
from impact.cli import main as impact_main
from modalid.cli import main as modalid_main
from modalid.errors import InputError, PhysicsWarning
from modalid.io.table import write_table
from modalid.ranges import RANGES, check, problem, unusual

GOLDEN = DATA / "golden" / "racket_v1.h5"


def one_error(err, prog):
    lines = [ln for ln in err.splitlines() if ln.strip() and ": error: " in ln]
    assert len(lines) == 1 and "Traceback" not in err, err
    assert err.strip().splitlines()[-1] == lines[0] and len(err.strip().splitlines()) == 1, err
    return lines[0]


# --------------------------------------------------------------------------- the table itself


def test_the_issue_example_ball_mass_in_grams():
    assert problem("ball_mass_kg", 57) == ("57 kg is no tennis ball (56-59.4 g by the ITF rules; possible: at most "
                                           "0.1 kg): grams given as kg? (0.057 kg if so)")


@pytest.mark.parametrize("key, value, words", [
    ("ball_mass_kg", 2.0, "ounces given as kg? (0.056699 kg if so)"),
    ("ball_diameter_m", 67.0, "mm given as m? (0.067 m if so)"),
    ("ball_speed_m_per_s", 108.0, "km/h given as m/s? (30 m/s if so)"),
    ("racket_speed_m_per_s", 90.0, "km/h given as m/s? (25 m/s if so)"),
    ("contact_time_s", 4.2, "milliseconds given as s? (0.0042 s if so)"),
    ("deflection_m", 30.0, "mm given as m? (0.03 m if so)"),
    ("grid_step_m", 5.0, "mm given as m? (0.005 m if so)"),
    ("shoulder_to_grip_m", 68.0, "cm given as m? (0.68 m if so)"),
    ("hand_mass_kg", 1000.0, "grams given as kg? (1 kg if so)"),
    ("point_x_m", 509.0, "mm given as m? (0.509 m if so)"),
])
def test_impossible_values_name_the_unit_mistake(key, value, words):
    assert problem(key, value).endswith(words)


def test_every_quantity_has_consistent_ranges_and_hints():
    for key, r in RANGES.items():
        lo, hi = r.possible
        assert lo < hi and lo <= r.usual[0] <= r.usual[1] <= hi, key
        mid = 0.5 * (r.usual[0] + r.usual[1])
        assert problem(key, mid) is None and unusual(key, mid) is None, key
        assert problem(key, hi * 10 + 1) is not None, key            # far beyond: refused
        for factor, _ in r.mistakes:                  # a unit mistake that leaves the usual range is named
            wrong = mid / factor
            if not r.is_usual(wrong):
                assert "given as" in (problem(key, wrong) or unusual(key, wrong)), (key, factor)


def test_a_boolean_nan_or_text_is_not_a_number():
    for bad in (True, np.bool_(False), float("nan"), float("inf"), "0.057"):
        with pytest.raises(InputError, match="must be a (finite )?number"):
            check("ball_mass_kg", bad, place="x")


def test_docs_page_lists_every_range_with_its_bounds():
    text = (REPO / "docs" / "ranges.rst").read_text()
    for key, r in RANGES.items():
        row = next((ln for ln in text.splitlines() if f"``{key}``" in ln), None)
        assert row is not None, f"docs/ranges.rst has no row for {key}"
        numbers = {float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", row.split(f"``{key}``", 1)[1])}
        for v in (*r.possible, *r.usual):
            assert v in numbers, f"docs/ranges.rst row {key}: {v} missing ({row.strip()})"


# --------------------------------------------------------------------------- options of the commands


@pytest.mark.parametrize("argv, words", [
    (["--ball-speed-m-per-s", "108"], "option --ball-speed-m-per-s: 108 m/s is no ball speed"),
    (["--racket-speed-m-per-s", "120"], "option --racket-speed-m-per-s: 120 m/s is no racket speed"),
    (["--torque-n-m", "5690"], "option --torque-n-m: 5690 N m is no shoulder torque"),
    (["--shoulder-to-grip-m", "68"], "cm given as m? (0.68 m if so)"),
    (["--arm-inertia-kg-m2", "2400"], "kg cm^2 given as kg m^2? (0.24 kg m^2 if so)"),
    (["--grip", "hand", "--hand-mass-kg", "1000"], "grams given as kg? (1 kg if so)"),
    (["--grid-step-m", "5"], "grid step: 5 m is no grid step over a racket face"),
    (["--at", "509,20"], "option --at 509,20: 509 m is no point on a racket"),
    (["--at", "0.5,134"], "134 m is no point on a racket"),
])
def test_impact_options_beyond_any_tennis_are_refused(tmp_path, capsys, argv, words):
    out = tmp_path / "p.csv"
    rc = impact_main(["predict", str(GOLDEN), *argv, "-o", str(out)])
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and words in err and not out.exists(), err


def test_a_ball_speed_in_km_h_refused_also_for_map_and_compare(tmp_path, capsys):
    for cmd in (["map", str(GOLDEN), "-o", str(tmp_path / "m.png")],
                ["compare", str(GOLDEN), "-o", str(tmp_path / "cmp")],
                ["compare-methods", str(GOLDEN), "-o", str(tmp_path / "cm")]):
        rc = impact_main(cmd[:2] + ["--ball-speed-m-per-s", "108"] + cmd[2:])
        err = one_error(capsys.readouterr().err, "impact")
        assert rc == 2 and "km/h given as m/s? (30 m/s if so)" in err
    assert list(tmp_path.iterdir()) == []


def test_a_beam_mode_in_the_wrong_unit_is_refused_before_the_simulation(tmp_path, capsys):
    rc = impact_main(["compare-methods", str(GOLDEN), "--beam-modes-hz", "205000", "-o", str(tmp_path / "cm")])
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and "option --beam-modes-hz: 205000 Hz is no natural frequency of a racket" in err


def test_unusual_conditions_are_warned_and_kept(tmp_path, capsys):
    rc = impact_main(["predict", str(GOLDEN), "--at", "0.5,0", "--racket-speed-m-per-s", "0",
                      "--ball-speed-m-per-s", "0.5", "-o", str(tmp_path / "p.csv")])
    err = capsys.readouterr().err
    assert rc == 0 and "warning: option --ball-speed-m-per-s: 0.5 m/s is unusual for a ball speed" in err


@pytest.mark.parametrize("argv, words", [
    (["stringbed", "--default", "--ball-mass-kg", "57"], "57 kg is no tennis ball (56-59.4 g by the ITF rules"),
    (["stringbed", "--default", "--ball-mass-kg", "2"], "ounces given as kg?"),
])
def test_a_ball_mass_in_grams_is_refused(tmp_path, capsys, argv, words):
    rc = modalid_main([*argv, "-o", str(tmp_path / "sb.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and words in err and "option --ball-mass-kg" in err and list(tmp_path.iterdir()) == []


def test_a_campaign_ball_mass_in_grams_names_the_field(tmp_path, capsys):
    camp = tmp_path / "c"
    shutil.copytree(SAMPLE / "is10", camp, ignore=shutil.ignore_patterns("hammer_test.uff"))
    (camp / "hammer_test.uff").symlink_to(SAMPLE / "is10" / "hammer_test.uff")
    text = (camp / "campaign.toml").read_text()
    text = re.sub(r"ball_mass_kg\s*=\s*[0-9.]+", "ball_mass_kg = 57", text) if "ball_mass_kg" in text else \
        text.replace("[stringbed]", "[stringbed]\nball_mass_kg = 57")
    (camp / "campaign.toml").write_text(text)
    rc = modalid_main(["campaign", str(camp), "-q", "-o", str(tmp_path / "r.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "campaign.toml: [stringbed] ball_mass_kg: 57 kg is no tennis ball" in err


# --------------------------------------------------------------------------- lab tables in the wrong unit


def _scaled_csv(src, dst, column, factor):
    lines = src.read_text().splitlines()
    head = lines[0].split(",")
    k = head.index(column)
    out = [lines[0]]
    for ln in lines[1:]:
        if not ln.strip() or ln.startswith("#"):
            out.append(ln)
            continue
        cells = ln.split(",")
        cells[k] = repr(float(cells[k]) * factor)
        out.append(",".join(cells))
    dst.write_text("\n".join(out) + "\n")
    return dst


@pytest.mark.parametrize("column, factor, words", [
    ("inbound_speed_m_per_s", 3.6, "is no ball speed of a test"),
    ("contact_time_s", 1e3, "milliseconds given as s?"),
])
def test_cor_tests_in_the_wrong_unit_are_refused_with_the_line(tmp_path, capsys, column, factor, words):
    cor = _scaled_csv(SAMPLE / "is10" / "cor_tests.csv", tmp_path / "cor.csv", column, factor)
    if column == "inbound_speed_m_per_s":       # the whole table in km/h
        cor = _scaled_csv(cor, cor, "rebound_speed_m_per_s", 3.6)
    rc = modalid_main(["stringbed", str(cor), "-o", str(tmp_path / "sb.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and re.search(f"cor.csv: line \\d+, column '{column}'", err) and words in err, err


def test_peak_forces_in_kn_are_warned(tmp_path, capsys):
    cor = _scaled_csv(SAMPLE / "is10" / "cor_tests.csv", tmp_path / "cor.csv", "peak_force_n", 1e-3)
    rc = modalid_main(["stringbed", str(cor), "-o", str(tmp_path / "sb.h5")])
    err = capsys.readouterr().err
    assert rc == 0 and "column 'peak_force_n'" in err and "kN given as N?" in err


def test_static_deflections_in_mm_are_refused(tmp_path, capsys):
    st = _scaled_csv(SAMPLE / "is10" / "static_tests.csv", tmp_path / "st.csv", "deflection_m", 1e3)
    rc = modalid_main(["stringbed", str(SAMPLE / "is10" / "cor_tests.csv"), "--static", str(st),
                       "-o", str(tmp_path / "sb.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "st.csv: line" in err and "column 'deflection_m'" in err and "mm given as m?" in err


@pytest.mark.parametrize("column, factor, words", [
    ("inbound_speed_m_per_s", 3.6, "km/h given as m/s?"),
    ("x_m", 1e3, "mm given as m?"),
    ("y_m", 1e2, "no point on a racket"),
])
def test_rebound_tests_in_the_wrong_unit_are_refused(tmp_path, capsys, column, factor, words):
    reb = _scaled_csv(SAMPLE / "is10" / "rebound_tests.csv", tmp_path / "reb.csv", column, factor)
    if column == "inbound_speed_m_per_s":
        reb = _scaled_csv(reb, reb, "rebound_speed_m_per_s", 3.6)
    if column == "y_m":
        reb.write_text(reb.read_text().replace("\n0.", "\n0.", 1))
    out = tmp_path / "rep"
    rc = impact_main(["report", str(GOLDEN), "--rebound-tests", str(reb), "-o", str(out)])
    err = capsys.readouterr().err
    if column == "y_m" and rc == 2 and "outside the head ellipse" in err:
        return       # every y of the sample is 0 but one: the ellipse refuses it first, also one line
    err = one_error(err, "impact")
    assert rc == 2 and "reb.csv: line" in err and words in err and not out.exists(), err


# --------------------------------------------------------------------------- points tables in mm


@pytest.fixture(scope="module")
def hammer(tmp_path_factory):
    from modalid.io.uff import write_uff_time_records
    from modalid.simulate import simulate_campaign
    d = tmp_path_factory.mktemp("hammer")
    hits = simulate_campaign(TRUTH, RIGID, POINTS, ["6"], 2, {}, seed=3, sample_rate_hz=FS, n_samples=4096,
                             pulse_width_s=PULSE_S, force_noise_n=0.02, response_noise=0.02)
    uff = write_uff_time_records(d / "test.uff", hits, binary=True)
    good = write_table(d / "points.csv", {"point": list(POINTS), "x_m": XY[:, 0], "y_m": XY[:, 1],
                                          "region": list(REGION)}) or d / "points.csv"
    mm = d / "points_mm.csv"
    write_table(mm, {"point": list(POINTS), "x_m": XY[:, 0] * 1e3, "y_m": XY[:, 1] * 1e3, "region": list(REGION)})
    frf = d / "frf.h5"
    assert modalid_main(["frf", str(uff), "--points", str(good), "-o", str(frf)]) == 0
    return dict(uff=uff, good=good, mm=mm, frf=frf, dir=d)


def test_a_points_table_in_mm_is_refused_by_frf(hammer, tmp_path, capsys):
    capsys.readouterr()
    rc = modalid_main(["frf", str(hammer["uff"]), "--points", str(hammer["mm"]), "-o", str(tmp_path / "f.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "points_mm.csv: line 2, column 'x_m': 250 m is no point of a tested structure" in err
    assert "mm given as m? (0.25 m if so)" in err


def test_a_points_table_in_mm_is_refused_by_fit(hammer, tmp_path, capsys):
    capsys.readouterr()
    rc = modalid_main(["fit", str(hammer["frf"]), "--points", str(hammer["mm"]), "--band-hz", "50", "900",
                       "-o", str(tmp_path / "m.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "points_mm.csv: line 2, column 'x_m'" in err and "mm given as m?" in err


def test_modes_with_points_in_mm_are_refused_by_build_and_predict(tmp_path, capsys):
    modes = tmp_path / "modes.h5"
    shutil.copy(GOLDEN, modes)
    with h5py.File(modes, "r+") as f:
        f["modal"]["point_xy_m"][...] = f["modal"]["point_xy_m"][()] * 1e3
    rc = modalid_main(["build", str(SAMPLE / "is10" / "properties.toml"), "--modes", str(modes),
                       "-o", str(tmp_path / "r.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "modes.h5" in err and "lie off the racket" in err and "a points table in mm?" in err
    rc = impact_main(["predict", str(modes), "-o", str(tmp_path / "p.csv")])
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and "modes.h5: group /modal: 5 of 5 point(s) lie off the racket" in err
    assert not (tmp_path / "r.h5").exists() and not (tmp_path / "p.csv").exists()


def test_prediction_points_in_mm_are_refused(tmp_path, capsys):
    pts = tmp_path / "pts.csv"
    pts.write_text("x_m,y_m\n509,0\n600,40\n")
    rc = impact_main(["predict", str(GOLDEN), "--points", str(pts), "-o", str(tmp_path / "p.csv")])
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and "pts.csv: line 2, column 'x_m': 509 m is no point on a racket" in err


# --------------------------------------------------------------------------- model files


_variant = golden_variant


@pytest.mark.parametrize("name, edit, words", [
    ("bool.h5", lambda f: f["properties"].attrs.__setitem__("mass_kg", True), "must be a number, got True"),
    ("grams.h5", lambda f: f["properties"].attrs.__setitem__("mass_kg", 241.0), "241 kg is no racket mass"),
    ("sv19.h5", lambda f: f.attrs.__setitem__("schema_version", 1.9), "schema_version 1.9 is not an integer"),
    ("svtxt.h5", lambda f: f.attrs.__setitem__("schema_version", "1"), "schema_version '1' is not an integer"),
    ("igy.h5", lambda f: f["properties"].attrs.__setitem__("inertia_cg_kg_m2", 0.05),
     "I_GY = 50 g m^2 is more than any racket of 241 g"),
    ("ball.h5", lambda f: f["ball"].attrs.__setitem__("mass_kg", 58.0), "58 kg is no tennis ball"),
    ("f1e9.h5", lambda f: f["modal"]["natural_frequency_hz"].__setitem__(1, 1e9),
     "mode 2: 1e+09 Hz is no natural frequency of a racket"),
    ("phi.h5", lambda f: f["modal"]["mode_shape"].__setitem__((0, 0), 3e4), "effective modal mass of 1.11e-09 kg"),
])
def test_impossible_model_files_are_refused_by_every_reader(tmp_path, capsys, name, edit, words):
    p = _variant(tmp_path, name, edit)
    for prog, argv in (("modalid", ["show", str(p)]), ("impact", ["predict", str(p), "-o", str(tmp_path / "x.csv")])):
        rc = (modalid_main if prog == "modalid" else impact_main)(argv)
        err = one_error(capsys.readouterr().err, prog)
        assert rc == 2 and f"{p}: " in err and words in err, err
    assert not (tmp_path / "x.csv").exists()


def test_complex_mode_shapes_are_refused_not_truncated(tmp_path, capsys):
    def cplx(f):
        ms = f["modal"]["mode_shape"][()]
        del f["modal"]["mode_shape"]
        f["modal"]["mode_shape"] = ms * (1 + 0.2j)
    p = _variant(tmp_path, "complex.h5", cplx)
    rc = impact_main(["predict", str(p), "-o", str(tmp_path / "x.csv")])
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and "holds complex values" in err and "20 % of the largest real part" in err


def test_shapes_complex_only_by_rounding_are_read_as_real(tmp_path, capsys):
    def cplx(f):
        ms = f["modal"]["mode_shape"][()]
        del f["modal"]["mode_shape"]
        f["modal"]["mode_shape"] = ms + 1e-12j
    p = _variant(tmp_path, "almost_real.h5", cplx)
    from modalid.model.file import read_model
    m = read_model(p)
    assert m.modal.mode_shape.dtype.kind == "f"


def test_the_frf_set_schema_version_must_be_an_integer(tmp_path, capsys):
    from modalid.io.frf_set import read_frf_set
    from modalid.errors import SchemaError
    src = tmp_path / "f.h5"
    from modalid.frf.estimate import frf_set_from_hits
    from modalid.simulate import simulate_campaign
    from modalid.io.frf_set import write_frf_set
    from tests.support.hammer_truth import TABLE
    hits = simulate_campaign(TRUTH, RIGID, POINTS, ["6"], 1, {}, seed=2, sample_rate_hz=FS, n_samples=4096,
                             pulse_width_s=PULSE_S, force_noise_n=0.02, response_noise=0.02)
    write_frf_set(src, frf_set_from_hits(hits, TABLE, progress=False).frf_set)
    with h5py.File(src, "r+") as f:
        f.attrs["schema_version"] = 1.9
    with pytest.raises(SchemaError, match="schema_version 1.9 is not an integer"):
        read_frf_set(src)


def test_golden_v1_and_sample_properties_stay_within_the_usual_ranges():
    from modalid.model.file import read_model
    from modalid.model.properties import plausibility_warnings, read_properties
    read_model(GOLDEN)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        for r in ("is10", "tsl", "eos120a", "wood"):
            assert plausibility_warnings(read_properties(SAMPLE / r / "properties.toml")) == []
