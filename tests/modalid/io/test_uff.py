"""UFF 58/58b writer and readers: round trips, pairing, units, FRF files, malformed files."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.errors import InputError
from modalid.frf.estimate import frf_set_from_hits
from modalid.io.uff import (_record58, _units_set, _write_sets, open_uff, read_uff_time_records, write_uff_frf_set,
                            write_uff_time_records)
from modalid.io.uff_frf import read_uff_frf_set
from modalid.simulate import Fault, simulate_campaign

from tests.support.hammer_truth import FS, POINTS, PULSE_S, RIGID, TABLE, TRUTH, XY


def _hits(n=2048, **kw):
    return simulate_campaign(TRUTH, RIGID, ["2", "5"], ["6", "1"], 2, {("5", 2): Fault(double_hit_delay_s=0.003)},
                             seed=1, sample_rate_hz=FS, n_samples=n, pulse_width_s=PULSE_S, force_noise_n=0.05,
                             response_noise=0.05, **kw)


@pytest.mark.parametrize("binary", [True, False])
def test_time_records_round_trip(tmp_path, binary):
    hits = _hits()
    path = write_uff_time_records(tmp_path / "t.uff", hits, binary=binary, point_id=POINTS, point_xy_m=XY)
    index = open_uff(path)
    assert index.counts() == {164: 1, 15: 1, 58: 12}
    back = read_uff_time_records(path, progress=False)
    assert back.skipped == []
    assert len(back.hits) == 4
    for a, b in zip(hits, back.hits):
        assert (b.input_point_id, b.hit, b.output_point_id) == (a.input_point_id, a.hit, a.output_point_id)
        assert b.sample_rate_hz == FS                  # 1/6.10352e-05 s rounded back to 16384 Hz
        assert b.response_kind == "acceleration"
        rtol = 0 if binary else 1e-10                  # 8-byte binary is exact; ASCII keeps 12 digits
        np.testing.assert_allclose(b.force_n, a.force_n, rtol=rtol, atol=1e-12 if not binary else 0)
        np.testing.assert_allclose(b.response, a.response, rtol=rtol, atol=1e-12 if not binary else 0)


def test_records_pair_up_in_file_order_when_load_case_is_zero(tmp_path):
    hits = _hits(n=512)

    def sets():
        yield _units_set()
        for h in hits:
            common = dict(x_min=0.0, dx=1 / FS, func_type=1, ref_node=0, load_case_id=0, binary=False, id1="x")
            yield _record58(data=h.force_n, spec=13, rsp_node=int(h.input_point_id), **common)
            for k, p in enumerate(h.output_point_id):
                yield _record58(data=h.response[:, k], spec=12, rsp_node=int(p), **common)
    _write_sets(tmp_path / "o.uff", sets())
    back = read_uff_time_records(tmp_path / "o.uff", progress=False)
    assert [(h.input_point_id, h.hit) for h in back.hits] == [("2", 1), ("2", 2), ("5", 1), ("5", 2)]
    np.testing.assert_allclose(back.hits[3].response[:, 1], hits[3].response[:, 1], rtol=1e-10, atol=1e-12)


def test_units_from_164_and_from_axis_labels(tmp_path):
    """mm-based file units (164 length factor 1000: 1 m = 1000 mm), and a response labelled in g."""
    h = _hits(n=256)[0]
    units = dict(_units_set(), units_code=5, units_description="mm (milli newton)", length=1000.0, force=1000.0)

    def sets(label):
        yield units
        common = dict(x_min=0.0, dx=1 / FS, func_type=1, ref_node=2, load_case_id=1, binary=True, id1="x")
        yield _record58(data=h.force_n * 1000, spec=13, rsp_node=2, y_unit="NONE", **common)    # in mN
        yield _record58(data=h.response[:, 0] * (1000 if label == "NONE" else 1 / 9.80665), spec=12, rsp_node=6,
                        y_unit=label, **common)
    for label in ("NONE", "g"):
        _write_sets(tmp_path / f"u_{label}.uff", sets(label))
        back = read_uff_time_records(tmp_path / f"u_{label}.uff", progress=False).hits[0]
        np.testing.assert_allclose(back.force_n, h.force_n, rtol=1e-12)
        np.testing.assert_allclose(back.response[:, 0], h.response[:, 0], rtol=1e-12)


def test_negative_direction_is_sign_flipped(tmp_path):
    h = _hits(n=256)[0]

    def sets():
        common = dict(x_min=0.0, dx=1 / FS, func_type=1, ref_node=2, load_case_id=1, binary=True, id1="x")
        yield _record58(data=h.force_n, spec=13, rsp_node=2, **common)
        d = _record58(data=-h.response[:, 0], spec=12, rsp_node=6, **common)
        d["rsp_dir"] = -3
        yield d
    _write_sets(tmp_path / "d.uff", sets())
    back = read_uff_time_records(tmp_path / "d.uff", progress=False).hits[0]
    np.testing.assert_allclose(back.response[:, 0], h.response[:, 0])


@pytest.mark.parametrize("binary", [True, False])
def test_frf_set_round_trip_through_uff(tmp_path, binary):
    s = frf_set_from_hits(_hits(), TABLE, exp_window_s=0.03, progress=False).frf_set
    write_uff_frf_set(tmp_path / "f.uff", s, binary=binary)
    back = read_uff_frf_set(tmp_path / "f.uff", progress=False)
    np.testing.assert_allclose(back.coherence, s.coherence, rtol=1e-9, atol=1e-12)
    assert back.output_point_id == s.output_point_id and back.input_point_id == s.input_point_id
    assert back.frf_kind == "accelerance" and back.estimator == "imported"
    np.testing.assert_allclose(back.frequency_hz, s.frequency_hz, rtol=1e-5)   # header keeps 6 digits of df
    np.testing.assert_allclose(back.frf, s.frf, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(back.point_xy(["2", "6"]), s.point_xy(["2", "6"]))


def test_time_records_are_not_frfs_and_vice_versa(tmp_path):
    write_uff_time_records(tmp_path / "t.uff", _hits(n=256), point_id=POINTS, point_xy_m=XY)
    with pytest.raises(InputError, match="no FRFs .function type 4.: it holds 12 x function type 1"):
        read_uff_frf_set(tmp_path / "t.uff")
    s = frf_set_from_hits(_hits(), TABLE, exp_window_s=0.03, progress=False).frf_set
    write_uff_frf_set(tmp_path / "f.uff", s)
    with pytest.raises(InputError, match="holds FRFs, not time records"):
        read_uff_time_records(tmp_path / "f.uff")


def test_malformed_files_are_refused_in_one_line(tmp_path):
    good = write_uff_time_records(tmp_path / "good.uff", _hits(n=512), binary=False)
    data = good.read_bytes()
    cases = {
        "empty.uff": (b"", "empty file"),
        "garbage.uff": (np.random.default_rng(0).bytes(5000), "no UFF dataset found"),
        "truncated.uff": (data[: len(data) // 2], "truncated"),
    }
    for name, (content, msg) in cases.items():
        p = tmp_path / name
        p.write_bytes(content)
        with pytest.raises(InputError, match=msg) as e:
            read_uff_time_records(p)
        assert "\n" not in str(e.value) and str(p) in str(e.value)


def test_missing_force_channel_is_refused(tmp_path):
    h = _hits(n=256)[0]

    def sets():
        common = dict(x_min=0.0, dx=1 / FS, func_type=1, ref_node=2, load_case_id=1, binary=True, id1="x")
        yield _record58(data=h.response[:, 0], spec=12, rsp_node=6, **common)
    _write_sets(tmp_path / "nf.uff", sets())
    with pytest.raises(InputError, match="without a force record.*missing force channel"):
        read_uff_time_records(tmp_path / "nf.uff")
