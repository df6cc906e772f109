"""Several runs, one modal model (modalid.frf.combine, modalid.identify.runs), against a known racket.

Tolerances as test_identify_selection (the runs of :mod:`run_sets`: 1-2 % complex noise of each FRF's RMS,
0.5 Hz lines, band 60-1150 Hz, default settings): every mode found once, frequency within 0.3 %, damping within
25 %, MAC > 0.98 over the union of the points, mass normalisation within 10 %.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from modalid.errors import InputError
from modalid.frf.combine import combine_runs
from modalid.identify.pipeline import identify
from modalid.identify.runs import identify_runs, run_agreement
from modalid.identify.scaling import rank_one
from tests.support.run_sets import A, B, FACE, FRAME, check_union, run, truth

pytestmark = pytest.mark.numerics
BAND = (60.0, 1150.0)
IDS, XY, REGION, TRUTH = truth()
ALL = tuple(IDS)
TORSION = [1, 4]           # T1 412 Hz, T2 905 Hz: zero on the long axis, where B sits
F_REF = "P16"              # a face point off the axis, away from the nodes: a reference that sees every mode


def fit(sets, **kw):
    c = combine_runs(sets, [f"run{k + 1}.h5" for k in range(len(sets))])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return c, identify(c.frf_set, BAND, progress=False, **kw)


def test_two_references_each_on_a_node_line_give_every_mode_scaled_from_the_other():
    # A sits on the node line of the 1st bending mode, B on the long axis where both torsion modes are zero
    sets = [run([A], ALL, seed=1), run([B], ALL, seed=2)]
    c, ident = fit(sets)
    assert c.frf_set.complete and c.frf_set.frf.shape[1:] == (2, 26)          # poly-reference, two references
    check_union(ident, TRUTH, IDS)
    assert ident.mode_flags() == [""] * 6
    sp = ident.real_modes.scale_points
    assert sp[0] == B                                        # bending 1: scaled from B, A is on its node
    assert all(sp[k] == A for k in TORSION)                  # torsion: scaled from A, B is on its node line
    # run B alone cannot see the torsion modes at all: the combination finds them
    alone = identify(sets[1], BAND, progress=False)
    assert not np.any(np.abs(alone.natural_frequency_hz[:, None] / TRUTH["frequency_hz"][TORSION] - 1) < 0.01)
    ag = run_agreement(ident, c)
    assert ag.pairs.tolist() == [[0, 1]] and len(ag.shared[0]) == 26
    assert not ag.seen[1, TORSION].any() and ag.seen[0].all()
    both = [2, 3, 5]                                         # bending 2-4: seen and scaled by both runs
    assert np.all(ag.mac[0, both] > 0.99), ag.mac
    np.testing.assert_allclose(ag.scale_ratio[0, both], 1.0, atol=0.05)
    assert np.isnan(ag.scale_ratio[0, 0])                    # run 1's driving point is on that mode's node
    assert "not in run2.h5" in ag.format()


def test_face_run_and_frame_run_with_a_shared_reference_give_shapes_over_the_union():
    # disjoint roving points; the reference is hit in both runs (the one shared point)
    sets = [run([F_REF], FACE, seed=3, noise=0.02), run([F_REF], FRAME + (F_REF,), seed=4, noise=0.02)]
    c, ident = fit(sets)
    assert c.n_duplicates == 1 and c.frf_set.frf.shape[1:] == (1, 24)
    mm = check_union(ident, TRUTH, IDS)
    assert sorted(mm.point_id) == sorted(FACE + FRAME)                  # one value a point
    assert ident.real_modes.scale_points == (F_REF,) * 6
    ag = run_agreement(ident, c)
    assert ag.shared == ((F_REF,),)
    assert np.all(np.isnan(ag.mac))                                     # one shared point: no MAC
    np.testing.assert_allclose(ag.scale_ratio[0], 1.0, atol=0.05)      # both runs scale every mode alike
    # the shared point's one value: the truth's within the scaling tolerance
    k = mm.point_id.index(F_REF)
    ref = TRUTH["shape"][IDS.index(F_REF)]
    np.testing.assert_allclose(np.abs(mm.mode_shape[k]), np.abs(ref), rtol=0.1)


def test_incomplete_matrix_common_denominator_and_points_measured_twice():
    # run 1: A with the face and two frame points; run 2: B with the frame and four face points
    sets = [run([A], FACE + (A, "P19", "P20"), seed=5), run([B], FRAME + (B, "P1", "P2", "P3", "P4"), seed=6)]
    c, ident = fit(sets)
    s = c.frf_set
    assert not s.complete and s.measured_mask.sum() == 32 and s.frf.shape[1:] == (2, 26)
    assert "common denominator" in c.describe()
    check_union(ident, TRUTH, IDS)
    # the torsion's value at the points B alone measured rests on noise (B on the axis): flagged, 0 (truth 0)
    flags = ident.mode_flags()
    assert [k for k, f in enumerate(flags) if "U" in f] == TORSION
    mm = ident.modal_model()
    und = mm.extras["mode_point_undetermined"][0].astype(bool)
    pts = {mm.point_id[i] for i in np.flatnonzero(und.any(axis=1))}
    assert pts <= set(FRAME) | {B}
    assert np.all(mm.mode_shape[und] == 0.0)
    ag = run_agreement(ident, c)
    assert set(ag.shared[0]) == {"P1", "P2", "P3", "P4", "P19", "P20"}
    assert np.all(ag.mac[0, [0, 2, 3, 5]] > 0.99)
    np.testing.assert_allclose(ag.scale_ratio[0, [2, 3, 5]], 1.0, atol=0.05)


def test_three_runs_of_one_racket():
    sets = [run([A], FACE[:12] + (A,), seed=7, noise=0.02), run([B], FRAME + (B, "P1"), seed=8, noise=0.02),
            run([F_REF], FACE[9:] + ("P19", "P24"), seed=9, noise=0.02)]
    c, ident = fit(sets)
    check_union(ident, TRUTH, IDS)
    ag = run_agreement(ident, c)
    assert len(ag.pairs) == 3


def test_a_shaker_run_joins_a_hammer_run_by_reciprocity():
    # run 2 measured from the other side: the points as outputs, B as the input
    plain = fit([run([A], ALL, seed=1), run([B], ALL, seed=2)])[1]
    c, ident = fit([run([A], ALL, seed=1), run([B], ALL, seed=2, transpose=True)])
    assert [r.transposed for r in c.runs] == [False, True] and c.frf_set.complete
    np.testing.assert_allclose(ident.natural_frequency_hz, plain.natural_frequency_hz, rtol=1e-9)
    np.testing.assert_allclose(ident.modal_model().mode_shape, plain.modal_model().mode_shape, rtol=1e-6, atol=1e-9)


def test_a_mobility_run_is_converted_to_the_first_runs_kind():
    plain = fit([run([A], ALL, seed=1), run([B], ALL, seed=2)])[1]
    c, ident = fit([run([A], ALL, seed=1), run([B], ALL, seed=2, kind="mobility")])
    assert c.frf_set.frf_kind == "accelerance" and c.runs[1].kind == "mobility"
    assert "mobility converted" in c.describe()
    np.testing.assert_allclose(c.frf_set.frf, fit([run([A], ALL, seed=1), run([B], ALL, seed=2)])[0].frf_set.frf,
                               rtol=1e-12, atol=0)
    np.testing.assert_allclose(ident.natural_frequency_hz, plain.natural_frequency_hz, rtol=1e-9)


def test_runs_are_cut_to_their_common_lines():
    c = combine_runs([run([A], ALL, seed=1), run([B], ALL, seed=2, fmax=1150.0)])
    f = c.frf_set.frequency_hz
    assert f[-1] == pytest.approx(1150.0) and f.size == 2300
    assert all(r.frf_set.frequency_hz.size == f.size for r in c.runs)


def test_one_run_is_passed_through_unchanged():
    s = run([A], ALL, seed=1)
    c = combine_runs([s])
    assert c.frf_set is s and c.n_duplicates == 0


@pytest.mark.parametrize("second, words", [
    (dict(direction="x"), "measured along x, run1.h5 along z"),
    (dict(df=0.25), "frequency lines every 0.25 Hz"),
    (dict(tau_s=0.2), "exponential window tau 0.2 s, run1.h5 none"),
], ids=["directions", "lines", "windows"])
def test_irreconcilable_runs_are_refused_naming_the_run_and_the_fix(second, words):
    first = run([A], ALL, seed=1, direction="z")
    with pytest.raises(InputError) as exc:
        combine_runs([first, run([B], ALL, seed=2, **{"direction": "z", **second})], ["run1.h5", "run2.h5"])
    msg = str(exc.value)
    assert msg.startswith("run2.h5: ") and words in msg and "\n" not in msg
    assert any(fix in msg for fix in ("fit the runs of each direction separately", "same sample rate",
                                      "same exponential window"))


def test_a_run_that_does_not_say_its_direction_takes_the_others():
    c = combine_runs([run([A], ALL, seed=1, direction="none"), run([B], ALL, seed=2, direction="y")])
    assert c.frf_set.measured_direction == "y"


def test_a_point_id_at_two_places_and_runs_without_a_common_point_are_refused():
    import dataclasses
    s1, s2 = run([A], FACE + (A,), seed=1), run([B], FRAME + (B,), seed=2)
    with pytest.raises(InputError, match="shares no reference and no roving point with run1.h5"):
        combine_runs([s1, s2], ["run1.h5", "run2.h5"])
    xy = np.array(s2.point_xy_m)
    xy[0, 0] += 0.01
    with pytest.raises(InputError, match=r"run2.h5: point 'P1' is at \(0.4300, -0.0600\) m, in run1.h5 at "
                                         r"\(0.4200, -0.0600\) m"):
        combine_runs([s1, dataclasses.replace(run([B], FRAME + (B, "P1"), seed=2), point_xy_m=xy)],
                     ["run1.h5", "run2.h5"])


def test_rank_one_of_a_masked_matrix():
    rng = np.random.default_rng(0)
    u, v = rng.standard_normal(5), rng.standard_normal(7)
    a = np.outer(u, v)
    mask = rng.random(a.shape) < 0.6
    mask[:, 0] = True                                        # connected
    mask[0, :] = True
    uu, vv, s = rank_one(np.where(mask, a, 99.0), mask)      # the unmasked entries are never read
    np.testing.assert_allclose(s * np.outer(uu, vv), a, rtol=1e-8, atol=1e-10)
    full = rank_one(a)
    U, S, Vt = np.linalg.svd(a)
    assert full[2] == pytest.approx(S[0], rel=1e-12)


def test_the_measured_mask_survives_a_file_round_trip(tmp_path):
    from modalid.io.frf_set import read_frf_set, write_frf_set
    c = combine_runs([run([A], FACE + (A, "P19"), seed=5), run([B], FRAME + (B, "P1"), seed=6)])
    back = read_frf_set(write_frf_set(tmp_path / "runs.h5", c.frf_set))
    assert not back.complete
    np.testing.assert_array_equal(back.measured_mask, c.frf_set.measured_mask)
    assert read_frf_set(write_frf_set(tmp_path / "one.h5", run([A], ALL))).complete


def test_fit_cli_with_several_runs(tmp_path, capsys):
    from modalid.cli import main
    from modalid.io.frf_set import write_frf_set
    from modalid.model.file import read_model
    p1 = write_frf_set(tmp_path / "face.h5", run([F_REF], FACE, seed=3))
    p2 = write_frf_set(tmp_path / "frame.h5", run([F_REF], FRAME + (F_REF, "P1", "P7"), seed=4))
    out = tmp_path / "modes.h5"
    rc = main(["fit", str(p1), str(p2), "--band-hz", *map(str, BAND), "-o", str(out)])
    o, err = capsys.readouterr()
    assert rc == 0, err
    assert "2 runs: " in o and "agreement of the runs" in o and "(3 shared point(s))" in o
    m = read_model(out, require=("modal",))
    assert [s.path for s in m.provenance.sources if s.role == "frf"] == [str(p1), str(p2)]
    assert [r["file"] for r in m.provenance.settings["runs"]] == [str(p1), str(p2)]
    assert list(m.modal.extras["run_file"][0]) == [str(p1), str(p2)]
    np.testing.assert_allclose(m.modal.extras["run_pair_mac"][0][0], 1.0, atol=0.01)
    assert m.modal.n_modes == 6 and len(m.modal.point_id) == 24
    # a refusal: one line naming the run, exit 2, nothing written
    p3 = write_frf_set(tmp_path / "x.h5", run([F_REF], FRAME, seed=4, direction="x"))
    p4 = write_frf_set(tmp_path / "z.h5", run([F_REF], FACE, seed=3, direction="z"))
    out2 = tmp_path / "none.h5"
    assert main(["fit", str(p4), str(p3), "--band-hz", *map(str, BAND), "-o", str(out2)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"modalid: error: {p3}: measured along x") and "\n" not in err
    assert not out2.exists()


def _uff(path, s, label="m/s^2", factor=1.0):
    """The FRF set ``s`` as a UFF file of FRFs (58, function type 4), nodes = the point numbers, the numerator in
    ``label`` (values divided by ``factor``, the label's SI value)."""
    pyuff = pytest.importorskip("pyuff")
    df = float(s.frequency_hz[1] - s.frequency_hz[0])
    sets = [pyuff.prepare_58(func_type=4, rsp_node=int(out[1:]), rsp_dir=3, ref_node=int(inp[1:]), ref_dir=3,
                             data=s.frf[:, o, i] / factor, x=s.frequency_hz, abscissa_spacing=1,
                             abscissa_min=float(s.frequency_hz[0]), abscissa_inc=df, ordinate_spec_data_type=12,
                             orddenom_spec_data_type=13, ordinate_axis_units_lab=label,
                             orddenom_axis_units_lab="N", id1=f"H {out}/{inp}")
            for o, out in enumerate(s.output_point_id) for i, inp in enumerate(s.input_point_id)]
    pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")
    return path


def test_fit_cli_with_uff_runs_and_one_point_table(tmp_path, capsys):
    from modalid.cli import main
    from modalid.model.file import read_model
    p1 = _uff(tmp_path / "acc_a.uff", run([A], ALL, seed=1, df=1.0))
    p2 = _uff(tmp_path / "acc_b.uff", run([B], ALL, seed=2, df=1.0))
    pts = tmp_path / "points.csv"
    pts.write_text("point,x_m,y_m,region\n" + "".join(f"{p[1:]},{x},{y},{r}\n" for p, (x, y), r in
                                                      zip(IDS, XY, REGION)))
    out = tmp_path / "modes.h5"
    rc = main(["fit", str(p1), str(p2), "--points", str(pts), "--band-hz", *map(str, BAND), "-o", str(out)])
    o, err = capsys.readouterr()
    assert rc == 0, err
    assert "poly-reference, 2 reference(s)" in o and "measured along z" not in o
    m = read_model(out, require=("modal",))
    assert m.modal.measured_direction == "z" and m.modal.mass_normalised
    np.testing.assert_allclose(m.modal.natural_frequency_hz, TRUTH["frequency_hz"], rtol=3e-3)
    scale = m.modal.extras["mode_scale_point"][0]
    assert scale[0] == B[1:] and scale[1] == A[1:]        # each mode scaled from the run whose reference sees it


def test_runs_in_different_units_are_converted_and_an_uncalibrated_run_is_refused(tmp_path, capsys):
    from modalid.cli import main
    from modalid.model.file import read_model
    pts = tmp_path / "points.csv"
    pts.write_text("point,x_m,y_m,region\n" + "".join(f"{p[1:]},{x},{y},{r}\n" for p, (x, y), r in
                                                      zip(IDS, XY, REGION)))
    p1 = _uff(tmp_path / "acc_a.uff", run([A], ALL, seed=1, df=1.0))
    outs = {}
    for name, label, factor in (("si", "m/s^2", 1.0), ("g", "g", 9.80665)):
        p2 = _uff(tmp_path / f"acc_b_{name}.uff", run([B], ALL, seed=2, df=1.0), label=label, factor=factor)
        out = tmp_path / f"modes_{name}.h5"
        rc = main(["fit", str(p1), str(p2), "--points", str(pts), "--band-hz", *map(str, BAND), "-o", str(out)])
        assert rc == 0, capsys.readouterr().err
        outs[name] = read_model(out, require=("modal",)).modal
    # the same modes to the precision of the files (UFF 58 ASCII: 5 decimals of the mantissa)
    np.testing.assert_allclose(outs["g"].natural_frequency_hz, outs["si"].natural_frequency_hz, rtol=1e-5)
    np.testing.assert_allclose(outs["g"].mode_shape, outs["si"].mode_shape, rtol=1e-3, atol=1e-3)
    p3 = _uff(tmp_path / "acc_b_volts.uff", run([B], ALL, seed=2, df=1.0), label="V")
    capsys.readouterr()
    rc = main(["fit", str(p1), str(p3), "--points", str(pts), "--band-hz", *map(str, BAND), "-o",
               str(tmp_path / "none.h5")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and str(p3) in err and "\n" not in err and not (tmp_path / "none.h5").exists()


def test_identify_runs_is_the_library_call():
    sets = [run([F_REF], FACE, seed=3), run([F_REF], FRAME + (F_REF, "P1", "P7"), seed=4)]
    fitted = identify_runs(sets, BAND, names=["face.h5", "frame.h5"], progress=False)
    check_union(fitted.ident, TRUTH, IDS)
    mm = fitted.modal_model()
    assert list(mm.extras["run_file"][0]) == ["face.h5", "frame.h5"]
    assert mm.extras["run_pair_mac"][0].shape == (1, 6)
    assert [r["file"] for r in fitted.settings()["runs"]] == ["face.h5", "frame.h5"]
    one = identify_runs(sets[:1], BAND, progress=False)
    assert one.agreement is None and one.settings() == {} and one.combined.frf_set is sets[0]


def test_two_hammer_tests_on_two_days_through_frf_and_fit(tmp_path, capsys):
    # time records (modalid.simulate, hammer_truth's 3 modes): day 1 the accelerometer at point 6 (on the torsion's
    # node line), every point hit; day 2 the accelerometer at 4, points 3-5 hit
    from tests.support.hammer_truth import FS, POINTS, REGION, RIGID, TRUTH as HT, XY as HXY
    from modalid.cli import main
    from modalid.io.table import write_table
    from modalid.io.timecsv import write_time_csv
    from modalid.model.file import read_model
    from modalid.simulate import simulate_campaign
    pts = tmp_path / "points.csv"
    write_table(pts, {"point": list(POINTS), "x_m": HXY[:, 0], "y_m": HXY[:, 1], "region": list(REGION)})
    for n, (hit, acc) in enumerate([(POINTS, "6"), (("3", "4", "5"), "4")]):
        write_time_csv(tmp_path / f"day{n + 1}.csv", simulate_campaign(HT, RIGID, hit, [acc], 2, seed=n + 1,
                                                                        sample_rate_hz=FS, n_samples=8192,
                                                                        response_noise=0.005))
        assert main(["frf", str(tmp_path / f"day{n + 1}.csv"), "--points", str(pts), "-o",
                     str(tmp_path / f"day{n + 1}.h5")]) == 0
    out = tmp_path / "modes.h5"
    rc = main(["fit", str(tmp_path / "day1.h5"), str(tmp_path / "day2.h5"), "--band-hz", "100", "900", "-o", str(out)])
    o, err = capsys.readouterr()
    assert rc == 0, err
    assert "not in " + str(tmp_path / "day1.h5") in o           # day 1 does not see the torsion
    m = read_model(out, require=("modal",)).modal
    np.testing.assert_allclose(m.natural_frequency_hz, HT.natural_frequency_hz, rtol=3e-3)
    assert m.mass_normalised and list(m.extras["mode_scale_reliable"][0]) == [1, 1, 1]
    ref = HT.mode_shape[[list(HT.point_id).index(p) for p in m.point_id]]
    np.testing.assert_allclose(np.abs(np.sum(m.mode_shape * ref, 0) / np.sum(ref * ref, 0)), 1.0, atol=0.1)
    from modalid.identify.metrics import mac
    assert np.all(np.diag(mac(m.mode_shape, ref)) > 0.98)
    und = m.extras["mode_point_undetermined"][0].astype(bool)
    # points 1 and 2 were measured only against point 6, on the torsion's node line: undetermined, 0; point 6 itself
    # is determined (its FRFs with 3-5 show no torsion: ~0)
    assert {m.point_id[i] for i in np.flatnonzero(und[:, 1])} == {"1", "2"}
    assert abs(m.mode_shape[m.point_id.index("6"), 1]) < 0.02 * np.abs(m.mode_shape[:, 1]).max()
