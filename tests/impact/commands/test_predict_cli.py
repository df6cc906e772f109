"""`impact predict`: the predictions columns (docs/formats.rst) in order, the point options, the swing options, and
one-line refusals with exit 2 and no output file."""
from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
import pytest

from tests.support.impact_models import is10, is10_properties, modal_from_fields  # noqa: E402

from impact.cli import main  # noqa: E402
from impact.commands.options import add_condition_arguments, conditions_from_args  # noqa: E402
from impact.result import COLUMNS  # noqa: E402
from modalid.data import RacketModel  # noqa: E402
from modalid.errors import InputError  # noqa: E402
from modalid.model.file import write_model  # noqa: E402


@pytest.fixture
def racket(tmp_path):
    props = is10_properties()
    return write_model(tmp_path / "is10.h5",
                       is10(modal=modal_from_fields(props, [205.0], [lambda x, y: np.full_like(x, 1.2)])))


def run(args, capsys):
    rc = main(args)
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_predict_at_points_worked_example(racket, tmp_path, capsys):
    out = tmp_path / "p.csv"
    rc, so, se = run(["predict", str(racket), "--at", "0.6,0.04", "0.2,0", "--racket-speed-m-per-s", "20",
                      "-o", str(out)], capsys)
    assert rc == 0, se
    df = pd.read_csv(out, keep_default_na=False, na_values=[""])
    assert list(df.columns) == list(COLUMNS)
    assert df["ball_exit_speed_m_per_s"][0] == pytest.approx(24.5075, rel=1e-5)
    assert df["vibration_energy_j"][0] == pytest.approx(1.60089, rel=1e-5)
    assert df["flags"][1] == "outside_face" and np.isnan(df["cor"][1])
    assert np.isnan(df["ball_deformation_m"][0])
    assert "wrote" in so and "1 outside the face" in so


def test_predict_centerline_grid_points_file_and_swing(racket, tmp_path, capsys):
    out = tmp_path / "c.csv"
    assert run(["predict", str(racket), "--centerline", "11", "-o", str(out)], capsys)[0] == 0
    df = pd.read_csv(out)
    assert len(df) == 11 and np.all(df["y_m"] == 0)
    assert np.all(np.diff(df["racket_speed_m_per_s"]) > 0)          # swing model: V_R grows with x
    assert run(["predict", str(racket), "-o", str(out)], capsys)[0] == 0    # default: the centreline
    assert len(pd.read_csv(out)) == 41
    assert run(["predict", str(racket), "--grid-step-m", "0.02", "-o", str(out)], capsys)[0] == 0
    assert len(pd.read_csv(out)) > 100
    pts = tmp_path / "pts.csv"
    pts.write_text("x_m,y_m\n0.509,0\n0.55,0.05\n")
    rc, _, se = run(["predict", str(racket), "--points", str(pts), "--torque-n-m", "56.9", "--arm-inertia-kg-m2",
                     "0.3", "--shoulder-to-grip-m", "0.6", "--grip-axis-m", "0.07", "--grip", "hand",
                     "--hand-mass-kg", "1.0", "-o", str(out)], capsys)
    assert rc == 0, se
    df = pd.read_csv(out)
    assert df["racket_speed_m_per_s"][0] == pytest.approx(19.4205, rel=1e-5)


@pytest.mark.parametrize("extra, message", [
    (["--ball-speed-m-per-s", "-3"], "option --ball-speed-m-per-s: must be > 0"),
    (["--racket-speed-m-per-s", "-1"], "option --racket-speed-m-per-s: must be >= 0"),
    (["--racket-speed-m-per-s", "5", "--torque-n-m", "50"], "not allowed with"),
    (["--racket-speed-m-per-s", "5", "--arm-inertia-kg-m2", "0.3"], "belong(s) to the swing model"),
    (["--hand-mass-kg", "1.2"], "--hand-mass-kg needs --grip hand"),
    (["--grip", "hand", "--hand-mass-kg", "0"], "option --hand-mass-kg: must be > 0"),
    (["--at", "0.5"], "--at: expected X,Y"),
    (["--grid-step-m", "0"], "grid step: must be > 0"),
    (["--ball-speed-m-per-s", "fast"], "not a number"),
])
def test_refusals_one_line_exit_2_no_file(racket, tmp_path, capsys, extra, message):
    out = tmp_path / "x.csv"
    rc, so, se = run(["predict", str(racket), *extra, "-o", str(out)], capsys)
    assert rc == 2
    assert message in se
    assert se.count("\n") == 1 and "Traceback" not in se
    assert not out.exists()
    assert not list(tmp_path.glob(".x.csv*"))


def test_refuses_malformed_points_file(racket, tmp_path, capsys):
    pts = tmp_path / "pts.csv"
    pts.write_text("x_m,y_m\n0.5,0\n0.6\n0.5,zz\n")
    out = tmp_path / "x.csv"
    rc, _, se = run(["predict", str(racket), "--points", str(pts), "-o", str(out)], capsys)
    assert rc == 2 and "pts.csv: line 3: 1 cell(s) but the header has 2 columns" in se and not out.exists()


def test_refuses_model_without_string_bed_and_says_how_to_add_it(tmp_path, capsys):
    bare = write_model(tmp_path / "bare.h5", RacketModel(name="bare", properties=is10_properties()))
    out = tmp_path / "x.csv"
    rc, _, se = run(["predict", str(bare), "-o", str(out)], capsys)
    assert rc == 2 and not out.exists()
    assert "modalid stringbed --default -o SB.h5" in se and "--stringbed SB.h5" in se
    rc, _, se = run(["predict", str(tmp_path / "missing.h5"), "-o", str(out)], capsys)
    assert rc == 2 and "missing.h5" in se


def test_rigid_model_flag_in_csv(tmp_path, capsys):
    path = write_model(tmp_path / "rigid.h5", is10())
    out = tmp_path / "r.csv"
    assert run(["predict", str(path), "--at", "0.509,0", "--racket-speed-m-per-s", "20", "-o", str(out)],
               capsys)[0] == 0
    df = pd.read_csv(out)
    assert df["flags"][0] == "rigid" and df["cor"][0] == pytest.approx(0.83)
    assert df["rebound_power"][0] == pytest.approx(0.387836, rel=1e-5)


def test_options_helpers_defaults_and_method():
    ap = argparse.ArgumentParser()
    add_condition_arguments(ap)
    c = conditions_from_args(ap.parse_args([]))
    assert c.ball_speed_m_per_s == 10.0 and c.racket_speed_m_per_s is None and c.grip == "free"
    assert c.swing.torque_n_m == 56.9 and c.method == "approximate"
    c = conditions_from_args(ap.parse_args(["--method", "timedomain", "--grip", "hand", "--hand-mass-kg", "0.8",
                                            "--torque-n-m", "40"]))
    assert (c.method, c.grip, c.hand_mass_kg, c.swing.torque_n_m) == ("timedomain", "hand", 0.8, 40.0)
    with pytest.raises(InputError, match="option --torque-n-m"):
        conditions_from_args(ap.parse_args(["--torque-n-m", "0"]))


def test_warns_of_likely_unit_mistakes_and_raised_flags(racket, tmp_path, capsys):
    out = tmp_path / "p.csv"
    rc, _, se = run(["predict", str(racket), "--at", "0.9,0", "-o", str(out)], capsys)
    assert rc == 0 and "every point lies outside the head ellipse" in se and "coordinates are in metres" in se
    # beyond any racket or any tennis ball: refused, naming the likely unit mistake (docs/ranges.rst)
    rc, _, se = run(["predict", str(racket), "--at", "509,0", "-o", str(tmp_path / "mm.csv")], capsys)
    assert rc == 2 and "509 m is no point on a racket" in se and "mm given as m? (0.509 m if so)" in se
    rc, _, se = run(["predict", str(racket), "--at", "0.5,0", "--ball-speed-m-per-s", "100", "-o",
                     str(tmp_path / "kmh.csv")], capsys)
    assert rc == 2 and "100 m/s is no ball speed" in se and "km/h given as m/s? (27.7778 m/s if so)" in se
    assert not (tmp_path / "mm.csv").exists() and not (tmp_path / "kmh.csv").exists()
    rc, _, se = run(["predict", str(racket), "--at", "0.5,0", "-o", str(tmp_path / "p.h5")], capsys)
    assert rc == 2 and "option -o: the predictions file must end in .csv" in se and not (tmp_path / "p.h5").exists()
