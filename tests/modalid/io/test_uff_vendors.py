"""UFF files the way other systems export them: read correctly, or refused in one line (file, record, problem)."""
from __future__ import annotations

import gc
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from modalid.cli import main
from modalid.errors import InputError
from modalid.io.frf_set import read_frf_set
from modalid.io.uff import read_uff_time_records
from modalid.io.uff_frf import read_uff_frf_set
from modalid.simulate import Fault, exact_frf, simulate_campaign

from tests.support.hammer_truth import FS, POINTS, PULSE_S, RIGID, TRUTH, XY
from tests.support.uff_vendor import ds15, ds58, ds151, ds164, ds2411

LBF, G0, INCH = 4.4482216152605, 9.80665, 0.0254
NODE = {p: 100 + 7 * int(p) for p in POINTS}          # node numbers that are not 1..n
POINT = {str(v): k for k, v in NODE.items()}
INS, OUTS = ["2", "4", "5"], ["6", "1", "3"]           # three accelerometers a hit


@pytest.fixture(scope="module")
def hits():
    return simulate_campaign(TRUTH, RIGID, INS, OUTS, 3, {("4", 3): Fault(weak_factor=0.1)}, seed=4,
                             sample_rate_hz=FS, n_samples=2048, pulse_width_s=PULSE_S, force_noise_n=0.02,
                             response_noise=0.02)


def time_file(path, hits, *, nl="\n", binary=None, precision=8, lc="hit", nodes="15", units=None, scale=(1.0, 1.0),
              rsp_dir=3, force_dir=3, x0=0.0, sep=b"", trailing=b"", labels=("NONE", "NONE"), order="force first",
              mutate=None):
    """Hand-written time records: 151, 164, 15/2411, then per hit a force and three responses."""
    parts = [ds151(nl)] + ([ds164(*units, nl=nl)] if units else [])
    xyz = np.c_[XY, np.zeros(len(POINTS))] * (units[0] if units else 1.0)
    nn = [NODE[p] for p in POINTS]
    parts.append(ds15(nn, xyz, nl) if nodes == "15" else ds2411(nn, xyz, nl))
    recs = []
    for n, h in enumerate(hits, start=1):
        ref = NODE[h.input_point_id]
        load = {"hit": n, "zero": 0, "one": 1, "per point": h.hit}[lc]
        common = dict(dx=1 / FS, x0=x0, load_case=load, ref_node=ref, ref_dir=force_dir, binary=binary,
                      precision=precision, nl=nl)
        group = [dict(data=h.force_n / scale[1] * np.sign(force_dir or 1), spec=13, rsp_node=ref, rsp_dir=force_dir,
                      force_exp=1, y_label="Force", y_unit=labels[1], **common)]
        for k, o in enumerate(h.output_point_id):
            group.append(dict(data=h.response[:, k] / scale[0] * np.sign(rsp_dir or 1), spec=12, rsp_node=NODE[o],
                              rsp_dir=rsp_dir, len_exp=1, y_label="Acceleration", y_unit=labels[0], **common))
        recs.append(group if order == "force first" else group[1:] + group[:1])
    if order == "channel major":
        recs = [[g[k] for g in recs] for k in range(len(recs[0]))]
    flat = [r for g in recs for r in g]
    for k, r in enumerate(flat):
        if mutate:
            mutate(k, r)
        parts.append(ds58(**r))
    Path(path).write_bytes(sep.join(parts) + trailing)
    return Path(path)


def _same_hits(back, hits, rtol, atol=1e-9):
    assert [(POINT[h.input_point_id], h.hit) for h in back.hits] == [(h.input_point_id, h.hit) for h in hits]
    for b, a in zip(back.hits, hits):
        assert [POINT[o] for o in b.output_point_id] == list(a.output_point_id)
        assert b.sample_rate_hz == FS and b.response_kind == "acceleration"
        np.testing.assert_allclose(b.force_n, a.force_n, rtol=rtol, atol=atol * 200)
        np.testing.assert_allclose(b.response, a.response, rtol=rtol, atol=atol * np.abs(a.response).max())


ENCODINGS = {   # name -> (time_file options, relative tolerance of the values read back)
    "ascii double, load case = hit": (dict(), 1e-10),
    "ascii single 6E13.5": (dict(precision=4), 1e-5),
    "58b 8-byte little endian": (dict(binary="<"), 0),
    "58b 8-byte big endian": (dict(binary=">"), 0),
    "58b 4-byte little endian": (dict(binary="<", precision=4), 1e-7),
    "58b 4-byte big endian": (dict(binary=">", precision=4), 1e-7),
    "CRLF ascii": (dict(nl="\r\n"), 1e-10),
    "CRLF 58b": (dict(nl="\r\n", binary="<"), 0),
    "trailing and separating blank lines": (dict(sep=b"\n\n", trailing=b"\n \n\n"), 1e-10),
    "load case ids all 0": (dict(lc="zero"), 1e-10),
    "load case ids all 1": (dict(lc="one", binary="<"), 0),
    "load case = hit number at its point, channel major": (dict(lc="per point", order="channel major"), 1e-10),
    "responses before their force record": (dict(lc="zero", order="force last"), 1e-10),
    "each sensor in turn, then all forces (channel major)": (dict(order="channel major", binary=">"), 0),
    "nodes from 2411 (D exponents)": (dict(nodes="2411"), 1e-10),
    "-z force and responses": (dict(rsp_dir=-3, force_dir=-3), 1e-10),
    "directions 0 (not given)": (dict(rsp_dir=0, force_dir=0), 1e-10),
    "+x responses, -x force": (dict(rsp_dir=1, force_dir=-1), 1e-10),
    "pretrigger: abscissa from -10 ms": (dict(x0=-0.01), 1e-10),
    "164 in mm and N": (dict(units=(1000.0, 1.0), scale=(1e-3, 1.0)), 1e-10),
    "164 in inch and lbf": (dict(units=(1 / INCH, 1 / LBF), scale=(INCH, LBF), binary="<"), 1e-12),
    "labels g and lbf": (dict(labels=("g", "lbf"), scale=(G0, LBF)), 1e-10),
    "labels g and lbf over a 164 in mm": (dict(labels=("g", "lbf"), scale=(G0, LBF), units=(1000.0, 1.0)), 1e-10),
}


@pytest.mark.parametrize("name", list(ENCODINGS))
def test_time_records_of_every_encoding_are_read_in_si(tmp_path, hits, name):
    opts, rtol = ENCODINGS[name]
    path = time_file(tmp_path / "t.uff", hits, **opts)
    back = read_uff_time_records(path, progress=False)
    _same_hits(back, hits, rtol)
    assert back.skipped == ["dataset type 151: 1 skipped (not used by 'modalid frf')"]
    np.testing.assert_allclose(np.array([back.nodes[NODE[p]][:2] for p in POINTS]), XY, rtol=1e-5)
    assert back.hits[0].start_time_s == pytest.approx(opts.get("x0", 0.0), abs=1e-12)
    axis = {1: "x", 2: "y", 3: "z"}.get(abs(opts.get("rsp_dir", 3)), "none")
    assert {h.measured_direction for h in back.hits} == {axis}


def test_files_written_by_pyuff_itself(tmp_path, hits):
    """pyuff's prepare_58 / write_sets (ASCII and 8-byte 58b), load case 0, three responses a hit."""
    import pyuff
    for binary in (0, 1):
        path = tmp_path / f"pyuff_{binary}.uff"
        uff = pyuff.UFF(str(path))
        sets = [pyuff.prepare_164(units_code=1, units_description="SI", temp_mode=2, length=1.0, force=1.0,
                                  temp=1.0, temp_offset=273.15),
                pyuff.prepare_15(node_nums=[NODE[p] for p in POINTS], def_cs=[0] * 6, disp_cs=[0] * 6,
                                 color=[1] * 6, x=list(XY[:, 0]), y=list(XY[:, 1]), z=[0.0] * 6)]
        for h in hits:
            ref = NODE[h.input_point_id]
            chans = [(h.force_n, 13, ref, "N")] + [(h.response[:, k], 12, NODE[o], "m/s^2")
                                                   for k, o in enumerate(h.output_point_id)]
            for y, spec, node, unit in chans:
                sets.append(pyuff.prepare_58(binary=binary, func_type=1, rsp_node=node, rsp_dir=3, ref_node=ref,
                                             ref_dir=3, load_case_id=0, abscissa_spacing=1, abscissa_min=0.0,
                                             abscissa_inc=1 / FS, ordinate_spec_data_type=spec,
                                             ordinate_axis_units_lab=unit, abscissa_spec_data_type=17,
                                             orddenom_spec_data_type=0, z_axis_spec_data_type=0,
                                             data=np.asarray(y, float), x=np.arange(y.size) / FS))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResourceWarning)    # pyuff's 58b writer leaves a handle open
            uff.write_sets(sets, mode="add")
            gc.collect()
        _same_hits(read_uff_time_records(path, progress=False), hits, 0 if binary else 1e-10)


def test_cli_on_a_vendor_file_matches_the_truth_and_logs_the_weak_hit(tmp_path, hits, capsys):
    path = time_file(tmp_path / "vendor.uff", hits, binary=">", precision=4, nl="\r\n", lc="zero",
                     labels=("g", "lbf"), scale=(G0, LBF), nodes="2411", rsp_dir=-3, force_dir=-3, x0=-0.01)
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert "9 x 58b function type 1 (time response), ordinate type 13" in out
    assert "nodes: 6 (x 0.25..0.66 m" in out
    h5 = tmp_path / "frf.h5"
    assert main(["frf", str(path), "--exp-window-s", "0.05", "-o", str(h5)]) == 0
    out = capsys.readouterr().out
    assert f"point {NODE['4']}: 3 hit(s), 2 used" in out and "rejected: point 128 hit 3: too weak" in out
    s = read_frf_set(h5)
    E = exact_frf(TRUTH, RIGID, [POINT[o] for o in s.output_point_id], [POINT[i] for i in s.input_point_id],
                  s.frequency_hz, exp_window_tau_s=0.05)
    band = (s.frequency_hz > 20) & (s.frequency_hz < 1000)
    assert s.frf.shape[1:] == (3, 3)
    assert np.median(np.abs(s.frf - E)[band] / np.abs(E[band])) < 0.01      # noise 0.02 N / 0.02 m/s^2


def _flip(k_bad, field, value):
    def mutate(k, r):
        if k == k_bad:
            r[field] = value
    return mutate


def _scale_record(k_bad, **kw):
    def mutate(k, r):
        if k == k_bad:
            r.update({key: (v(r) if callable(v) else v) for key, v in kw.items()})
    return mutate


TIME_REFUSALS = {   # name -> (time_file options, dataset named, fragment of the one line)
    "response along x": (dict(mutate=_flip(2, "rsp_dir", 1)), 5, "response direction 1 (+x)"),
    "force along -y": (dict(mutate=_flip(4, "rsp_dir", -2)), 7, "force direction -2 (-y)"),
    "excitation about z (rotation)": (dict(mutate=_flip(1, "ref_dir", 6)), 4, "reference (excitation) direction 6"),
    "one record at another sample rate": (dict(mutate=_flip(5, "dx", 1 / 8192)), 8,
                                          "acceleration record has 2048 samples at 8192 Hz, the other records 2048 "
                                          "at 16384 Hz"),
    "one record shorter": (dict(mutate=_scale_record(6, data=lambda r: r["data"][:1024])), 9,
                           "acceleration record has 1024 samples"),
    "a response starting later": (dict(mutate=_flip(3, "x0", 0.001)), 6, "starts at 0.001 s, its force record"),
    "a record in volts": (dict(mutate=_flip(2, "y_unit", "V")), 5, "unit label 'V': the record is not calibrated"),
    "a force unit on an acceleration": (dict(mutate=_flip(2, "y_unit", "lbf")), 5,
                                        "ordinate type 12 (acceleration) but its unit label 'lbf' is a force unit"),
    "an unknown unit label": (dict(mutate=_flip(2, "y_unit", "furlong/s^2")), 5, "is not a unit the toolkit knows"),
    "responses after the last force": (dict(lc="zero", order="force last", mutate=_flip(35, "spec", 12)), 35,
                                       "acceleration record after the last force record"),
    "channel major with load case ids 0": (dict(lc="zero", order="channel major"), 6,
                                           "its reference node 128 is not the node 114 hit in its force record "
                                           "(dataset 30"),
    "a hit's force record missing (load case ids)": (dict(mutate=_flip(16, "spec", 0)), 20,
                                                      "acceleration record of load case 5 (reference node 128) has "
                                                      "no force record of that load case"),
    "reference node disagrees with the hit (file order)": (dict(lc="zero", mutate=_flip(2, "ref_node", 999)), 5,
                                                           "its reference node 999 is not the node 114"),
}


@pytest.mark.parametrize("name", list(TIME_REFUSALS))
def test_bad_time_records_are_refused_in_one_line_naming_the_record(tmp_path, hits, capsys, name):
    opts, dataset, msg = TIME_REFUSALS[name]
    path = time_file(tmp_path / "bad.uff", hits, **opts)
    out = tmp_path / "frf.h5"
    rc = main(["frf", str(path), "-o", str(out)])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == 2 and len(lines) == 1 and "Traceback" not in err and not out.exists()
    assert lines[0].startswith(f"modalid: error: {path}: dataset {dataset} (type 58): "), lines[0]
    assert msg in lines[0], lines[0]
    assert main(["inspect", str(path)]) == 0           # inspect still summarises it


# --------------------------------------------------------------------------- FRF exports

DF = 2.0
F = np.arange(257) * DF
FRF_OUT, FRF_IN = ["6", "1", "3"], ["2", "4"]
SPEC = {"receptance": 8, "mobility": 11, "accelerance": 12}


@pytest.fixture(scope="module")
def truth_frf():
    f = np.where(F == 0, 1e-9, F)
    coh = np.random.default_rng(0).uniform(0.5, 1.0, (F.size, 3, 2))
    return {k: exact_frf(TRUTH, RIGID, FRF_OUT, FRF_IN, f, kind=k) for k in SPEC}, coh


def frf_file(path, truth, kind="accelerance", *, units=None, scale=1.0, y_unit="NONE", d_unit="NONE", spec=None,
             denom=13, coherence=True, rsp_dir=3, ref_dir=3, nodes="15", binary=None, precision=8, nl="\n",
             mutate=None):
    H, coh = truth
    parts = [ds151(nl)] + ([ds164(*units, nl=nl)] if units else [])
    xyz = np.c_[XY, np.zeros(len(POINTS))] * (units[0] if units else 1.0)
    parts.append((ds15 if nodes == "15" else ds2411)([NODE[p] for p in POINTS], xyz, nl))
    k = 0
    sign = (-1 if rsp_dir < 0 else 1) * (-1 if ref_dir < 0 else 1)
    for j, pin in enumerate(FRF_IN):
        for i, pout in enumerate(FRF_OUT):
            common = dict(dx=DF, rsp_node=NODE[pout], rsp_dir=rsp_dir, ref_node=NODE[pin], ref_dir=ref_dir, x_spec=18,
                          x_label="Frequency", x_unit="Hz", binary=binary, precision=precision, nl=nl)
            r = dict(data=H[kind][:, i, j] / scale * sign, func_type=4, spec=SPEC[kind] if spec is None else spec,
                     len_exp=1, denom_spec=denom, denom_force_exp=1, y_label=kind, y_unit=y_unit,
                     denom_label="Force", denom_unit=d_unit, **common)
            if mutate:
                mutate(k, r)
            parts.append(ds58(**r))
            k += 1
            if coherence:
                parts.append(ds58(coh[:, i, j], func_type=6, spec=0, **common))
    Path(path).write_bytes(b"".join(parts))
    return Path(path)


FRF_EXPORTS = {   # name -> (kind, frf_file options, relative tolerance)
    "accelerance, SI labels": ("accelerance", dict(y_unit="m/s^2", d_unit="N"), 1e-10),
    "mobility, 164 in mm": ("mobility", dict(units=(1000.0, 1.0), scale=1e-3), 1e-10),
    "receptance, 164 in inch and lbf": ("receptance", dict(units=(1 / INCH, 1 / LBF), scale=INCH / LBF), 1e-10),
    "accelerance, labels g and lbf": ("accelerance", dict(y_unit="g", d_unit="lbf", scale=G0 / LBF), 1e-10),
    "accelerance, label g/lbf": ("accelerance", dict(y_unit="g/lbf", scale=G0 / LBF), 1e-10),
    "mobility, labels mm/s and N": ("mobility", dict(y_unit="mm/s", d_unit="N", scale=1e-3), 1e-10),
    "receptance, label mm/N over a 164 in inch": ("receptance", dict(y_unit="mm/N", units=(1 / INCH, 1.0),
                                                                     scale=1e-3), 1e-10),
    "accelerance, type 1 and label (1/N)*(m/s²)": ("accelerance", dict(spec=1, denom=0, y_unit="(1/N)*(m/s²)"),
                                                   1e-10),
    "accelerance, types 0 and labels only": ("accelerance", dict(spec=0, denom=0, y_unit="m/s^2", d_unit="N"),
                                             1e-10),
    "reference along -z": ("accelerance", dict(ref_dir=-3), 1e-10),
    "response and reference along -z": ("accelerance", dict(ref_dir=-3, rsp_dir=-3), 1e-10),
    "directions 0": ("accelerance", dict(ref_dir=0, rsp_dir=0), 1e-10),
    "58b 4-byte big endian, 2411 nodes, CRLF": ("accelerance", dict(binary=">", precision=4, nodes="2411",
                                                                    nl="\r\n"), 1e-6),
    "58b 8-byte little endian": ("mobility", dict(binary="<"), 0),
    "ascii single precision": ("receptance", dict(precision=4), 1e-5),
}


@pytest.mark.parametrize("name", list(FRF_EXPORTS))
def test_frf_exports_are_read_in_si_with_their_coherence(tmp_path, truth_frf, name):
    kind, opts, rtol = FRF_EXPORTS[name]
    s = read_uff_frf_set(frf_file(tmp_path / "f.uff", truth_frf, kind, **opts), progress=False)
    assert s.frf_kind == kind and s.estimator == "imported"
    assert [POINT[o] for o in s.output_point_id] == FRF_OUT and [POINT[i] for i in s.input_point_id] == FRF_IN
    np.testing.assert_allclose(s.frequency_hz, F[1:])                         # the 0 Hz line is dropped
    E = truth_frf[0][kind][1:]          # exact, e^{+i w t}: equality also checks the sign convention survives
    assert np.max(np.abs(s.frf - E) / np.abs(E)) <= max(rtol, 1e-15) * 5
    np.testing.assert_allclose(s.coherence, truth_frf[1][1:], atol=1e-5 if opts.get("precision") == 4 else 1e-10)
    np.testing.assert_allclose(s.point_xy([str(NODE[p]) for p in POINTS]), XY, rtol=1e-5)


def test_frf_export_through_the_cli(tmp_path, truth_frf, capsys):
    path = frf_file(tmp_path / "f.uff", truth_frf, "mobility", y_unit="in/s", d_unit="lbf", scale=INCH / LBF)
    out = tmp_path / "f.h5"
    assert main(["frf", str(path), "-o", str(out)]) == 0
    assert "FRFs imported (3 output(s) x 2 input(s))" in capsys.readouterr().out
    s = read_frf_set(out)
    np.testing.assert_allclose(s.frf, truth_frf[0]["mobility"][1:], rtol=1e-9)
    assert main(["inspect", str(path)]) == 0
    assert "6 x 58 function type 6 (coherence)" in capsys.readouterr().out


def test_frf_without_coherence_is_stored_with_coherence_one_and_a_warning(tmp_path, truth_frf):
    with pytest.warns(UserWarning, match="no coherence"):
        s = read_uff_frf_set(frf_file(tmp_path / "f.uff", truth_frf, coherence=False), progress=False)
    assert np.all(s.coherence == 1.0)


FRF_REFUSALS = {
    "response along x": (dict(mutate=_flip(1, "rsp_dir", 1)), 5, "response direction 1 (+x)"),
    "reference along y": (dict(mutate=_flip(0, "ref_dir", 2)), 3, "reference direction 2 (+y)"),
    "transmissibility (acceleration over acceleration)": (dict(denom=12), 3, "denominator type 12 (acceleration)"),
    "denominator in g": (dict(d_unit="g"), 3, "denominator unit 'g' is not a force"),
    "numerator type disagrees with its label": (dict(y_unit="mm/s"), 3,
                                                "ordinate type 12 (acceleration) but its unit label 'mm/s'"),
    "kind unknown": (dict(spec=0, denom=0), 3, "cannot tell the FRF kind"),
    "a shorter frequency axis": (dict(mutate=_scale_record(2, data=lambda r: r["data"][:200])), 7,
                                 "frequency axis (200 lines, 0..398 Hz) differs from the first FRF's"),
}


@pytest.mark.parametrize("name", list(FRF_REFUSALS))
def test_bad_frf_exports_are_refused_in_one_line(tmp_path, truth_frf, capsys, name):
    opts, dataset, msg = FRF_REFUSALS[name]
    path = frf_file(tmp_path / "bad.uff", truth_frf, **opts)
    out = tmp_path / "f.h5"
    rc = main(["frf", str(path), "-o", str(out)])
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == 2 and len(lines) == 1 and not out.exists() and "Traceback" not in err
    assert lines[0].startswith(f"modalid: error: {path}: dataset {dataset} (type 58): ") and msg in lines[0], lines[0]
    with pytest.raises(InputError, match="dataset"):
        read_uff_frf_set(path, progress=False)


# --------------------------------------------------------------------------- awkward bytes, big files


def test_binary_payload_that_contains_the_delimiter_bytes(tmp_path, hits):
    """A 58b value whose 8 bytes read '    -1' + LF: the header's byte count, not the pattern, ends the dataset."""
    import struct
    trap = struct.unpack("<d", b"    -1\n ")[0]
    assert np.isfinite(trap)
    h = hits[0]
    force = h.force_n.copy()
    force[-1] = trap
    data = ds58(force, dx=1 / FS, spec=13, rsp_node=NODE["2"], ref_node=NODE["2"], load_case=1, binary="<")
    data += ds58(h.response[:, 0], dx=1 / FS, spec=12, rsp_node=NODE["6"], ref_node=NODE["2"], load_case=1,
                 binary="<")
    (tmp_path / "trap.uff").write_bytes(data)
    back = read_uff_time_records(tmp_path / "trap.uff", progress=False).hits
    assert len(back) == 1 and back[0].force_n[-1] == trap
    np.testing.assert_array_equal(back[0].response[:, 0], h.response[:, 0])


def test_ascii_numbers_off_pyuffs_columns_are_read(tmp_path, hits):
    """Double precision (type 4) written in 6E13.5 columns, and Fortran D exponents: split on blanks."""
    h = hits[0]
    recs = []
    for y, spec, node in ((h.force_n, 13, NODE["2"]), (h.response[:, 0], 12, NODE["6"])):
        text = ds58(y, dx=1 / FS, spec=spec, rsp_node=node, ref_node=NODE["2"], load_case=1, precision=4).decode()
        lines = text.splitlines(keepends=True)
        lines[8] = lines[8][:9] + "4" + lines[8][10:]          # claims double precision
        if spec == 12:                                           # Fortran D exponents in the data
            lines[13:] = [line.replace("E", "D") for line in lines[13:]]
        recs.append("".join(lines).encode())
    (tmp_path / "cols.uff").write_bytes(b"".join(recs))
    back = read_uff_time_records(tmp_path / "cols.uff", progress=False).hits[0]
    np.testing.assert_allclose(back.force_n, h.force_n, rtol=1e-5, atol=1e-4)
    np.testing.assert_allclose(back.response[:, 0], h.response[:, 0], rtol=1e-5, atol=1e-4)


def _vm(field):
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise KeyError(field)


@pytest.mark.skipif(not Path("/proc/self/clear_refs").exists(), reason="needs Linux /proc to reset the peak RSS")
def test_a_file_of_thousands_of_records_is_read_with_flat_memory(tmp_path):
    """2000 ASCII records: the peak memory while reading stays near the data kept, not the file size."""
    n, n_hits = 512, 1000
    t = np.arange(n) / FS
    pulse = np.where((t > 0.002) & (t < 0.003), 200 * np.sin(np.pi * (t - 0.002) / 0.001), 0.0)
    path = tmp_path / "big.uff"
    with open(path, "wb") as fh:
        for k in range(n_hits):
            node = 1 + k % 40
            fh.write(ds58(pulse * (1 + 0.001 * k), dx=1 / FS, spec=13, rsp_node=node, ref_node=node, load_case=0))
            fh.write(ds58(np.sin(2 * np.pi * 150 * t) * (1 + 0.001 * k), dx=1 / FS, spec=12, rsp_node=500,
                          ref_node=node, load_case=0))
    read_uff_time_records(_small(tmp_path), progress=False)       # imports and caches warmed up
    gc.collect()
    try:
        Path("/proc/self/clear_refs").write_text("5")      # reset VmHWM to the current RSS
    except OSError:
        pytest.skip("cannot reset the peak RSS here")
    before = _vm("VmRSS")
    back = read_uff_time_records(path, progress=False)
    peak = _vm("VmHWM") - before
    kept = sum(h.force_n.nbytes + h.response.nbytes for h in back.hits)
    assert len(back.hits) == n_hits and back.hits[-1].hit == n_hits // 40
    np.testing.assert_allclose(back.hits[7].force_n, pulse * 1.007, rtol=1e-10, atol=1e-9)
    size = path.stat().st_size
    assert size > 2.5 * kept                       # the ASCII file is much larger than the data it holds
    # pyuff's own scan alone holds the whole file (size > 2.5 x kept); reading here peaks near the data kept
    assert peak < 2.0 * kept + 4 * 2 ** 20, (peak / 2 ** 20, kept / 2 ** 20, size / 2 ** 20)


def _small(tmp_path):
    p = tmp_path / "warm.uff"
    t = np.arange(64)
    p.write_bytes(ds58(np.exp(-((t - 10) / 2.0) ** 2), dx=1 / FS, spec=13, rsp_node=1, ref_node=1)
                  + ds58(np.sin(t / 3.0), dx=1 / FS, spec=12, rsp_node=2, ref_node=1))
    return p


def test_csv_hit_at_another_sample_rate_is_refused_naming_the_line(tmp_path, capsys):
    rows = ["hit,point,time_s,force_n,a_6_m_per_s2"]
    for hit, dt in ((1, 1e-3), (2, 2e-3)):
        rows += [f"{hit},1,{k * dt},{1.0 if k == 2 else 0.0},0.1" for k in range(6)]
    (tmp_path / "t.csv").write_text("\n".join(rows) + "\n")
    rc = main(["frf", str(tmp_path / "t.csv"), "-o", str(tmp_path / "x.h5")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "t.csv: line 8" in err and "hit 2 is sampled at 500 Hz, the first hit at 1000 Hz" in err


def _set_nbytes(block: bytes, n: int) -> bytes:
    first, line2, rest = block.split(b"\n", 2)
    return first + b"\n" + line2[:31] + b"%12d" % n + line2[43:] + b"\n" + rest


def _pair(h, **kw):
    """One hit (force + one response) as two datasets 58, options for both."""
    c = dict(dx=1 / FS, ref_node=NODE["2"], load_case=1)
    c.update(kw)
    return (ds58(h.force_n, spec=13, rsp_node=NODE["2"], **c),
            ds58(h.response[:, 0], spec=12, rsp_node=NODE["6"], **c))


ODD_BYTES = {   # name -> function of the two datasets -> file bytes (read back exactly or to 6 digits)
    "58b byte count too small (old pyuff writers)": lambda f, r: _set_nbytes(f, 1000) + _set_nbytes(r, 1000),
    "58b byte count too large": lambda f, r: _set_nbytes(f, 10 ** 6) + _set_nbytes(r, 10 ** 6),
    "58b data followed by CRLF before the closing -1": lambda f, r: f[:-7] + b"\r\n    -1\n" + r[:-7] + b"\r\n    -1\n",
    "no line end at the end of the file": lambda f, r: f + r[:-1],
}


@pytest.mark.parametrize("name", list(ODD_BYTES))
def test_odd_binary_layouts_are_read(tmp_path, hits, name):
    h = hits[0]
    (tmp_path / "o.uff").write_bytes(ODD_BYTES[name](*_pair(h, binary="<")))
    back = read_uff_time_records(tmp_path / "o.uff", progress=False).hits
    assert len(back) == 1
    np.testing.assert_array_equal(back[0].force_n, h.force_n)
    np.testing.assert_array_equal(back[0].response[:, 0], h.response[:, 0])


def test_stored_time_axis_and_milliseconds(tmp_path, hits):
    """Uneven-abscissa layout (times stored in E13.5) of an even record; a time axis labelled 'ms'."""
    h = hits[0]
    t = np.arange(h.n_samples) / FS - 0.005
    (tmp_path / "x.uff").write_bytes(b"".join(_pair(h, dx=0.0, x=t)))
    (tmp_path / "ms.uff").write_bytes(b"".join(_pair(h, dx=1e3 / FS, x0=-5.0, x_unit="ms")))
    for name in ("x.uff", "ms.uff"):
        b = read_uff_time_records(tmp_path / name, progress=False).hits[0]
        assert b.sample_rate_hz == FS and b.start_time_s == pytest.approx(-0.005, abs=1e-9)
        np.testing.assert_allclose(b.response[:, 0], h.response[:, 0], rtol=1e-10, atol=1e-12)


def test_malformed_layouts_are_refused_in_one_line(tmp_path, hits, capsys):
    h = hits[0]
    f, r = _pair(h)
    t = np.arange(h.n_samples) / FS
    jitter = t + np.where(np.arange(t.size) % 2, 0.3 / FS, 0.0)
    cases = {
        "junk.uff": (f + b"exported by X\n" + r, "byte 5: truncated or corrupted: 14 bytes of text outside any dataset"),
        "complex.uff": (ds58(h.force_n + 0j, dx=1 / FS, spec=13, rsp_node=1, ref_node=1) + r,
                        "dataset 1 (type 58): time record holds complex values"),
        "jitter.uff": (b"".join(_pair(h, dx=0.0, x=jitter)), "dataset 1 (type 58): time record is unevenly sampled"),
        "unclosed.uff": (f + r[:-7], "truncated: dataset 2 opens with '    -1' but never ends with one"),
    }
    for name, (content, msg) in cases.items():
        (tmp_path / name).write_bytes(content)
        rc = main(["frf", str(tmp_path / name), "-o", str(tmp_path / "o.h5")])
        err = capsys.readouterr().err
        lines = [line for line in err.splitlines() if line.strip()]
        assert rc == 2 and len(lines) == 1 and f"{tmp_path / name}: " in lines[0], err
        assert msg.replace("byte 5", f"byte {len(f)}") in lines[0], lines[0]
        assert not (tmp_path / "o.h5").exists()


def test_time_records_next_to_frfs_use_the_time_records_and_list_the_frfs(tmp_path, hits, truth_frf):
    path = time_file(tmp_path / "t.uff", hits[:3])
    frfs = frf_file(tmp_path / "f.uff", truth_frf).read_bytes()
    path.write_bytes(path.read_bytes() + frfs[frfs.index(b"    -1\n    58\n"):])      # the 58s of the FRF file
    back = read_uff_time_records(path, progress=False)
    _same_hits(back, hits[:3], 1e-10)
    assert "6 dataset(s) 58 of function type 4 (frequency response function) skipped: only time responses are used" \
        in back.skipped
    assert "6 dataset(s) 58 of function type 6 (coherence) skipped: only time responses are used" in back.skipped


def test_bad_coherence_records_are_refused_naming_them(tmp_path, truth_frf):
    base = frf_file(tmp_path / "f.uff", truth_frf).read_bytes()
    common = dict(dx=DF, func_type=6, spec=0, x_spec=18, x_unit="Hz", ref_node=NODE["2"])
    cases = {"orphan.uff": (ds58(truth_frf[1][:, 0, 0], rsp_node=999, **common),
                            "dataset 15 (type 58): coherence record without an FRF of the same response and reference"),
             "above1.uff": (ds58(np.full(F.size, 1.5), rsp_node=999, **common),
                            "dataset 15 (type 58): coherence outside [0, 1] (1.5..1.5)")}
    for name, (extra, msg) in cases.items():
        (tmp_path / name).write_bytes(base + extra)
        with pytest.raises(InputError, match=re.escape(msg)):
            read_uff_frf_set(tmp_path / name, progress=False)


def test_inspect_flags_directions_off_z(tmp_path, hits, capsys):
    path = time_file(tmp_path / "x.uff", hits[:2], mutate=_flip(2, "rsp_dir", 1))
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert "107:1" in out and "(directions [1, 3] mix axes: refused by 'modalid frf', one axis a test)" in out
