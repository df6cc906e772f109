"""Racket model file: round trip, golden file, refusals, crash safety."""
from __future__ import annotations

import hashlib
import shutil

import h5py
import numpy as np
import pytest

from modalid.model import file as model_file
from modalid.data import RacketModel, Source, same
from modalid.errors import SchemaError
from modalid.model.file import read_model, write_model

from tests.support.model_examples import full_model, full_model_v2, is10_properties
from tests.support.paths import DATA

GOLDEN = DATA / "golden" / "racket_v1.h5"
GOLDEN_V2 = DATA / "golden" / "racket_v2.h5"


def test_round_trip_equal(tmp_path):
    m = full_model()
    p = write_model(tmp_path / "r.h5", m)
    back = read_model(p, require=("properties", "modal", "stringbed"))
    assert same(back, m)
    # complex residues survive with their dtype
    assert np.iscomplexobj(back.modal.extras["residues"][0])


def test_round_trip_with_dynamic_law(tmp_path):
    m = full_model_v2()
    p = write_model(tmp_path / "r.h5", m)
    with h5py.File(p) as f:
        assert f.attrs["schema_version"] == 2
        assert f["stringbed"].attrs["dynamic_damping_law"] == "hunt_crossley"
    back = read_model(p, require=("properties", "modal", "stringbed"))
    assert same(back, m)
    # the dynamic law's standard errors do not leak into the seed law's
    assert "dynamic_alpha_n" not in back.stringbed.standard_errors
    assert back.stringbed.standard_errors == m.stringbed.standard_errors


def test_golden_schema_1_file_has_no_dynamic_law():
    m = read_model(GOLDEN)
    assert m.stringbed.dynamic is None


def test_golden_schema_2_file_keeps_loading():
    m = read_model(GOLDEN_V2, require=("properties", "modal", "stringbed"))
    with h5py.File(GOLDEN_V2) as f:
        assert f.attrs["schema_version"] == 2
    d = m.stringbed.dynamic
    assert d.elastic_law == "exponential" and d.damping_law == "hunt_crossley"
    assert d.elastic_params == {"alpha_n": 250.0, "beta_per_m": 50.0}
    assert d.damping_params == {"damping_s_per_m": 0.01}
    assert d.standard_errors["damping_s_per_m"] == 2e-4
    assert d.covariance_names == ("alpha_n", "beta_per_m", "damping_s_per_m")
    assert d.quality["n_tests"] == 12.0
    assert m.stringbed.params == {"alpha_n": 98.0, "beta_per_m": 57.7}


def test_unknown_hysteresis_law_refused(tmp_path):
    p = tmp_path / "bad.h5"
    shutil.copy(GOLDEN_V2, p)
    with h5py.File(p, "a") as f:
        f["stringbed"].attrs["dynamic_damping_law"] = "maxwell"
    with pytest.raises(SchemaError, match="unknown hysteresis law 'maxwell'"):
        read_model(p)


def test_golden_schema_1_file_keeps_loading():
    m = read_model(GOLDEN, require=("properties", "modal", "stringbed"))
    assert m.name == "IS-10"
    assert m.properties.mass_kg == 0.241
    assert m.properties.inertia_grip_kg_m2 == 0.0367
    np.testing.assert_array_equal(m.modal.natural_frequency_hz, [205.0, 400.0])
    assert m.stringbed.params == {"alpha_n": 98.0, "beta_per_m": 57.7}
    assert m.stringbed.ball_law == "power"
    assert m.stringbed.standard_errors["beta_per_m"] == 0.9
    assert m.ball.mass_kg == 0.058
    assert same(m, full_model())


def test_every_dataset_has_units(tmp_path):
    p = write_model(tmp_path / "r.h5", full_model())
    missing = []
    with h5py.File(p) as f:
        f.visititems(lambda name, obj: missing.append(name)
                     if isinstance(obj, h5py.Dataset) and "units" not in obj.attrs else None)
        assert f["modal/natural_frequency_hz"].attrs["units"] == "Hz"
        assert f["modal/mode_shape"].attrs["units"] == "1/sqrt(kg)"
        assert f["modal/point_xy_m"].attrs["units"] == "m"
        assert f["stringbed/tests/inbound_speed_m_per_s"].attrs["units"] == "m/s"
    assert missing == []


def test_newer_version_refused_naming_it(tmp_path):
    p = tmp_path / "new.h5"
    shutil.copy(GOLDEN, p)
    with h5py.File(p, "a") as f:
        f.attrs["schema_version"] = 3
    with pytest.raises(SchemaError, match=r"schema_version 3 is newer than this toolkit reads \(2\)") as e:
        read_model(p)
    assert str(p) in str(e.value)


def test_unknown_schema_refused(tmp_path):
    p = tmp_path / "other.h5"
    with h5py.File(p, "w") as f:
        f.attrs["schema"] = "something-else"
    with pytest.raises(SchemaError, match="schema is 'something-else', expected 'racket-model'"):
        read_model(p)
    # an HDF5 file of someone else's: no schema at all (it read "schema is None")
    empty = tmp_path / "empty.h5"
    with h5py.File(empty, "w"):
        pass
    with pytest.raises(SchemaError, match="an HDF5 file without a 'schema' attribute, not a racket model"):
        read_model(empty)
    from modalid.io.frf_set import read_frf_set
    with pytest.raises(SchemaError, match="an HDF5 file without a 'schema' attribute, not an FRF set"):
        read_frf_set(empty)


def test_truncated_file_refused(tmp_path):
    p = tmp_path / "t.h5"
    shutil.copy(GOLDEN, p)
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    with pytest.raises(SchemaError, match="not a readable HDF5 file"):
        read_model(p)


def test_missing_required_group_named_with_hint(tmp_path):
    p = write_model(tmp_path / "p.h5", RacketModel(name="x", properties=is10_properties()))
    with pytest.raises(SchemaError, match=r"missing required group\(s\) /stringbed.*modalid stringbed --default"):
        read_model(p)
    assert read_model(p, require=("properties",)).stringbed is None


def test_crash_in_the_middle_of_a_write_keeps_previous_file(tmp_path, monkeypatch):
    p = tmp_path / "r.h5"
    write_model(p, RacketModel(name="old", properties=is10_properties()))
    before = p.read_bytes()

    def boom(group, modal):
        group.create_dataset("natural_frequency_hz", data=[1.0])   # half-written group
        raise RuntimeError("simulated crash while writing /modal")

    monkeypatch.setattr(model_file, "_write_modal", boom)
    with pytest.raises(RuntimeError, match="simulated crash"):
        write_model(p, full_model())
    assert p.read_bytes() == before
    assert read_model(p, require=("properties",)).name == "old"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["r.h5"]    # no temporary left behind


def test_provenance_sha256_of_sources(tmp_path):
    src = tmp_path / "props.toml"
    src.write_text("x = 1\n")
    s = Source.of("properties", src)
    assert s.sha256 == hashlib.sha256(b"x = 1\n").hexdigest()
