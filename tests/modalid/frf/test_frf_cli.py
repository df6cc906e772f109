"""`modalid frf` end to end: UFF and CSV in, FRF set (+ plots) out; malformed files refused cleanly."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.cli import main
from modalid.io.frf_set import read_frf_set
from modalid.io.table import write_table
from modalid.io.timecsv import read_time_csv, write_time_csv
from modalid.io.uff import _record58, _write_sets, write_uff_time_records
from modalid.simulate import Fault, exact_frf, simulate_campaign

from tests.support.hammer_truth import FS, POINTS, PULSE_S, REGION, RIGID, TRUTH, XY

FAULTS = {("3", 2): Fault(double_hit_delay_s=0.005), ("5", 1): Fault(clip_fraction=0.6)}


@pytest.fixture(scope="module")
def hits():
    return simulate_campaign(TRUTH, RIGID, POINTS, ["6"], 3, FAULTS, seed=11, sample_rate_hz=FS, n_samples=8192,
                             pulse_width_s=PULSE_S, force_noise_n=0.02, response_noise=0.02)


@pytest.fixture
def points_csv(tmp_path):
    p = tmp_path / "points.csv"
    write_table(p, {"point": list(POINTS), "x_m": XY[:, 0], "y_m": XY[:, 1], "region": list(REGION)})
    return p


def _one_error_line(err):
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("modalid: error: "), err
    assert "Traceback" not in err
    return lines[0]


def test_uff_to_frf_set_with_plots(tmp_path, hits, points_csv, capsys):
    uff = write_uff_time_records(tmp_path / "test.uff", hits, binary=True)
    out, plots = tmp_path / "frf.h5", tmp_path / "plots"
    rc = main(["frf", str(uff), "--points", str(points_csv), "--exp-window-s", "0.1", "--plots", str(plots),
               "-o", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert "point 3: 3 hit(s), 2 used" in cap.out and "point 5: 3 hit(s), 2 used" in cap.out
    assert "rejected: point 3 hit 2: double hit" in cap.out and "rejected: point 5 hit 1: clipping" in cap.out
    s = read_frf_set(out)
    assert s.exponential_window_tau_s == 0.1 and s.estimator == "H1" and s.frf_kind == "accelerance"
    assert s.hits.accepted.sum() == 16 and len(s.hits.reason) == 18
    assert s.point_region == REGION
    E = exact_frf(TRUTH, RIGID, s.output_point_id, s.input_point_id, s.frequency_hz, exp_window_tau_s=0.1)
    band = (s.frequency_hz > 10) & (s.frequency_hz < 1000)
    assert np.median(np.abs(s.frf - E)[band] / np.abs(E[band])) < 0.01
    assert sorted(p.name for p in plots.iterdir()) == [f"frf_6_{p}.png" for p in POINTS]


def test_uff_nodes_give_the_points_and_estimator_option(tmp_path, hits, capsys):
    uff = write_uff_time_records(tmp_path / "test.uff", hits, binary=False, point_id=POINTS, point_xy_m=XY)
    out = tmp_path / "frf.h5"
    assert main(["frf", str(uff), "--estimator", "Hv", "--exp-window-s", "0.1", "-o", str(out)]) == 0
    s = read_frf_set(out)
    assert s.estimator == "Hv"
    np.testing.assert_allclose(s.point_xy(POINTS), XY)


def test_csv_layout_round_trip_and_cli(tmp_path, hits, points_csv, capsys):
    csv = write_time_csv(tmp_path / "test.csv", hits[:6])
    back = read_time_csv(csv)
    assert [(h.input_point_id, h.hit) for h in back] == [(h.input_point_id, h.hit) for h in hits[:6]]
    np.testing.assert_allclose(back[4].response, hits[4].response, rtol=1e-9, atol=1e-9)
    assert back[0].sample_rate_hz == pytest.approx(FS, rel=1e-9)
    out = tmp_path / "frf.h5"
    assert main(["frf", str(csv), "--points", str(points_csv), "--exp-window-s", "0.1", "-o", str(out)]) == 0
    assert read_frf_set(out).input_point_id == ("1", "2")


def _malformed(tmp_path, hits):
    good = write_uff_time_records(tmp_path / "good.uff", hits[:2], binary=True)
    data = good.read_bytes()
    files = {}
    (tmp_path / "empty.uff").write_bytes(b"")
    files["empty.uff"] = "empty file"
    (tmp_path / "truncated.uff").write_bytes(data[: int(len(data) * 0.7)])
    files["truncated.uff"] = "truncated"
    (tmp_path / "garbage.uff").write_bytes(np.random.default_rng(5).bytes(20000))
    files["garbage.uff"] = "no UFF dataset found"
    h = hits[0]

    def no_force():
        common = dict(x_min=0.0, dx=1 / FS, func_type=1, ref_node=1, load_case_id=1, binary=True, id1="x")
        yield _record58(data=h.response[:, 0], spec=12, rsp_node=6, **common)
    _write_sets(tmp_path / "noforce.uff", no_force())
    files["noforce.uff"] = "missing force channel"
    (tmp_path / "noforce.csv").write_text("hit,point,time_s,a_6_m_per_s2\n1,1,0.0,0.1\n1,1,0.001,0.2\n")
    files["noforce.csv"] = "missing column 'force_n' (missing force channel)"
    (tmp_path / "badcell.csv").write_text("hit,point,time_s,force_n,a_6_m_per_s2\n1,1,0.0,1,0.1\n1,1,abc,0,0.2\n")
    files["badcell.csv"] = "line 3"
    (tmp_path / "garbage.csv").write_bytes(b"\x00\xff\xfe" * 100)
    files["garbage.csv"] = "binary"
    return files


def test_malformed_files_are_refused_with_exit_2_one_line_and_no_output(tmp_path, hits, points_csv, capsys):
    for name, msg in _malformed(tmp_path, hits).items():
        out = tmp_path / f"{name}.h5"
        plots = tmp_path / f"{name}_plots"
        rc = main(["frf", str(tmp_path / name), "--points", str(points_csv), "--plots", str(plots), "-o", str(out)])
        line = _one_error_line(capsys.readouterr().err)
        assert rc == 2, name
        assert msg in line and name in line, line
        assert not out.exists() and not plots.exists()


def test_bad_options_are_refused(tmp_path, hits, points_csv, capsys):
    uff = write_uff_time_records(tmp_path / "t.uff", hits[:3])
    for opts, msg in ([["--force-window-s", "-1"], "--force-window-s: must be positive"],
                      [["--exp-window-s", "0"], "--exp-window-s: must be positive"],
                      [["--estimator", "H3"], "invalid choice"]):
        out = tmp_path / "x.h5"
        rc = main(["frf", str(uff), "--points", str(points_csv), *opts, "-o", str(out)])
        assert rc == 2 and msg in _one_error_line(capsys.readouterr().err) and not out.exists()
    rc = main(["frf", str(uff), "-o", str(tmp_path / "x.h5")])     # no points, no nodes
    assert rc == 2 and "no coordinates for point(s)" in _one_error_line(capsys.readouterr().err)
