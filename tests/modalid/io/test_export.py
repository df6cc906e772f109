"""``modalid export``: UFF 2411/15 + 55 + 58 that pyuff and modalid's own readers read back equal.

The model has known modes (mass-normalised shapes at integer point ids); the "measured"
FRF set is synthesised from them with seeded noise.  Round trips are compared within the
precision of each format: dataset 55 is fixed-width E13.5 (6 significant digits), 2411
E25.16, ASCII 58 E20.11, 58b exact doubles.
"""
from __future__ import annotations

import hashlib

import numpy as np
import pytest

from modalid.cli import main
from modalid.data import ModalModel, RacketModel
from modalid.data import FrfSet
from modalid.io.frf_set import read_frf_set, write_frf_set
from modalid.synth import synthesize_real
from modalid.io.uff import open_uff, read_nodes
from modalid.io.uff_export import SYNTH_ID, export_uff, read_uff_modes
from modalid.io.uff_frf import read_uff_frf_set
from modalid.model.file import write_model
from tests.support.paths import DATA
from tests.support.model_examples import is10_properties

E13_5 = 1e-5       # relative precision of a dataset 55 value (6 significant digits)
FREQ = np.array([205.0, 400.0, 493.0])
ZETA = np.array([0.008, 0.011, 0.012])


def _model(ids=None, mass_normalised=True):
    rng = np.random.default_rng(7)
    n = 6
    ids = ids or [str(k) for k in (3, 7, 11, 12, 21, 40)]
    xy = np.c_[np.linspace(0.05, 0.66, n), rng.uniform(-0.1, 0.1, n)]
    shape = rng.normal(scale=2.0, size=(n, FREQ.size))
    modal = ModalModel(natural_frequency_hz=FREQ, damping_ratio=ZETA, point_id=ids, point_xy_m=xy,
                       point_region=["frame", "frame"] + ["face"] * (n - 2), mode_shape=shape,
                       mass_normalised=mass_normalised)
    return RacketModel(name="IS-10", properties=is10_properties(), modal=modal)


def _frf_set(model, n_lines=600, df=1.25):
    m = model.modal
    f = df * np.arange(1, n_lines + 1)
    outs, ins = ["21"], ["3", "7", "11", "21"]
    idx = {p: k for k, p in enumerate(m.point_id)}
    H = synthesize_real(f, m.natural_frequency_hz, m.damping_ratio, m.mode_shape[[idx[p] for p in outs]],
                        m.mode_shape[[idx[p] for p in ins]], kind="accelerance")
    rng = np.random.default_rng(3)
    H = H * (1 + 0.01 * (rng.normal(size=H.shape) + 1j * rng.normal(size=H.shape)))
    coh = rng.uniform(0.9, 1.0, size=H.shape)
    return FrfSet(frequency_hz=f, frf=H, coherence=coh, output_point_id=outs, input_point_id=ins,
                  point_id=m.point_id, point_xy_m=m.point_xy_m, point_region=m.point_region,
                  frf_kind="accelerance", estimator="H1")


def _pyuff_sets(path):
    import pyuff
    u = pyuff.UFF(str(path))
    return [u.read_sets(i) for i in range(len(u.get_set_types()))]


@pytest.mark.parametrize("binary", [False, True])
def test_round_trip_through_pyuff(tmp_path, binary):
    model = _model()
    s = _frf_set(model)
    out = tmp_path / "is10.uff"
    plan = export_uff(out, model, frf_set=s, binary=binary)
    assert (plan.nodes, plan.modes, plan.measured, plan.synthesised) == (6, 3, 4, 4)
    sets = _pyuff_sets(out)
    types = [d["type"] for d in sets]
    assert types[:2] == [164, 2411] and types.count(55) == 3 and types.count(58) == 4 * 2 + 4

    nodes = sets[1]
    m = model.modal
    assert [int(n) for n in nodes["node_nums"]] == [int(p) for p in m.point_id]
    np.testing.assert_allclose(np.c_[nodes["x"], nodes["y"]], m.point_xy_m, rtol=1e-15, atol=0)
    assert np.all(nodes["z"] == 0)

    modes = [d for d in sets if d["type"] == 55]
    scale = np.abs(m.mode_shape).max()
    for k, d in enumerate(modes):
        assert (d["analysis_type"], d["data_ch"], d["spec_data_type"], d["mode_n"]) == (2, 2, 8, k + 1)
        assert d["freq"] == pytest.approx(FREQ[k], rel=E13_5)
        assert d["modal_damp_vis"] == pytest.approx(ZETA[k], rel=E13_5)
        assert d["modal_m"] == 1.0                        # mass-normalised: unit modal mass
        assert [int(n) for n in d["node_nums"]] == [int(p) for p in m.point_id]
        np.testing.assert_allclose(d["r3"], m.mode_shape[:, k], rtol=E13_5, atol=E13_5 * scale)
        assert np.all(d["r1"] == 0) and np.all(d["r2"] == 0)

    frfs = [d for d in sets if d["type"] == 58 and d["func_type"] == 4]
    measured = [d for d in frfs if d["id2"].strip() != SYNTH_ID]
    synth = [d for d in frfs if d["id2"].strip() == SYNTH_ID]
    assert len(measured) == len(synth) == 4
    idx = {p: k for k, p in enumerate(m.point_id)}
    exact = synthesize_real(s.frequency_hz, FREQ, ZETA, m.mode_shape[[idx["21"]]],
                            m.mode_shape[[idx[p] for p in s.input_point_id]], kind="accelerance")
    rtol = 0 if binary else 1e-10
    for j, (dm, ds) in enumerate(zip(measured, synth)):
        assert (dm["rsp_node"], dm["ref_node"], dm["rsp_dir"], dm["ref_dir"]) == (21, int(s.input_point_id[j]), 3, 3)
        assert (dm["ordinate_spec_data_type"], dm["orddenom_spec_data_type"]) == (12, 13)
        np.testing.assert_allclose(dm["x"], s.frequency_hz, rtol=E13_5)
        np.testing.assert_allclose(dm["data"], s.frf[:, 0, j], rtol=rtol, atol=1e-10 * np.abs(s.frf).max())
        np.testing.assert_allclose(ds["data"], exact[:, 0, j], rtol=rtol, atol=1e-10 * np.abs(exact).max())
    coh = [d for d in sets if d["type"] == 58 and d["func_type"] == 6]
    for j, d in enumerate(coh):
        np.testing.assert_allclose(np.real(d["data"]), s.coherence[:, 0, j], rtol=1e-10 if not binary else 0)


def test_round_trip_through_modalid_readers(tmp_path):
    model = _model()
    s = _frf_set(model)
    out = tmp_path / "is10.uff"
    export_uff(out, model, frf_set=s)
    m = model.modal
    nodes = read_nodes(open_uff(out))
    assert sorted(nodes) == sorted(int(p) for p in m.point_id)
    np.testing.assert_allclose([nodes[int(p)][:2] for p in m.point_id], m.point_xy_m, rtol=1e-15)

    modes = read_uff_modes(out)
    assert modes.node_id == tuple(m.point_id)
    np.testing.assert_allclose(modes.natural_frequency_hz, FREQ, rtol=E13_5)
    np.testing.assert_allclose(modes.damping_ratio, ZETA, rtol=E13_5)
    np.testing.assert_allclose(modes.modal_mass_kg, 1.0)
    np.testing.assert_allclose(modes.mode_shape, m.mode_shape, rtol=E13_5, atol=E13_5 * np.abs(m.mode_shape).max())

    with pytest.warns(UserWarning, match="4 synthesised FRF"):
        back = read_uff_frf_set(out, progress=False)        # the measured FRFs, synthesised ones skipped
    assert back.output_point_id == s.output_point_id and back.input_point_id == s.input_point_id
    assert back.frf_kind == "accelerance"
    np.testing.assert_allclose(back.frequency_hz, s.frequency_hz, rtol=E13_5)
    np.testing.assert_allclose(back.frf, s.frf, rtol=1e-10, atol=1e-10 * np.abs(s.frf).max())
    np.testing.assert_allclose(back.coherence, s.coherence, rtol=1e-10)


def test_nodes_as_dataset_15_and_arbitrary_scale(tmp_path):
    model = _model(mass_normalised=False)
    out = tmp_path / "m.uff"
    plan = export_uff(out, model, nodes_dataset=15)
    assert (plan.measured, plan.synthesised) == (0, 0)
    sets = _pyuff_sets(out)
    assert [d["type"] for d in sets] == [164, 15, 55, 55, 55]
    assert all(d["modal_m"] == 0.0 for d in sets[2:])          # modal mass unknown
    assert "arbitrary scale" in sets[2]["id3"]
    assert read_uff_modes(out).modal_mass_kg.tolist() == [0.0, 0.0, 0.0]


def test_reads_other_analysers_modes():
    """Datasets 55 from other software (pyuff's samples): normal and complex modes."""
    normal = read_uff_modes(DATA / "pyuff" / "uff55_translation.uff")
    assert normal.natural_frequency_hz.tolist() == [10.0, 12.0, 13.0] and normal.shape_xyz.shape == (4, 3, 3)
    cplx = read_uff_modes(DATA / "pyuff" / "uff55_sample_test_record10.uff")
    lam = -0.1111111 + 41.11111j                       # the record's eigenvalue
    assert cplx.natural_frequency_hz[0] == pytest.approx(abs(lam) / (2 * np.pi), rel=1e-9)
    assert cplx.damping_ratio[0] == pytest.approx(0.1111111 / abs(lam), rel=1e-9)
    assert np.iscomplexobj(cplx.shape_xyz)


# --------------------------------------------------------------------------- the command


def run(argv, capsys):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def _sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_export_command(tmp_path, capsys):
    model = _model()
    mp = write_model(tmp_path / "is10.h5", model)
    fp = write_frf_set(tmp_path / "frf.h5", _frf_set(model))
    out = tmp_path / "out" / "is10.uff"
    rc, o, err = run(["export", mp, "--frf", fp, "--binary", "-o", out], capsys)
    assert rc == 0, err
    assert "6 nodes (2411), 3 mode shapes (55, mass-normalised, +z), 4 measured FRFs (58b + coherence), " \
           "4 synthesised FRFs" in o
    np.testing.assert_allclose(read_uff_modes(out).natural_frequency_hz, FREQ, rtol=E13_5)
    s = read_frf_set(fp)
    with pytest.warns(UserWarning, match="synthesised"):
        back = read_uff_frf_set(out, progress=False)
    np.testing.assert_array_equal(back.frf, s.frf)        # 58b: exact doubles
    rc, o, err = run(["export", mp, "--no-nodes", "--no-synth", "--no-coherence", "--frf", fp,
                      "-o", tmp_path / "b.uff"], capsys)
    assert rc == 0, err
    assert [d["type"] for d in _pyuff_sets(tmp_path / "b.uff")] == [164, 2411, 55, 55, 55] + [58] * 4


def test_export_refusals_write_nothing_and_keep_inputs(tmp_path, capsys):
    model = _model()
    mp = write_model(tmp_path / "is10.h5", model)
    fp = write_frf_set(tmp_path / "frf.h5", _frf_set(model))
    before = _sha(mp), _sha(fp)
    for target in (mp, fp):
        rc, o, err = run(["export", mp, "--frf", fp, "-o", target], capsys)
        assert rc == 2 and "is an input of this command" in err and len(err.strip().splitlines()) == 1
    assert (_sha(mp), _sha(fp)) == before
    rc, o, err = run(["export", mp, "-o", tmp_path], capsys)       # a folder
    assert rc == 2 and "is a folder" in err

    rigid = write_model(tmp_path / "rigid.h5", RacketModel(name="r", properties=is10_properties()))
    rc, o, err = run(["export", rigid, "-o", tmp_path / "r.uff"], capsys)
    assert rc == 2 and "has no /modal group" in err and not (tmp_path / "r.uff").exists()

    named = write_model(tmp_path / "named.h5", _model(ids=["A1", "2", "3", "4", "5", "6"]))
    rc, o, err = run(["export", named, "-o", tmp_path / "n.uff"], capsys)
    assert rc == 2 and "'A1' is not an integer" in err and not (tmp_path / "n.uff").exists()

    other = write_frf_set(tmp_path / "other.h5", _frf_set(_model(ids=["3", "7", "11", "12", "21", "41"])))
    rc, o, err = run(["export", named.parent / "is10.h5", "--frf", other, "-o", tmp_path / "o.uff"], capsys)
    assert rc == 0, err          # the same points: fine
    odd = _frf_set(_model(ids=["3", "7", "11", "99", "21", "40"]))
    odd = FrfSet(**{**odd.__dict__, "input_point_id": ["3", "7", "11", "99"]})
    oddp = write_frf_set(tmp_path / "odd.h5", odd)
    rc, o, err = run(["export", mp, "--frf", oddp, "-o", tmp_path / "x.uff"], capsys)
    assert rc == 2 and "point 99 of the FRF set is not a point of the model" in err
    assert not (tmp_path / "x.uff").exists()
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix == ".uff") == ["o.uff"]
