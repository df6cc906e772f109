"""Corrupted, dead, absurd and duplicated records are rejected with their reason; predictions that create energy
or are not finite are never written; work too large is refused with the figure before it starts."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.support.paths import DATA, golden_variant
from tests.support.hammer_truth import FS, POINTS, PULSE_S, REGION, RIGID, TABLE, TRUTH, XY
from impact.cli import main as impact_main
from modalid.cli import main as modalid_main
from modalid.errors import InputError
from modalid.frf.estimate import frf_set_from_hits
from modalid.frf.hits import check_hits
from modalid.simulate import simulate_campaign

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

GOLDEN = DATA / "golden" / "racket_v1.h5"


@pytest.fixture(scope="module")
def hits():
    return simulate_campaign(TRUTH, RIGID, POINTS, ["6"], 3, {}, seed=11, sample_rate_hz=FS, n_samples=8192,
                             pulse_width_s=PULSE_S, force_noise_n=0.02, response_noise=0.02)


def _with(h, **kw):
    return dataclasses.replace(h, **kw)


def _force(h, edit):
    f = h.force_n.copy()
    edit(f)
    return _with(h, force_n=f)


def _resp(h, edit):
    r = h.response.copy()
    edit(r)
    return _with(h, response=r)


def _bitflip(value: float, bit: int) -> float:
    a = np.array([value], dtype=np.float64)
    a.view(np.uint64)[0] ^= np.uint64(1) << np.uint64(bit)
    return float(a[0])


CORRUPTIONS = {
    "force sample 1e30": (lambda h: _force(h, lambda f: f.__setitem__(500, 1e30)), "absurd amplitude: force"),
    "response sample 1e30": (lambda h: _resp(h, lambda r: r.__setitem__((900, 0), 1e30)),
                             "absurd amplitude: response at point 6"),
    "bit flip to 1e77": (lambda h: _resp(h, lambda r: r.__setitem__((1200, 0), _bitflip(r[1200, 0], 61)
                                                                 if abs(_bitflip(r[1200, 0], 61)) > 1e6 else 1e77)),
                         "absurd amplitude"),
    "low exponent bit flip": (lambda h: _resp(h, lambda r: r.__setitem__((3000, 0), r[3000, 0] * 2.0 ** 16)),
                              "corrupted sample: response at point 6, sample 3000"),
    "force spike": (lambda h: _force(h, lambda f: f.__setitem__(4000, 50 * f.max())), "corrupted sample: force"),
    "forces x1e200": (lambda h: _with(h, force_n=h.force_n * 1e200), "absurd amplitude: force"),
    "forces in mN read as N": (lambda h: _with(h, force_n=h.force_n * 1e3), "absurd amplitude: force"),
    "dead accelerometer (zeros)": (lambda h: _with(h, response=np.zeros_like(h.response)),
                                   "dead channel: response at point 6 is constant (0 m/s^2)"),
    "dead accelerometer (offset)": (lambda h: _with(h, response=np.full_like(h.response, 0.37)),
                                    "dead channel: response at point 6 is constant"),
    "disconnected accelerometer (noise only)": (
        lambda h: _with(h, response=np.random.default_rng(0).normal(0.0, 0.02, h.response.shape)),
        "dead channel: response at point 6 stays at its pretrigger noise"),
    "dead hammer (constant)": (lambda h: _with(h, force_n=np.full_like(h.force_n, 0.2)),
                               "dead channel: the force is constant"),
}


@pytest.mark.parametrize("what", list(CORRUPTIONS))
def test_a_corrupted_record_is_rejected_with_its_reason_and_the_rest_kept(hits, what):
    make, reason = CORRUPTIONS[what]
    bad = list(hits)
    bad[4] = make(hits[4])
    log = check_hits(bad, progress=False)
    assert not log.accepted[4] and log.reason[4].startswith(reason), log.reason[4]
    assert all(log.accepted[i] for i in range(len(bad)) if i != 4), [r for r in log.reason if r]


def test_the_frf_of_a_test_with_a_corrupted_sample_equals_the_clean_one_without_that_hit(hits):
    clean = frf_set_from_hits([h for i, h in enumerate(hits) if i != 4], TABLE, progress=False).frf_set
    bad = list(hits)
    bad[4] = _force(hits[4], lambda f: f.__setitem__(500, 1e30))
    s = frf_set_from_hits(bad, TABLE, progress=False).frf_set
    assert np.all(np.isfinite(s.frf)) and np.max(np.abs(s.frf)) < 1e3
    assert np.allclose(s.frf, clean.frf, rtol=1e-12, atol=0)
    assert "absurd amplitude" in s.hits.reason[4]


@pytest.mark.parametrize("copy", ["exact", "single precision"])
def test_a_duplicated_record_is_not_averaged_again(hits, copy):
    dup = hits[5]
    if copy == "single precision":      # exported once more as float32
        dup = _with(dup, force_n=dup.force_n.astype(np.float32).astype(float),
                    response=dup.response.astype(np.float32).astype(float))
    bad = list(hits) + [_with(dup, hit=4, source="records 19")]
    log = check_hits(bad, progress=False)
    assert not log.accepted[-1] and log.reason[-1].startswith(
        f"duplicate record: the same samples as point {hits[5].input_point_id} hit {hits[5].hit}")
    assert sum(log.accepted) == len(hits)
    ref = frf_set_from_hits(hits, TABLE, progress=False).frf_set
    s = frf_set_from_hits(bad, TABLE, progress=False).frf_set
    assert np.array_equal(s.n_averaged, ref.n_averaged)


def test_a_corrupted_hit_does_not_set_the_weak_hit_reference(hits):
    bad = list(hits)
    p = hits[0].input_point_id
    same = [i for i, h in enumerate(hits) if h.input_point_id == p]
    for i in same[:2]:          # two of the three hits at the point blown up: the median must not follow them
        bad[i] = _with(hits[i], force_n=hits[i].force_n * 1e200)
    log = check_hits(bad, progress=False)
    assert log.accepted[same[2]], log.reason[same[2]]


def test_no_accepted_hit_names_the_file_and_gives_the_reasons(tmp_path, hits, capsys):
    from modalid.io.table import write_table
    from modalid.io.uff import write_uff_time_records
    dead = [_with(h, response=np.zeros_like(h.response)) for h in hits]
    uff = write_uff_time_records(tmp_path / "dead.uff", dead, binary=True)
    pts = tmp_path / "points.csv"
    write_table(pts, {"point": list(POINTS), "x_m": XY[:, 0], "y_m": XY[:, 1], "region": list(REGION)})
    rc = modalid_main(["frf", str(uff), "--points", str(pts), "-o", str(tmp_path / "f.h5")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert err.startswith(f"modalid: error: {uff}: no hit was accepted: 18 hit(s) rejected, 18 dead channel; the "
                          f"first: point 1 hit 1: dead channel: response at point 6 is constant")
    assert not (tmp_path / "f.h5").exists()


# --------------------------------------------------------------------------- invariants before writing


_model = golden_variant


def test_mode_shapes_too_large_for_the_racket_are_refused_before_any_prediction(tmp_path, capsys):
    # x20: an effective modal mass of 1.5 g at the most-moving point, below M/50 = 4.8 g
    p = _model(tmp_path, "big_shapes.h5", lambda f: f["modal"]["mode_shape"].__setitem__(
        slice(None), f["modal"]["mode_shape"][()] * 20.0))
    for argv in (["predict", str(p), "-o", str(tmp_path / "p.csv")],
                 ["map", str(p), "--grid-step-m", "0.01", "-o", str(tmp_path / "m.png")]):
        rc = impact_main(argv)
        err = capsys.readouterr().err.strip()
        assert rc == 2 and len(err.splitlines()) == 1, err
        assert f"{p}: group /modal, dataset 'mode_shape': mode " in err
        assert "below the M/50 = 4.82 g any point of the 241 g racket has" in err and "corrupted /modal" in err
    assert sorted(x.name for x in tmp_path.iterdir()) == ["big_shapes.h5"]


def test_the_approximate_method_never_creates_energy_where_it_runs_out_of_range(tmp_path):
    """Shapes x6 (16 g at the most-moving point, a possible racket) make the spectral E1 exceed E0 near the
    tip (x = 0.6 m, past the last face point; beyond it the measured tip point at 0.66 m holds the shapes
    down): e_r is clamped to 0 and the reported E1 is E0 - E2, the clamped outcome's energy balance."""
    import impact
    from modalid.model.file import read_model
    m = read_model(_model(tmp_path, "big.h5", lambda f: f["modal"]["mode_shape"].__setitem__(
        slice(None), f["modal"]["mode_shape"][()] * 6.0)))
    pred = impact.predict(m, [[0.6, 0.0]])
    e0 = pred["e0_j"][0]
    assert pred.intermediate["vibration_energy_spectral_j"][0] > e0 and "cor_clamped" in pred.flags[0]
    assert pred["cor"][0] == 0.0
    assert abs(pred["vibration_energy_j"][0] + pred["string_bed_energy_j"][0] - e0) <= 1e-12 * e0


def test_a_string_bed_law_that_is_not_physical_is_refused_by_both_methods(tmp_path, capsys):
    p = _model(tmp_path, "beta.h5", lambda f: f["stringbed"].attrs.__setitem__("beta_per_m", 1e6))
    rc = impact_main(["predict", str(p), "--at", "0.5,0", "-o", str(tmp_path / "a.csv")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and "beta_per_m = 1e+06" in err and str(p) in err, err
    rc = impact_main(["predict", str(p), "--at", "0.5,0", "--method", "timedomain", "-o", str(tmp_path / "t.csv")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert "gives no finite contact time" in err and "Traceback" not in err
    assert not (tmp_path / "a.csv").exists() and not (tmp_path / "t.csv").exists()


def test_speeds_beyond_the_method_are_written_flagged_and_never_create_energy(tmp_path, capsys):
    import pandas as pd
    # the spectral E1 / E0 is at most 0.87 at the seed's speeds, 1.19 at 74 + 74 m/s
    p = _model(tmp_path, "flexible.h5", lambda f: f["modal"]["mode_shape"].__setitem__(
        slice(None), f["modal"]["mode_shape"][()] * 1.1))
    assert impact_main(["predict", str(p), "-o", str(tmp_path / "ok.csv")]) == 0       # fine at the seed's speeds
    rc = impact_main(["predict", str(p), "--ball-speed-m-per-s", "74", "--racket-speed-m-per-s", "74",
                      "-o", str(tmp_path / "p.csv")])
    err = capsys.readouterr().err
    assert rc == 0 and "cor_clamped at" in err and "speed_outside_tested_range at 41 of 41" in err, err
    df = pd.read_csv(tmp_path / "p.csv")
    mu = df["reduced_mass_kg"] * 0.058 / (df["reduced_mass_kg"] + 0.058)          # the golden model's ball
    e0 = 0.5 * mu * df["approach_speed_m_per_s"] ** 2
    assert np.all(df["vibration_energy_j"] + df["string_bed_energy_j"] <= e0 * (1 + 1e-8))
    assert np.all(df.loc[df["flags"].str.contains("cor_clamped"), "cor"] == 0.0)


def test_every_written_prediction_is_finite_except_documented_nan(tmp_path, capsys):
    import pandas as pd
    out = tmp_path / "g.csv"
    assert impact_main(["predict", str(GOLDEN), "--grid-step-m", "0.01", "-o", str(out)]) == 0
    df = pd.read_csv(out)
    num = df.drop(columns=["flags"])
    outside = df["flags"].apply(lambda v: isinstance(v, str) and "outside_face" in v).to_numpy()
    assert np.isfinite(num[~outside].to_numpy()).all()
    assert np.all(df.loc[~outside, "vibration_energy_j"] <= 0.5 * df.loc[~outside, "reduced_mass_kg"] * 0.058 /
                  (df.loc[~outside, "reduced_mass_kg"] + 0.058) * df.loc[~outside, "approach_speed_m_per_s"] ** 2)


# --------------------------------------------------------------------------- work bounded before it starts


@pytest.mark.parametrize("argv, words", [
    (["predict", "{m}", "--grid-step-m", "5e-5"], "a step of 5e-05 m gives 29,"),
    (["map", "{m}", "--grid-step-m", "5e-5"], "5e-05 m gives more than"),
    (["predict", "{m}", "--grid-step-m", "0.2"], "no grid step"),
    (["predict", "{m}", "--centerline", "1000000000"], "1,000,000,000 points are more than the 2,000,000"),
])
def test_too_much_work_is_refused_with_the_figure(tmp_path, capsys, argv, words):
    out = tmp_path / ("m.png" if argv[0] == "map" else "p.csv")
    rc = impact_main([a.format(m=GOLDEN) for a in argv] + ["-o", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and words in err and len(err.splitlines()) == 1 and not out.exists(), err


def test_a_fast_mode_bounds_the_time_domain_before_it_integrates(tmp_path, capsys):
    p = _model(tmp_path, "fast.h5", lambda f: f["modal"]["natural_frequency_hz"].__setitem__(1, 45000.0))
    rc = impact_main(["predict", str(p), "--grid-step-m", "0.001", "--method", "timedomain",
                      "-o", str(tmp_path / "t.csv")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert "the time-domain integration would take about" in err and "the fastest mode, 4.5e+04 Hz" in err
    assert not (tmp_path / "t.csv").exists()


def test_the_integration_budget_names_its_figure():
    from impact.invariants import MAX_STEP_IMPACTS, check_integration_work
    from modalid.data import StringBed
    sb = StringBed(law="exponential", params={"alpha_n": 98.0, "beta_per_m": 57.7}, e_bg_model="constant",
                   e_bg_intercept=0.83, e_bg_slope_s_per_m=0.0, speed_min_m_per_s=20.0, speed_max_m_per_s=30.0)
    n = 1000
    check_integration_work(n, np.full(n, 4e-3), np.full(n, 4e-3 / 120), 400.0, sb)        # 1.4e5 steps: fine
    h = 4e-3 * n * 1.2 / (2 * MAX_STEP_IMPACTS)
    with pytest.raises(InputError, match=r"about 2e\+08 RK4 steps \(1000 impact\(s\) x 2e\+05 steps"):
        check_integration_work(n, np.full(n, 4e-3), np.full(n, h), 1e6, sb)


def test_compare_names_the_file_of_the_racket_that_breaks_a_law(tmp_path, capsys):
    def edit(f):
        f["modal"]["mode_shape"][...] = f["modal"]["mode_shape"][()] * 20.0
        f.attrs["name"] = "flexible"
    p = _model(tmp_path, "flexible.h5", edit)
    rc = impact_main(["compare", str(GOLDEN), str(p), "--grid-step-m", "0.01", "-o", str(tmp_path / "cmp")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert err.startswith(f"impact: error: {p}: group /modal, dataset 'mode_shape': mode ") and "M/50" in err
    assert not (tmp_path / "cmp").exists()


def test_a_bit_flip_in_an_frf_file_is_refused_by_fit(tmp_path, hits, capsys):
    from modalid.io.frf_set import write_frf_set
    s = frf_set_from_hits(hits, TABLE, progress=False).frf_set
    frf = np.array(s.frf)
    k = 400
    frf[k, 0, 1] = _bitflip(float(frf[k, 0, 1].real), 61) if abs(_bitflip(float(frf[k, 0, 1].real), 61)) > 1e10 \
        else 1.9e77
    bad = write_frf_set(tmp_path / "flipped.h5", dataclasses.replace(s, frf=frf))
    rc = modalid_main(["fit", str(bad), "--band-hz", "50", "900", "-o", str(tmp_path / "m.h5")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert f"{bad}: output {s.output_point_id[0]} / input {s.input_point_id[1]}: corrupted FRF: |H| = " in err
    assert f"at {s.frequency_hz[k]:.6g} Hz" in err and not (tmp_path / "m.h5").exists()
