"""Confidence intervals of predictions: replicas propagated jointly through the chain.

The vectorised evaluation over replicas x points is checked against the chain
evaluated replica by replica; the intervals of e hold the truth on synthetic
campaigns (modes from simulated hammer tests, string bed from simulated COR
tests); the commands add their columns, shading and verdicts and refuse a model
without replicas in one line.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

HERE = Path(__file__).resolve().parent
from tests.support.impact_models import face_points, is10, modal_from_fields  # noqa: E402

from impact.chain import predict  # noqa: E402
from impact.cli import main  # noqa: E402
from impact.conditions import Conditions, Swing  # noqa: E402
from impact.result import COLUMNS  # noqa: E402
from impact.analysis.uncertainty import INTERVAL_COLUMNS, predict_replicas, replica_inputs  # noqa: E402
from modalid.errors import InputError  # noqa: E402
from modalid.model.file import write_model  # noqa: E402
from modalid.data.replicas import ModalReplicas, StringBedReplicas, percentile_interval  # noqa: E402

R = 24


def _with_replicas(model, seed=0, modal=True, stringbed=True, law="exponential"):
    """The model with random replicas: frequencies +-1 %, shapes +-3 %, law and e_BG +-2 %."""
    rng = np.random.default_rng(seed)
    kw = {}
    if modal:
        m = model.modal
        f = m.natural_frequency_hz * (1 + 0.01 * rng.normal(size=(R, m.n_modes)))
        z = m.damping_ratio * (1 + 0.05 * rng.normal(size=(R, m.n_modes)))
        phi = np.asarray(m.mode_shape)[None] * (1 + 0.03 * rng.normal(size=(R, 1, m.n_modes))) \
            + 0.01 * rng.normal(size=(R,) + np.shape(m.mode_shape))
        kw["modal_replicas"] = ModalReplicas(f, z, phi, np.ones((R, m.n_modes), bool), np.ones((R, m.n_modes)),
                                             m.natural_frequency_hz, m.damping_ratio)
    if stringbed:
        sb = model.stringbed
        names = [f"params.{k}" for k in sb.params] + ["e_bg_intercept"]
        nominal = [sb.params[k] for k in sb.params] + [sb.e_bg_intercept]
        if sb.ball_law is not None:
            names += [f"ball_params.{k}" for k in sb.ball_params]
            nominal += list(sb.ball_params.values())
        vals = np.array(nominal)[None] * (1 + 0.02 * rng.normal(size=(R, len(names))))
        kw["stringbed_replicas"] = StringBedReplicas(tuple(names), vals, np.zeros(R, bool))
    return model.replace(**kw)


def _racket(law="exponential"):
    props = is10().properties
    modal = modal_from_fields(props, [205.0, 420.0], [lambda x, y: 2.0 * (x - 0.45) * 10,
                                                      lambda x, y: 8.0 * y + 0.3])
    base = is10(modal=modal)
    if law == "power":
        sb = dataclasses.replace(base.stringbed, law="power", params={"k_n_per_m_p": 4.0e6, "exponent": 1.6},
                                 ball_law="exponential", ball_params={"alpha_n": 139.0, "beta_per_m": 70.0})
        base = base.replace(stringbed=sb)
    return base


@pytest.mark.parametrize("law", ["exponential", "power"])
@pytest.mark.parametrize("cond", [Conditions(), Conditions(racket_speed_m_per_s=20.0, grip="hand",
                                                           ball_speed_m_per_s=25.0),
                                  Conditions(swing=Swing(torque_n_m=40.0))])
def test_vectorised_replicas_equal_the_chain_replica_by_replica(law, cond):
    model = _with_replicas(_racket(law), seed=1)
    xy = np.vstack([face_points(model.properties), [[0.1, 0.0]]])         # the last point is off the face
    fast = predict_replicas(model, xy, cond, shape_interpolation=False)     # the per-replica chain has no such term
    slow = predict_replicas(model, xy, cond, per_replica=True)
    assert fast.n_replicas == R
    for c in COLUMNS[:-1]:
        a, b = fast.columns[c], slow.columns[c]
        assert a.shape == (R, len(xy))
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-14, equal_nan=True, err_msg=c)
    assert np.all(np.isnan(fast.columns["cor"][:, -1]))
    # joint, not independent: replica r's V_B follows from replica r's e
    e, vb = fast.columns["rebound_power"], fast.columns["ball_exit_speed_m_per_s"]
    vr = fast.columns["racket_speed_m_per_s"]
    np.testing.assert_allclose(vb, e * cond.ball_speed_m_per_s + (1 + e) * vr, rtol=1e-12, equal_nan=True)


def test_replicas_of_the_nominal_model_give_the_nominal_prediction():
    base = _racket()
    m = base.modal
    reps = ModalReplicas(np.repeat(m.natural_frequency_hz[None], 5, 0), np.repeat(m.damping_ratio[None], 5, 0),
                         np.repeat(np.asarray(m.mode_shape)[None], 5, 0), np.ones((5, 2), bool), np.ones((5, 2)),
                         m.natural_frequency_hz, m.damping_ratio)
    model = base.replace(modal_replicas=reps)
    xy = face_points(model.properties)
    rp = predict_replicas(model, xy, Conditions(), shape_interpolation=False)
    nominal = predict(model, xy, Conditions())
    for c in INTERVAL_COLUMNS:
        np.testing.assert_allclose(rp.columns[c], np.broadcast_to(nominal[c], (5, len(xy))), rtol=1e-12,
                                   equal_nan=True)
    assert any("string bed is held at its nominal" in n for n in rp.notes)


def test_missed_modes_and_unequal_counts_are_noted():
    model = _with_replicas(_racket(), seed=2)
    mr = model.modal_replicas
    matched = mr.matched.copy()
    matched[3, 1] = False
    f = mr.natural_frequency_hz.copy()
    f[3, 1] = np.nan
    short = dataclasses.replace(mr, natural_frequency_hz=f[:10], damping_ratio=mr.damping_ratio[:10],
                                mode_shape=mr.mode_shape[:10], matched=matched[:10], mac=mr.mac[:10])
    inputs = replica_inputs(model.replace(modal_replicas=short))
    assert inputs.n_replicas == R
    assert inputs.frequency_hz[3, 1] == model.modal.natural_frequency_hz[1]
    np.testing.assert_array_equal(inputs.frequency_hz[13], inputs.frequency_hz[3])        # cycled
    assert any("mode 2 in 1 replica" in n for n in inputs.notes)
    assert any("shorter set is reused cyclically" in n for n in inputs.notes)


def test_intervals_of_e_hold_the_truth_on_synthetic_campaigns():
    """40 synthetic labs: hammer test (3 points x 10 hits) and 12 COR tests; e at the 3 face points.

    Truth: the chain with the true modes and string bed.  The string bed's refit
    is the constant e_BG's least squares (the mean of the tests' e_BG, what
    identify_stringbed fits) with the law held at its truth, through
    bootstrap_stringbed's pluggable fit.  Tolerance from the binomial
    distribution (see tests/modalid/identify/test_bootstrap.py).
    """
    from tests.support.bootstrap_truth import BAND, POLES, SB_TRUTH, TRUTH, XY, campaign, racket
    from modalid.identify.bootstrap import bootstrap_modes, local_fit
    from modalid.stringbed.bootstrap import bootstrap_stringbed
    from modalid.stringbed.core import synthesize_cor_tests
    from modalid.stringbed.fit import CorTests

    cond = Conditions(racket_speed_m_per_s=0.0, ball_speed_m_per_s=25.0)
    truth = predict(racket(TRUTH, SB_TRUTH), XY, cond)["rebound_power"]
    speeds = np.linspace(20.0, 30.0, 12)

    def fit(c, s):
        return dataclasses.replace(SB_TRUTH, e_bg_intercept=float(np.mean(c.e_bg)))
    n = 40
    hit = np.zeros((n, len(XY)), bool)
    widths = []
    for k in range(n):
        spec = local_fit(campaign(4000 + k, hits=10), BAND, POLES)
        mb = bootstrap_modes(spec, 40, seed=k, progress=False)
        c = synthesize_cor_tests("exponential", SB_TRUTH.params, 0.83, speeds, e_bg_noise=0.01,
                                 contact_time_noise_s=4e-5, peak_force_noise=0.0, seed=k)
        cor = CorTests("cor", np.arange(12), c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"],
                       c["contact_time_s"], c["peak_force_n"])
        sb = fit(cor, None)
        sbb = bootstrap_stringbed(sb, cor, None, fit=fit, n_replicas=40, seed=k)
        model = racket(mb.modal, sb, modal_replicas=mb.replicas, stringbed_replicas=sbb.replicas)
        lo, hi = predict_replicas(model, XY, cond).interval("rebound_power")
        hit[k] = (lo <= truth) & (truth <= hi)
        widths.append(hi - lo)
    low = stats.binom.ppf(1e-3, n, 0.90)
    assert np.all(hit.sum(axis=0) >= low), hit.mean(axis=0)
    assert np.median(widths) < 0.05


# --------------------------------------------------------------------------- commands


@pytest.fixture
def files(tmp_path):
    base = _racket()
    with_reps = write_model(tmp_path / "reps.h5", _with_replicas(base, seed=3))
    other = write_model(tmp_path / "other.h5", _with_replicas(base.replace(name="other",
                                                                             stringbed=dataclasses.replace(
                                                                                 base.stringbed,
                                                                                 e_bg_intercept=0.75)), seed=4))
    plain = write_model(tmp_path / "plain.h5", base)
    return with_reps, other, plain


def _one_error_line(err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("impact: error: "), err
    return lines[0]


def test_predict_confidence_adds_lo_hi_columns_after_flags(files, tmp_path, capsys):
    out = tmp_path / "p.csv"
    rc = main(["predict", str(files[0]), "--centerline", "9", "--confidence", "0.9", "-o", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    df = pd.read_csv(out)
    assert list(df.columns[:len(COLUMNS)]) == list(COLUMNS)
    extra = list(df.columns[len(COLUMNS):])
    assert extra[:10] == ["cor_lo", "cor_hi", "rebound_power_lo", "rebound_power_hi", "ball_exit_speed_m_per_s_lo",
                          "ball_exit_speed_m_per_s_hi", "contact_time_s_lo", "contact_time_s_hi",
                          "vibration_energy_j_lo", "vibration_energy_j_hi"]
    on = ~df["flags"].fillna("").str.contains("outside_face")
    assert np.all(df.cor_lo[on] <= df.cor_hi[on])
    live = on & (df.cor_hi > 0)                       # e_r clamped at 0 in every replica toward the tip
    assert live.sum() >= 5 and np.all(df.cor_hi[live] > df.cor_lo[live])
    assert np.all((df.contact_time_s_lo[on] < df.contact_time_s) & (df.contact_time_s < df.contact_time_s_hi[on]))
    assert "90 % intervals" in cap.out and f"from {R} bootstrap replicas" in cap.out


def test_confidence_is_refused_without_replicas(files, tmp_path, capsys):
    out = tmp_path / "p.csv"
    rc = main(["predict", str(files[2]), "--confidence", "0.95", "-o", str(out)])
    line = _one_error_line(capsys.readouterr().err)
    assert rc == 2 and "has no bootstrap replicas" in line and "option --confidence" in line and not out.exists()
    rc = main(["predict", str(files[0]), "--confidence", "95", "-o", str(out)])
    assert rc == 2 and "must lie in (0, 1)" in _one_error_line(capsys.readouterr().err)
    for cmd in (["map", str(files[2]), "--confidence", "0.95", "-o", str(tmp_path / "m.png")],
                ["report", str(files[2]), "--rebound-tests", "x.csv", "--confidence", "0.95", "-o",
                 str(tmp_path / "rep")]):
        assert main(cmd) == 2
        assert "has no bootstrap replicas" in _one_error_line(capsys.readouterr().err)
    with pytest.raises(InputError, match="has no bootstrap replicas"):
        predict_replicas(files[2], [[0.5, 0.0]])


def test_map_shades_the_uncertain_sweet_area(files, tmp_path, capsys):
    out = tmp_path / "map.png"
    rc = main(["map", str(files[0]), "--grid-step-m", "0.01", "--confidence", "0.95", "-o", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    df = pd.read_csv(out.with_suffix(".csv"))
    assert {"ball_exit_speed_m_per_s_lo", "ball_exit_speed_m_per_s_hi", "sweet_fraction_of_replicas"} <= set(df)
    f = df.sweet_fraction_of_replicas
    assert f.between(0, 1).all() and ((f > 0) & (f < 1)).any()
    line = next(ln for ln in cap.out.splitlines() if ln.startswith("sweet area 95 % interval"))
    nums = [float(x) for x in line.replace("-", " ").replace(";", " ").split() if x.replace(".", "").isdigit()]
    assert nums and out.exists()


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_map_uncertainty_brackets_the_nominal_sweet_area(files):
    from impact.analysis.maps import face_map
    from impact.racket import load_racket
    from impact.views.uncertainty import map_uncertainty
    model = load_racket(files[0])
    fm = face_map(model, "V_B", Conditions(), step_m=0.01, spots=False)
    mu = map_uncertainty(fm, model, Conditions())
    assert mu.certain_area_m2 <= mu.area_interval_m2[0] + 1e-12
    assert mu.area_interval_m2[1] <= mu.possible_area_m2 + 1e-12
    assert mu.certain_area_m2 <= fm.sweet_area_m2 <= mu.possible_area_m2
    assert mu.uncertain.any()


def test_compare_says_whether_a_difference_exceeds_its_uncertainty(files, tmp_path, capsys):
    out = tmp_path / "cmp"
    rc = main(["compare", str(files[1]), "--reference", str(files[0]), "--grid-step-m", "0.01",
               "--confidence", "0.95", "-o", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    s = pd.read_csv(out / "summary.csv")
    assert {"difference_lo", "difference_hi", "exceeds_uncertainty"} <= set(s)
    ref = s[s.racket == "IS-10"]
    assert (ref.difference_lo == 0).all() and ref.exceeds_uncertainty.isna().all()
    vb = s[(s.racket == "other") & (s.quantity == "ball_exit_speed_m_per_s") & (s.location == "centre")]
    assert (vb.exceeds_uncertainty == "yes").all() and (vb.difference_hi < 0).all()
    assert "exceeds its uncertainty" in cap.out
    assert "Differences and their uncertainty" in (out / "index.html").read_text()


@pytest.mark.filterwarnings("ignore:.*has no dynamic law:modalid.errors.PhysicsWarning")
def test_report_draws_error_bars(files, tmp_path, capsys):
    from impact.analysis.report import rebound_report
    from impact.io import read_rebound_tests
    from impact.views.uncertainty import report_uncertainty
    from modalid.io.table import write_table
    tests = tmp_path / "rebound.csv"
    write_table(tests, {"x_m": [0.45, 0.55, 0.6], "y_m": [0.0, 0.02, 0.0], "inbound_speed_m_per_s": [25.0] * 3,
                        "rebound_speed_m_per_s": [8.0, 7.0, 6.0]})
    out = tmp_path / "rep"
    rc = main(["report", str(files[0]), "--rebound-tests", str(tests), "--confidence", "0.95", "-o", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    df = pd.read_csv(out / "rebound_report.csv")
    assert (df.predicted_rebound_power_approximate_lo <= df.predicted_rebound_power_approximate).all()
    assert (df.predicted_rebound_power_approximate <= df.predicted_rebound_power_approximate_hi).all()
    assert "the measured e lies inside at" in cap.out
    rep = rebound_report(files[0], read_rebound_tests(tests))
    assert set(rep.predicted) >= {"approximate"}
    ru = report_uncertainty(rep)
    lo, hi = percentile_interval(predict_replicas(files[0], rep.tests.points,
                                                  Conditions(ball_speed_m_per_s=25.0, racket_speed_m_per_s=0.0))
                                 .columns["rebound_power"])
    np.testing.assert_allclose(ru.lo, lo)
    np.testing.assert_allclose(ru.hi, hi)


@pytest.mark.filterwarnings("ignore:.*has no dynamic law:modalid.errors.PhysicsWarning")
def test_the_time_domain_is_evaluated_replica_by_replica():
    model = _with_replicas(_racket(), seed=5)
    few = dataclasses.replace(model.modal_replicas, **{k: getattr(model.modal_replicas, k)[:3] for k in
                                                        ("natural_frequency_hz", "damping_ratio", "mode_shape",
                                                         "matched", "mac")})
    sb = model.stringbed_replicas
    model = model.replace(modal_replicas=few, stringbed_replicas=dataclasses.replace(sb, values=sb.values[:3],
                                                                                    failed=sb.failed[:3]))
    cond = Conditions(method="timedomain", racket_speed_m_per_s=0.0, ball_speed_m_per_s=25.0)
    xy = [[0.52, 0.0]]
    rp = predict_replicas(model, xy, cond)
    assert rp.method == "timedomain" and rp.n_replicas == 3
    from impact.analysis.uncertainty import replica_inputs, replica_model
    inputs = replica_inputs(model)
    one = predict(replica_model(model, inputs, 1), xy, cond)
    np.testing.assert_allclose(rp.columns["rebound_power"][1], one["rebound_power"], rtol=1e-12)
    assert np.ptp(rp.columns["rebound_power"][:, 0]) > 0
