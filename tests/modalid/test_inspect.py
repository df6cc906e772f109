"""`modalid inspect`: summaries of UFF, CSV and HDF5 lab files; refusals in one line."""
from __future__ import annotations

import pytest

from modalid.cli import main
from modalid.frf.estimate import frf_set_from_hits
from modalid.io.frf_set import write_frf_set
from modalid.io.table import write_table
from modalid.io.timecsv import write_time_csv
from modalid.io.uff import write_uff_frf_set, write_uff_time_records
from modalid.simulate import simulate_campaign

from tests.support.hammer_truth import FS, POINTS, PULSE_S, REGION, RIGID, TABLE, TRUTH, XY


@pytest.fixture(scope="module")
def hits():
    return simulate_campaign(TRUTH, RIGID, ["2", "4"], ["6", "1"], 2, seed=3, sample_rate_hz=FS, n_samples=4096,
                             pulse_width_s=PULSE_S)


def _run(capsys, *argv):
    rc = main(["inspect", *map(str, argv)])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_uff_time_records_summary(tmp_path, hits, capsys):
    p = write_uff_time_records(tmp_path / "t.uff", hits, point_id=POINTS, point_xy_m=XY)
    rc, out, _ = _run(capsys, p)
    assert rc == 0
    assert "universal file, 14 dataset(s)" in out
    assert "dataset 58: 12" in out and "dataset 164: 1" in out and "dataset 15: 1" in out
    assert "4 x 58b function type 1 (time response), ordinate type 13 (excitation force), unit 'N'" in out
    assert "8 x 58b function type 1 (time response), ordinate type 12 (acceleration), unit 'm/s^2'" in out
    assert "response node:dir 1:3, 6:3; reference node:dir 2:3, 4:3" in out
    assert f"4096 points, abscissa 0..{4095 / FS:.6g} s" in out
    assert "nodes: 6 (x 0.25..0.66 m" in out
    assert "units: SI units" in out


def test_uff_frf_summary(tmp_path, hits, capsys):
    s = frf_set_from_hits(hits, TABLE, exp_window_s=0.05, progress=False).frf_set
    p = write_uff_frf_set(tmp_path / "f.uff", s)
    rc, out, _ = _run(capsys, p)
    assert rc == 0 and "4 x 58 function type 4 (frequency response function), ordinate type 12" in out
    assert "4 x 58 function type 6 (coherence)" in out
    assert f"abscissa {s.frequency_hz[0]:.6g}..{s.frequency_hz[-1]:.6g} Hz" in out
    h5 = write_frf_set(tmp_path / "f.h5", s)
    rc, out, _ = _run(capsys, h5)
    assert rc == 0 and "2 output(s) x 2 input(s)" in out and "hits 4 accepted of 4" in out


def test_csv_summaries(tmp_path, hits, capsys):
    p = write_time_csv(tmp_path / "t.csv", hits)
    rc, out, _ = _run(capsys, p)
    assert rc == 0 and "hammer time records (CSV), 4 hit(s) at 2 point(s)" in out
    assert "sensors (acceleration): 1, 6" in out and f"4096 samples at {FS:g} Hz" in out
    pts = tmp_path / "points.csv"
    write_table(pts, {"point": list(POINTS), "x_m": XY[:, 0], "y_m": XY[:, 1], "region": list(REGION)})
    rc, out, _ = _run(capsys, pts)
    assert rc == 0 and "points table, 6 point(s)" in out and "2 frame" in out
    other = tmp_path / "cor.csv"
    write_table(other, {"inbound_speed_m_per_s": [10.0, 20.0], "rebound_speed_m_per_s": [8.3, 16.5]})
    rc, out, _ = _run(capsys, other)
    assert rc == 0 and "COR tests (ball on the clamped string bed), 2 row(s)" in out
    assert "inbound_speed_m_per_s: 10..20" in out and "rebound_speed_m_per_s: 8.3..16.5" in out


@pytest.mark.parametrize("content, msg", [(b"", "empty file"), (b"\x00\x01garbage" * 50, "no UFF dataset found"),
                                          (b"    -1\n    58\n1 2 3\n", "truncated")])
def test_refusals(tmp_path, capsys, content, msg):
    p = tmp_path / "bad.uff"
    p.write_bytes(content)
    rc, out, err = _run(capsys, p)
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and msg in lines[0] and str(p) in lines[0]


# --- lab tables, TOML files and broken HDF5 files (added with the review fixes)

def test_inspect_recognises_lab_tables_and_tomls(capsys):
    from modalid.cli import main
    from tests.support.paths import SAMPLE
    expect = {
        "cor_tests.csv": "COR tests (ball on the clamped string bed), 12 row(s)",
        "rebound_tests.csv": "rebound tests (free racket), 12 row(s)",
        "static_tests.csv": "static load-deflection tests, 27 row(s)",
        "properties.toml": "physical properties of racket 'IS-10'",
        "campaign.toml": "campaign of racket IS-10",
    }
    for name, first in expect.items():
        assert main(["inspect", str(SAMPLE / "is10" / name)]) == 0
        out = capsys.readouterr().out
        assert out.splitlines()[0].endswith(first), out
    assert main(["inspect", str(SAMPLE / "is10" / "static_tests.csv")]) == 0
    assert "specimen: ball (12), ball_on_strings (15)" in capsys.readouterr().out


def test_inspect_truncated_hdf5_is_one_line(tmp_path, capsys):
    from modalid.cli import main
    from tests.support.paths import DATA
    p = tmp_path / "t.h5"
    p.write_bytes((DATA / "golden" / "racket_v1.h5").read_bytes()[:4000])
    assert main(["inspect", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"modalid: error: {p}: not a readable HDF5 file (truncated or corrupted?)"
