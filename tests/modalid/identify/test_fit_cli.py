"""``modalid fit``: the mode table, the /modal group, plots, and one-line refusals with no output."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from modalid.cli import main
from modalid.io.frf_set import write_frf_set
from modalid.model.file import read_model
from tests.modalid.identify.test_pipeline import TRUTH_HZ, TRUTH_ZETA, racket_truth

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics


def run(argv, capsys):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.fixture(scope="module")
def frf_h5(tmp_path_factory):
    s, phi = racket_truth()
    return write_frf_set(tmp_path_factory.mktemp("frf") / "racket_frf.h5", s), phi


def test_fit_writes_modal_group_and_prints_table(tmp_path, capsys, frf_h5):
    path, phi = frf_h5
    out = tmp_path / "modes.h5"
    rc, o, err = run(["fit", path, "--band-hz", 60, 1000, "--max-order", 30, "-o", out], capsys)
    assert rc == 0, err
    lines = o.splitlines()
    assert lines[0].split() == ["mode", "frequency_hz", "damping_ratio", "mpc", "fit_error", "orders"]
    table = np.array([[float(v) for v in line.split()[1:5]] for line in lines[1:1 + TRUTH_HZ.size]])
    np.testing.assert_allclose(table[:, 0], TRUTH_HZ, rtol=1e-3)
    np.testing.assert_allclose(table[:, 1], TRUTH_ZETA, rtol=0.05)
    assert np.all(table[:, 2] > 0.98)
    assert np.all(table[:, 3] < 1e-3)           # near each mode the fit is at the noise floor
    assert "fit error per FRF" in o and "mass-normalised [1/sqrt(kg)] from driving point(s) P12" in o
    m = read_model(out, require=("modal",))
    assert m.properties is None and m.stringbed is None
    mm = m.modal
    assert mm.mass_normalised and mm.mode_shape.shape == (16, TRUTH_HZ.size)
    np.testing.assert_allclose(mm.natural_frequency_hz, TRUTH_HZ, rtol=1e-3)
    assert mm.extras["mpc"][0].shape == (TRUTH_HZ.size,)
    assert mm.extras["fit_error"][0].shape == (1, 16) and np.all(mm.extras["fit_error"][0] < 1e-4)
    assert mm.extras["lower_residual"][1] == "1/kg"
    assert m.provenance.sources[0].role == "frf"
    assert m.provenance.settings["max_order"] == 30 and m.provenance.settings["method"] == "plscf"


def test_fit_manual_modes_lsce_and_plots(tmp_path, capsys, frf_h5):
    path, _ = frf_h5
    out = tmp_path / "modes.h5"
    plots = tmp_path / "plots"
    rc, o, err = run(["fit", path, "--band-hz", 60, 1000, "--max-order", 30, "--modes", "391,397.5",
                      "--method", "lsce", "--plots", plots, "-o", out], capsys)
    assert rc == 0, err
    mm = read_model(out, require=("modal",)).modal
    np.testing.assert_allclose(mm.natural_frequency_hz, TRUTH_HZ[1:3], rtol=2e-3)
    names = sorted(p.name for p in plots.iterdir())
    # 16 FRFs: one page of FRF fits (every FRF a small multiple), every FRF's phase in frf_fit.html
    assert names == ["auto_mac.png", "frf_fit.html", "frf_fit.png", "mode_shapes.png", "stabilisation.html",
                     "stabilization.png"]          # the interactive pages with the explore extra (in test)
    assert all((plots / n).read_bytes()[:4] == b"\x89PNG" for n in names if n.endswith(".png"))
    assert "stabilisation.html" in o


def test_fit_with_points_csv_replaces_coordinates(tmp_path, capsys, frf_h5):
    path, _ = frf_h5
    s, _ = racket_truth()
    csv = tmp_path / "points.csv"
    rows = ["point,x_m,y_m,region"] + [f"{p},{x + 0.01:.4f},{y:.4f},{r}" for p, (x, y), r in
                                       zip(s.point_id, s.point_xy_m, s.point_region)]
    csv.write_text("\n".join(rows) + "\n")
    out = tmp_path / "modes.h5"
    rc, o, err = run(["fit", path, "--points", csv, "--band-hz", 60, 1000, "--max-order", 30, "-o", out], capsys)
    assert rc == 0, err
    mm = read_model(out, require=("modal",)).modal
    np.testing.assert_allclose(mm.point_xy_m[:, 0], s.point_xy_m[:, 0] + 0.01, atol=1e-9)


def _refused(tmp_path, capsys, argv, *needles):
    out = tmp_path / "never.h5"
    before = set(tmp_path.iterdir())
    rc, o, err = run(list(argv) + ["-o", out], capsys)
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err and err.startswith("modalid: error: ")
    for n in needles:
        assert n in err, err
    assert not out.exists() and set(tmp_path.iterdir()) == before
    return err


def test_refuses_band_outside_data(tmp_path, capsys, frf_h5):
    path, _ = frf_h5
    _refused(tmp_path, capsys, ["fit", path, "--band-hz", 2000, 3000], str(path), "option --band-hz",
             "holds 0 frequency lines")


def test_refuses_bad_modes_text(tmp_path, capsys, frf_h5):
    path, _ = frf_h5
    _refused(tmp_path, capsys, ["fit", path, "--band-hz", 60, 1000, "--modes", "150,abc"], "option --modes")


def test_refuses_two_frequencies_naming_one_mode(tmp_path, capsys, frf_h5):
    path, _ = frf_h5
    _refused(tmp_path, capsys, ["fit", path, "--band-hz", 60, 1000, "--max-order", 30, "--modes", "609,611"],
             "names the same mode", "option --modes")


def test_refuses_frequency_without_a_mode(tmp_path, capsys, frf_h5):
    path, _ = frf_h5
    _refused(tmp_path, capsys, ["fit", path, "--band-hz", 60, 1000, "--max-order", 30, "--modes", "500"],
             "no stable pole within 5% of 500 Hz")


def test_refuses_model_file_and_missing_file(tmp_path, capsys):
    from modalid.data import RacketModel
    from modalid.model.file import write_model
    from tests.modalid.identify.test_pipeline import racket_truth as rt  # noqa: F401  (same data module)
    other = tmp_path / "racket.h5"
    write_model(other, RacketModel(name="x"))
    _refused(tmp_path, capsys, ["fit", other, "--band-hz", 60, 1000], str(other), "schema")
    _refused(tmp_path, capsys, ["fit", tmp_path / "nope.h5", "--band-hz", 60, 1000], "nope.h5", "no such file")


def test_refuses_points_csv_without_a_measured_point(tmp_path, capsys, frf_h5):
    path, _ = frf_h5
    csv = tmp_path / "points.csv"
    csv.write_text("point,x_m,y_m,region\nP1,0.4,0.0,face\n")
    _refused(tmp_path, capsys, ["fit", path, "--points", csv, "--band-hz", 60, 1000], str(csv), "no coordinates")


def test_refuses_bad_tolerance_and_order(tmp_path, capsys, frf_h5):
    path, _ = frf_h5
    _refused(tmp_path, capsys, ["fit", path, "--band-hz", 60, 1000, "--tol-frequency", 2], "option --tol-frequency")
    _refused(tmp_path, capsys, ["fit", path, "--band-hz", 60, 1000, "--max-order", 0], "option --max-order")


def test_refuses_wrong_exponential_window(tmp_path, capsys):
    s, _ = racket_truth()
    bad = write_frf_set(tmp_path / "bad_tau.h5", dataclasses.replace(s, exponential_window_tau_s=0.01))
    _refused(tmp_path, capsys, ["fit", bad, "--band-hz", 60, 1000, "--max-order", 30],
             "exponential_window_tau_s")


def test_fit_a_uff_file_of_frfs_with_a_points_csv(tmp_path, capsys):
    pyuff = pytest.importorskip("pyuff")
    s, phi = racket_truth(df=1.0)
    uff = tmp_path / "racket.uff"
    sets = [pyuff.prepare_58(func_type=4, rsp_node=int(s.output_point_id[0][1:]), rsp_dir=3, ref_node=int(ref[1:]),
                             ref_dir=3, ordinate_spec_data_type=12, orddenom_spec_data_type=13,
                             ordinate_axis_units_lab="m/s^2/N", abscissa_spacing=1, abscissa_spec_data_type=18,
                             data=s.frf[:, 0, j], x=s.frequency_hz, id1="FRF", binary=0)
            for j, ref in enumerate(s.input_point_id)]
    pyuff.UFF(str(uff)).write_sets(sets, mode="add")
    csv = tmp_path / "points.csv"
    csv.write_text("point,x_m,y_m,region\n" + "".join(f"{p[1:]},{x},{y},{r}\n" for p, (x, y), r in
                                                      zip(s.point_id, s.point_xy_m, s.point_region)))
    out = tmp_path / "modes.h5"
    rc, o, err = run(["fit", uff, "--points", csv, "--band-hz", 60, 1000, "--max-order", 30, "-o", out], capsys)
    assert rc == 0, err
    mm = read_model(out, require=("modal",)).modal
    np.testing.assert_allclose(mm.natural_frequency_hz, TRUTH_HZ, rtol=1e-3)
    assert mm.mass_normalised and "12" in mm.point_id
    msf = np.sum(mm.mode_shape * phi, axis=0) / np.sum(phi * phi, axis=0)
    np.testing.assert_allclose(np.abs(msf), 1.0, atol=0.03)


def test_fit_defaults_on_lab_data(tmp_path, capsys):
    # roving hammer x 30 points, 12 modes (pairs 1 % and 2 % apart, damping 0.2 - 5 %), 2 % noise, mass line;
    # modalid fit with nothing but the band: every mode once, within a tenth of its half-power half-band
    from tests.modalid.identify.test_pipeline import LAB_HZ, LAB_ZETA, lab_truth
    s, phi = lab_truth()
    path = write_frf_set(tmp_path / "plate_frf.h5", s)
    out = tmp_path / "modes.h5"
    rc, o, err = run(["fit", path, "--band-hz", 50, 1000, "-o", out], capsys)
    assert rc == 0, err
    lines = o.splitlines()
    rows = [line.split() for line in lines[1:] if line.split() and line.split()[0].isdigit()]
    table = np.array([[float(v) for v in r[1:3]] for r in rows])
    assert table.shape == (LAB_HZ.size, 2)
    assert np.all(np.abs(table[:, 0] - LAB_HZ) / LAB_HZ <= 0.1 * LAB_ZETA)
    np.testing.assert_allclose(table[:, 1], LAB_ZETA, rtol=0.3)
    assert "mass-normalised [1/sqrt(kg)] from driving point(s) P26" in o
    m = read_model(out, require=("modal",))
    assert m.modal.mass_normalised and m.modal.mode_shape.shape == (30, LAB_HZ.size)
    assert m.provenance.settings["max_order"] == 100
