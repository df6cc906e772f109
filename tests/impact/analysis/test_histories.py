"""Impact histories (--history): physics of the recorded signals, the files, the predict option."""
from __future__ import annotations


import numpy as np
import pandas as pd
import pytest

from tests.impact.timedomain.test_engine import COND, M_B, linear_bed, one_mode, racket, stringbed  # noqa: E402

from impact.chain import predict  # noqa: E402
from impact.cli import main  # noqa: E402
from impact.analysis.histories import HISTORY_COLUMNS, impact_histories  # noqa: E402
from impact.timedomain.predict import predict_timedomain  # noqa: E402
from modalid.model.file import write_model  # noqa: E402

# these tests exercise the fallback contact law of a string bed without a dynamic law (schema v1)
pytestmark = pytest.mark.filterwarnings("ignore:.*has no dynamic law:modalid.errors.PhysicsWarning")


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_history_integrates_to_the_prediction():
    m = racket(stringbed(), one_mode(160.0, 1.3, 0.01))
    pts = np.array([[0.45, 0.02], [0.60, -0.03]])
    hs = impact_histories(m, pts, COND)
    p = predict_timedomain(m, pts, COND)
    a = predict(m, pts, COND)
    for i, h in enumerate(hs):
        c = h["in_contact"].astype(bool)
        t, F = h["time_s"][c], h["force_n"][c]
        # the impulse is the area under the force (trapezoid on the RK4 steps plus the event sample)
        assert np.trapezoid(F, t) == pytest.approx(p["impulse_n_s"][i], rel=1e-3)
        assert t[-1] == pytest.approx(p["contact_time_s"][i], rel=1e-12)
        # the samples are the steps; the prediction refines the peak with a parabola: (pi/120)^2/8 apart at most
        assert F.max() == pytest.approx(p["peak_force_n"][i], rel=1e-3) and F.max() <= p["peak_force_n"][i]
        # ball: starts at +v, leaves at -V_B
        assert h["ball_velocity_m_per_s"][0] == 20.0
        assert h["ball_velocity_m_per_s"][-1] == pytest.approx(-p["ball_exit_speed_m_per_s"][i], rel=1e-12)
        # after separation: a damped free vibration of the mode about the rigid velocity
        after = ~c
        vib = h["vibration_velocity_m_per_s"][after]
        assert np.all(h["force_n"][after] == 0) and np.ptp(vib) > 0
        rigid = h["frame_velocity_m_per_s"][after] - vib
        assert np.ptp(rigid) < 1e-12
        # the overlaid half-sine has the approximate method's peak force and contact time
        assert np.max(h["approximate_force_n"]) == pytest.approx(a["peak_force_n"][i], rel=1e-3)
        assert h["approximate_contact_time_s"] == pytest.approx(a["contact_time_s"][i], rel=1e-12)


def test_mode_amplitudes_after_impact():
    """The integrated modal amplitude carries E1; an impulsive (slow) mode matches the spectral amplitude."""
    m = racket(stringbed(), one_mode(160.0, 1.3, 0.0))
    h = impact_histories(m, [[0.5, 0.0]], COND)[0]
    p = predict_timedomain(m, [[0.5, 0.0]], COND)
    a = h["modes"]["timedomain_m_per_s"][0, 0] / 1.3          # modal velocity amplitude (phi = 1.3 everywhere)
    assert 0.5 * a * a == pytest.approx(p["vibration_energy_j"][0], rel=1e-9)
    slow = racket(linear_bed(1e6), one_mode(20.0, 0.2, 0.0))
    hs = impact_histories(slow, [[0.5, 0.0]], COND)[0]["modes"]
    np.testing.assert_allclose(hs["timedomain_m_per_s"], hs["approximate_m_per_s"], rtol=2e-3)


def test_rigid_frame_history_has_no_vibration():
    hs = impact_histories(racket(linear_bed(3e4, e_bg=1.0)), [[0.509, 0.0]], COND)
    h = hs[0]
    assert np.all(h["vibration_velocity_m_per_s"] == 0)
    c = h["in_contact"].astype(bool)
    # linear elastic spring: the force is the half-sine of the approximate method
    np.testing.assert_allclose(h["force_n"][c], h["approximate_force_n"][c], rtol=1e-5, atol=1e-3)
    mu = M_B * 0.178908 / (M_B + 0.178908)
    assert h["frame_velocity_m_per_s"][-1] == pytest.approx(2 * mu * 20.0 / 0.178908, rel=1e-4)


def test_predict_history_option(tmp_path, capsys):
    path = write_model(tmp_path / "r.h5", racket(stringbed(), one_mode(160.0, 1.3, 0.01)))
    hist = tmp_path / "hist"
    rc = main(["predict", str(path), "--at", "0.5,0", "0.45,0.03", "--ball-speed-m-per-s", "20",
               "--racket-speed-m-per-s", "0", "--method", "timedomain", "--history", str(hist),
               "-o", str(tmp_path / "p.csv")])
    assert rc == 0
    assert sorted(p.name for p in hist.iterdir()) == ["history_1.csv", "history_1.png", "history_1_modes.csv",
                                                      "history_2.csv", "history_2.png", "history_2_modes.csv"]
    modes = pd.read_csv(hist / "history_1_modes.csv")
    assert len(modes) == 5 and set(modes["mode"]) == {1}
    df = pd.read_csv(hist / "history_2.csv")
    assert list(df.columns) == list(HISTORY_COLUMNS)
    assert df["in_contact"].iloc[0] == 1 and df["in_contact"].iloc[-1] == 0


def test_predict_history_needs_at(tmp_path, capsys):
    path = write_model(tmp_path / "r.h5", racket(stringbed()))
    rc = main(["predict", str(path), "--centerline", "5", "--history", str(tmp_path / "h"),
               "-o", str(tmp_path / "p.csv")])
    assert rc == 2 and "--history needs" in capsys.readouterr().err
    assert not (tmp_path / "p.csv").exists() and not (tmp_path / "h").exists()
