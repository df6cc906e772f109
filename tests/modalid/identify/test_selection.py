"""Automatic identification on the cases that make a racket a racket, against known truth.

Tolerances (racket sets of :mod:`racket_sets`: 1 % complex noise of each FRF's RMS, 0.5 Hz lines,
band 60-1150 Hz, default settings): frequency within 0.3 %, damping within 25 %, MAC > 0.98, mass
normalisation within 10 %, no mode invented.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from modalid.errors import FitError, PhysicsWarning
from modalid.data import FrfSet
from modalid.identify.evidence import mode_evidence
from modalid.identify.pipeline import identify
from modalid.settings import FitSettings
from modalid.identify.residues import lsfd
from modalid.identify.rules import AutoRule
from modalid.synth import poles_from_modal
from tests.support.racket_sets import EOS, RACKET, check_modes, racket_set

BAND = (60.0, 1150.0)


def quiet_identify(s, band=BAND, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return identify(s, FitSettings(band_hz=band, **kw), progress=False)


@pytest.mark.parametrize("accelerometers", [((0.60, 0.115),), ((0.60, 0.115), (0.30, 0.0))],
                         ids=["one reference off the axis", "two references"])
def test_torsion_3_percent_below_bending_and_absent_on_the_axis(accelerometers):
    # 1st torsion 412 Hz, 2nd bending 424 Hz; the torsion is zero at the 6 frame points of the long axis
    s, truth = racket_set(RACKET, accelerometers=accelerometers)
    on_axis = np.abs(s.point_xy_m[:, 1]) < 1e-12
    assert on_axis.sum() >= 6 and np.allclose(truth["shape"][on_axis, 1], 0.0)
    ident = quiet_identify(s)
    check_modes(ident, truth)
    assert ident.mode_flags() == [""] * 6


def test_eos_like_60_frfs_torsion_next_to_bending():
    # 48 face + 11 frame points + the accelerometer: 60 FRFs; 391 Hz torsion 3.3 % above 378.5 Hz bending
    s, truth = racket_set(EOS, n_face=48, n_frame=11)
    assert s.frf.shape[1:] == (1, 60)
    check_modes(quiet_identify(s), truth)


def test_mode_seen_in_a_fifth_of_the_frfs():
    # a local mode of the head's side (560 Hz): non-zero at 5 of the 25 points (the reference among them)
    modes = RACKET[:3] + [("L", 560.0, 0.010)] + RACKET[3:]
    s, truth = racket_set(modes)
    seen = np.abs(truth["shape"][:, 3]) > 0
    assert seen.sum() == 5
    ident = quiet_identify(s)
    check_modes(ident, truth)


def test_a_weak_mode_next_to_a_strong_one_is_kept():
    # the 2nd bending mode 0.3 times as strong, 3 % above the torsion: found within the tolerances
    def weaken(phi, xy):
        phi = phi.copy()
        phi[:, 2] *= 0.3
        return phi
    s, truth = racket_set(RACKET, shape_override=weaken)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)      # its scaling may be flagged uncertain
        ident = identify(s, FitSettings(band_hz=BAND), progress=False)
    check_modes(ident, truth, scale_tol=None)


def test_a_pole_fitting_only_noise_is_rejected_by_the_evidence():
    # the true poles plus one at 600 Hz, where no mode is: its own term fits a little noise, removing it costs
    # the fit nothing; the true modes pass every test
    s, truth = racket_set(RACKET, noise=0.02)
    lam = poles_from_modal(np.r_[truth["frequency_hz"], 600.0], np.r_[truth["damping_ratio"], 0.01])
    band = (s.frequency_hz >= 40) & (s.frequency_hz <= 1200)
    fit = lsfd(s.frequency_hz[band], s.frf[band], lam, "accelerance")
    ev = mode_evidence(fit, s.frf[band], s.coherence[band], AutoRule())
    assert list(ev.keep) == [True] * 6 + [False]
    assert ev.fit_gain[6] < 3 and np.all(ev.fit_gain[:6] > 100)
    assert "fit gain" in ev.reason[6]


def test_noise_only_frfs_give_no_mode():
    rng = np.random.default_rng(2)
    f = np.arange(1, 2001) * 0.5
    H = rng.standard_normal((f.size, 1, 12)) + 1j * rng.standard_normal((f.size, 1, 12))
    ids = [f"P{i}" for i in range(12)]
    s = FrfSet(f, H, np.ones(H.shape), ids[:1], ids, ids, np.c_[np.linspace(0, 0.6, 12), np.zeros(12)],
               ["face"] * 12, frf_kind="accelerance", estimator="imported")
    with pytest.raises(FitError):
        identify(s, FitSettings(band_hz=(50.0, 950.0)), progress=False)


def test_mode_just_above_the_band_is_fitted_not_reported():
    # a strong mode at 1080 Hz, 1.9 % above the band's end: no spurious mode near the edge
    s, truth = racket_set(RACKET)
    ident = quiet_identify(s, band=(60.0, 1060.0))
    check_modes(ident, truth, subset=range(5))
    assert ident.mode_flags() == [""] * 5
    oob = np.abs(ident.out_of_band_poles) / (2 * np.pi)
    assert np.any(np.abs(oob - 1080.0) < 1.0)
    assert ident.modal_model().extras["out_of_band_pole_rad_per_s"][0].size == oob.size


def test_mode_cut_by_the_band_edge_is_reported_with_a_flag():
    # the band ends 5 Hz above the 1080 Hz mode (its half-power half-band is 14 Hz)
    s, truth = racket_set(RACKET)
    ident = quiet_identify(s, band=(60.0, 1085.0))
    check_modes(ident, truth)
    assert ident.mode_flags() == [""] * 5 + ["E"]
    assert "(flag E: peak cut by a band edge" in ident.format_table()


def test_driving_point_near_a_node_is_flagged_and_another_driving_point_scales():
    # the accelerometer at x = 0.53 m sits on a node of the 1st bending mode (0.224 L from the tip)
    node = ((0.53, 0.115),)
    s, truth = racket_set(RACKET, accelerometers=node)
    with pytest.warns(PhysicsWarning, match="no driving point scales them reliably"):
        ident = identify(s, FitSettings(band_hz=BAND), progress=False)
    assert ident.mode_flags()[0] == "S" and ident.mode_flags()[1:] == [""] * 5
    assert ident.modal_model().extras["mode_scale_reliable"][0].tolist() == [0, 1, 1, 1, 1, 1]
    # with a second reference away from the node, mode 1 is scaled from it, within 10 %
    s2, truth2 = racket_set(RACKET, accelerometers=node + ((0.30, 0.0),))
    ident2 = quiet_identify(s2)
    check_modes(ident2, truth2)
    assert ident2.real_modes.scale_points[0] == s2.output_point_id[1]
    # the torsion is zero on the axis, where the second reference is: scaled from the first alone
    assert ident2.real_modes.scale_points[1] == s2.output_point_id[0]


def test_every_driving_point_residue_negative_names_the_cause_and_the_fix(tmp_path, capsys):
    from modalid.cli import main
    from modalid.io.frf_set import write_frf_set
    from modalid.model.file import read_model
    s, truth = racket_set(RACKET, sign=-1.0)
    with pytest.warns(PhysicsWarning, match="opposite directions"):
        ident = identify(s, FitSettings(band_hz=BAND), progress=False)
    assert not ident.real_modes.mass_normalised and not ident.real_modes.mode_scaled.any()
    assert "--flip-response-sign" in ident.format_table()
    path = write_frf_set(tmp_path / "frf.h5", s)
    out = tmp_path / "modes.h5"
    assert main(["fit", str(path), "--band-hz", *map(str, BAND), "--flip-response-sign", "-o", str(out)]) == 0
    assert "mass-normalised [1/sqrt(kg)]" in capsys.readouterr().out
    m = read_model(out, require=("modal",))
    assert m.provenance.settings["flip_response_sign"] is True
    s_flipped = FrfSet(s.frequency_hz, -s.frf, s.coherence, s.output_point_id, s.input_point_id, s.point_id,
                       s.point_xy_m, s.point_region, frf_kind=s.frf_kind)
    mm = check_modes(quiet_identify(s_flipped), truth)
    np.testing.assert_allclose(m.modal.mode_shape, mm.mode_shape, rtol=1e-9, atol=1e-9)


def _uff_frfs(tmp_path, s, directions):
    """s as a UFF of FRFs (58, type 4) with the given (response, reference) direction of every record."""
    pyuff = pytest.importorskip("pyuff")
    path = tmp_path / "frf.uff"
    sets = []
    k = 0
    for o, out in enumerate(s.output_point_id):
        for i, inp in enumerate(s.input_point_id):
            rsp_dir, ref_dir = directions(k)
            sign = np.sign(rsp_dir) * np.sign(ref_dir)
            sets.append(pyuff.prepare_58(func_type=4, rsp_node=int(out[1:]), rsp_dir=rsp_dir, ref_node=int(inp[1:]),
                                         ref_dir=ref_dir, data=sign * s.frf[:, o, i], x=s.frequency_hz,
                                         abscissa_spacing=1, abscissa_min=float(s.frequency_hz[0]),
                                         abscissa_inc=float(s.frequency_hz[1] - s.frequency_hz[0]),
                                         ordinate_spec_data_type=12, orddenom_spec_data_type=13,
                                         ordinate_axis_units_lab="m/s^2", orddenom_axis_units_lab="N",
                                         id1=f"H {out}/{inp}"))
            k += 1
    pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")
    pts = tmp_path / "points.csv"
    pts.write_text("point,x_m,y_m,region\n" + "".join(f"{p[1:]},{x},{y},{r}\n" for p, (x, y), r in
                                                      zip(s.point_id, s.point_xy_m, s.point_region)))
    return path, pts


def test_x_labelled_frfs_are_fitted_and_the_direction_is_kept(tmp_path, capsys):
    from modalid.cli import main
    from modalid.model.file import read_model
    s, truth = racket_set(RACKET, df=1.0, fmax=1200.0)
    # accelerometer along +x, hammer along -x on every second point (sign folded into the data)
    path, pts = _uff_frfs(tmp_path, s, lambda k: (1, -1 if k % 2 else 1))
    out = tmp_path / "modes.h5"
    rc = main(["fit", str(path), "--points", str(pts), "--band-hz", *map(str, BAND), "-o", str(out)])
    o, err = capsys.readouterr()
    assert rc == 0, err
    assert "measured along x: a racket model takes it as its z" in o
    m = read_model(out, require=("modal",))
    assert m.modal.measured_direction == "x" and m.provenance.settings["measured_direction"] == "x"
    np.testing.assert_allclose(m.modal.natural_frequency_hz, truth["frequency_hz"], rtol=3e-3)
    assert m.modal.mass_normalised


def test_mixed_directions_are_refused_in_one_line(tmp_path, capsys):
    from modalid.cli import main
    s, _ = racket_set(RACKET[:2], df=2.0, fmax=600.0)
    path, pts = _uff_frfs(tmp_path, s, lambda k: (1, 3 if k == 4 else 1))
    out = tmp_path / "modes.h5"
    rc = main(["fit", str(path), "--points", str(pts), "--band-hz", "60", "500", "-o", str(out)])
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert rc == 2 and len(lines) == 1 and not out.exists()
    assert "reference direction 3 (+z) is not along x" in lines[0] and "mixed directions" in lines[0]


def test_hits_along_two_axes_are_not_one_frf_set():
    from modalid.errors import InputError
    from modalid.frf.estimate import frf_set_from_hits
    from modalid.io.points import PointTable
    from modalid.io.records import Hit
    t = np.arange(1024) / 8192.0
    force = np.exp(-((t - 0.002) / 0.0004) ** 2)
    resp = np.sin(2 * np.pi * 300 * t) * np.exp(-20 * t) * (t > 0.002)
    hits = [Hit("1", 1, 8192.0, force, resp, ["9"], measured_direction="x"),
            Hit("2", 1, 8192.0, force, 0.5 * resp, ["9"], measured_direction="x")]
    from modalid.data import HitLog
    points = PointTable(("1", "2", "9"), np.array([[0.1, 0.0], [0.2, 0.0], [0.3, 0.0]]), ("face",) * 3)
    log = HitLog(("1", "2"), [1, 1], [True, True], ("", ""))             # the checks are not the point here
    s = frf_set_from_hits(hits, points, log=log, progress=False).frf_set
    assert s.measured_direction == "x"
    hits[1] = Hit("2", 1, 8192.0, force, 0.5 * resp, ["9"], measured_direction="z")
    with pytest.raises(InputError, match="mixed directions"):
        frf_set_from_hits(hits, points, log=log, progress=False)
