"""Every real UFF file of the pyuff project is read or refused in one clear line, never a traceback."""
from __future__ import annotations


import numpy as np
import pytest

from modalid.cli import main
from modalid.errors import InputError
from modalid.io.points import PointTable, read_uff_points
from modalid.io.uff import open_uff, read_nodes, read_units, read_uff_time_records
from modalid.io.uff_frf import read_uff_frf_set
from tests.support.paths import DATA

REAL = DATA / "pyuff"

# file -> the reason `modalid frf` refuses it (a fragment of the one line)
REFUSED = {
    "Sample_UFF58_ascii.uff": "ordinate type 21",                # a microphone (sound pressure), no force
    "Sample_UFF58b_bin.uff": "ordinate type 21",
    "binary8byte.uff": "missing force channel",                  # one acceleration record in g, no force
    "dataset_milestone_in_header.uff": "ordinate type 15 (pressure",
    "time-history-not-all-columns-filled.uff": "missing force channel",
    "sample_dataset58_psd.uff": "a PSD is not an FRF",
    "TestLab_161_164_18_15_82.uff": "no dataset 58",
    "mesh_Oros-modal_uff15_uff2412.uff": "no dataset 58",
    "uff55_sample_test_record10.uff": "no dataset 58",
    "uff55_translation.uff": "no dataset 58",
    "uff55_translation_rotation.uff": "no dataset 58",
    "non_ascii_header.uff": "no coordinates for point(s) 0",     # FRFs without nodes; read with --points
}


def test_every_real_file_is_covered():
    assert {p.name for p in REAL.glob("*.uff")} == set(REFUSED)


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_modalid_frf_reads_or_refuses_each_real_file_in_one_line(name, tmp_path, capsys):
    out = tmp_path / "frf.h5"
    rc = main(["frf", str(REAL / name), "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("modalid: error: ") and str(REAL / name) in lines[0]
    assert REFUSED[name] in lines[0]
    assert "Traceback" not in err and not out.exists()


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_modalid_inspect_summarises_each_real_file(name, capsys):
    rc = main(["inspect", str(REAL / name)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    assert cap.out.startswith(f"{REAL / name}: universal file")


def test_real_time_record_in_g_is_converted_to_si():
    """binary8byte.uff: a 58b 8-byte acceleration record labelled 'g' (its unit exponents are 0)."""
    from modalid.io.uff import _record_quantity, iter_datasets
    index = open_uff(REAL / "binary8byte.uff")
    (_, d), = list(iter_datasets(index, (58,)))
    q, factor, spec, label = _record_quantity(d)
    assert (q, factor, spec, label) == ("acceleration", 9.80665, 12, "g")
    assert d["data"].size == 250 and np.all(np.isfinite(d["data"]))
    # no force record, so no hit: refused naming the record
    with pytest.raises(InputError, match="dataset 1 .type 58.: acceleration record"):
        read_uff_time_records(REAL / "binary8byte.uff")


def test_real_frfs_with_a_points_table(tmp_path):
    """non_ascii_header.uff: 6 lines of an FRF labelled '(1/N)*(m/s^2)' (the superscript mangled)."""
    pts = PointTable(["0"], [[0.3, 0.0]], ["face"])
    with pytest.warns(UserWarning, match="no coherence"):
        s = read_uff_frf_set(REAL / "non_ascii_header.uff", points=pts)
    assert s.frf_kind == "accelerance" and s.frf.shape == (5, 1, 1)        # the 0 Hz line dropped
    np.testing.assert_allclose(np.diff(s.frequency_hz), 0.195313, rtol=1e-6)


def test_real_nodes_and_units():
    index = open_uff(REAL / "TestLab_161_164_18_15_82.uff")
    assert read_units(index).length == 1.0
    nodes = read_nodes(index)
    assert len(nodes) == 36
    np.testing.assert_allclose(nodes[1], [-2.4, -0.95, 0.0])
    from modalid.errors import PhysicsWarning
    with pytest.warns(PhysicsWarning, match=r"node 1: 51.619 m is no point on a racket .*nodes in mm without a "
                                            r"dataset 164\?"):      # the Oros mesh is in mm and has no 164
        table = read_uff_points(REAL / "mesh_Oros-modal_uff15_uff2412.uff")
    assert len(table.point_id) > 0 and set(table.point_region) == {"face"}


def test_real_text_file_is_refused(capsys):
    rc = main(["inspect", str(REAL / "meas_point_1.txt")])
    err = capsys.readouterr().err
    assert rc == 2 and "not a lab file the toolkit reads" in err and len(err.strip().splitlines()) == 1
