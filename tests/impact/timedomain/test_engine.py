"""Time-domain impact simulation: physics invariants and limits, against
analytic results, the approximate method and an independent solve_ivp."""
from __future__ import annotations

import math

import numpy as np
import pytest

from impact.chain import predict
from impact.conditions import Conditions, Swing
from impact.massprops import rigid_body
from impact.timedomain.contact import calibrate_damping, clamped_cor
from impact.timedomain.reference import solve_one
from impact.timedomain.predict import predict_timedomain, setup
from impact.vibration import half_sine_spectrum
from modalid.data import ModalModel, Properties, RacketModel, StringBed

# these tests exercise the fallback contact law of a string bed without a dynamic law (schema v1)
pytestmark = [pytest.mark.numerics, pytest.mark.filterwarnings("ignore:.*has no dynamic law:modalid.errors.PhysicsWarning")]

M_B = 0.057


def is10_props():
    a, b = 0.175, 0.1346
    return Properties(name="IS-10", length_m=0.7, face_area_m2=math.pi * a * b, mass_kg=0.241, cg_from_butt_m=0.382,
                      inertia_cg_kg_m2=0.0112, inertia_long_axis_kg_m2=0.00151, head_center_from_butt_m=0.5089,
                      head_semi_axis_long_m=a, head_semi_axis_cross_m=b, grip_axis_from_butt_m=0.07)


def stringbed(e_bg=0.83, alpha=98.0, beta=57.7, slope=0.0, law="exponential", params=None):
    return StringBed(law=law, params=params or {"alpha_n": alpha, "beta_per_m": beta},
                     e_bg_model="linear" if slope else "constant", e_bg_intercept=e_bg, e_bg_slope_s_per_m=slope,
                     speed_min_m_per_s=5.0, speed_max_m_per_s=40.0, ball_mass_kg=M_B)


def linear_bed(K, e_bg=1.0):
    """An exponential law with beta -> 0: F = (K / beta)(exp(beta x) - 1) = K x (1 + beta x / 2 + ...)."""
    beta = 1e-7
    return stringbed(e_bg=e_bg, alpha=K / beta, beta=beta)


def one_mode(freq_hz, phi, zeta=0.0):
    """A modal model whose single mode has the same shape value phi everywhere on the face."""
    xy = np.array([[0.40, -0.1], [0.40, 0.1], [0.62, -0.1], [0.62, 0.1], [0.51, 0.0]])
    return ModalModel(natural_frequency_hz=[freq_hz], damping_ratio=[zeta], point_id=list("abcde"),
                      point_xy_m=xy, point_region=["face"] * 5, mode_shape=np.full((5, 1), phi))


def racket(sb, modal=None):
    return RacketModel(name="test", properties=is10_props(), stringbed=sb, modal=modal)


COND = Conditions(ball_speed_m_per_s=20.0, racket_speed_m_per_s=0.0)
PTS = np.array([[0.509, 0.0], [0.60, 0.04], [0.42, -0.06], [0.56, 0.09]])


def test_elastic_law_on_rigid_frame_conserves_energy():
    p = predict_timedomain(racket(stringbed(e_bg=1.0)), PTS, Conditions(ball_speed_m_per_s=25.0,
                                                                        racket_speed_m_per_s=5.0))
    assert np.all(np.abs(p["cor"] - 1.0) < 1e-6)
    assert np.all(np.abs(p["energy_balance_j"] / p["e0_j"]) < 1e-6)
    assert np.all(np.abs(p["string_bed_energy_j"]) < 1e-9)
    assert all("rigid" in f for f in p.flags)


@pytest.mark.parametrize("law,params", [("exponential", {"alpha_n": 98.0, "beta_per_m": 57.7}),
                                        ("power", {"k_n_per_m_p": 4.0e6, "exponent": 1.6})])
@pytest.mark.parametrize("e_bg,slope", [(0.83, 0.0), (0.95, -0.004), (0.55, 0.0)])
def test_damping_on_clamped_frame_gives_e_bg(law, params, e_bg, slope):
    sb = stringbed(e_bg=e_bg, slope=slope, law=law, params=params)
    U = np.array([8.0, 20.0, 30.0, 38.0])
    target = sb.e_bg(U)
    c = calibrate_damping(U, target)
    cor, tc = clamped_cor(U, c, law, params, M_B)
    assert np.all(np.abs(cor / target - 1.0) < 0.005)
    assert np.all(np.abs(cor / target - 1.0) < 1e-6)   # what it actually achieves


def test_clamped_calibration_against_solve_ivp():
    """An independent integration (solve_ivp, DOP853) of the calibrated clamped impact gives e_BG."""
    from impact.timedomain.contact import clamped_batch
    U = np.array([12.0, 27.0])
    c = calibrate_damping(U, [0.83, 0.83])
    b = clamped_batch(U, c, "exponential", {"alpha_n": 98.0, "beta_per_m": 57.7}, M_B)
    for i in range(2):
        r = solve_one(b, i)
        assert -r["ball_velocity_m_per_s"] / U[i] == pytest.approx(0.83, rel=1e-7)


def test_rigid_frame_with_damping_has_e_r_equal_e_bg():
    """The COR of Hunt-Crossley damping depends on c_h U only, so the rigid free racket has e_r = e_BG."""
    sb = stringbed(e_bg=0.80, slope=0.002)
    p = predict_timedomain(racket(sb), PTS, COND)
    np.testing.assert_allclose(p["cor"], sb.e_bg(20.0), rtol=1e-6)


def test_linear_spring_contact_time():
    K = 3.0e4
    p = predict_timedomain(racket(linear_bed(K)), PTS, COND)
    mu = M_B * p["reduced_mass_kg"] / (M_B + p["reduced_mass_kg"])
    np.testing.assert_allclose(p["contact_time_s"], np.pi * np.sqrt(mu / K), rtol=1e-6)
    np.testing.assert_allclose(p["peak_force_n"], 20.0 * np.sqrt(mu * K), rtol=1e-6)
    np.testing.assert_allclose(p["deformation_m"], 20.0 * np.sqrt(mu / K), rtol=1e-6)


def test_mode_much_faster_than_contact_keeps_e1_near_zero():
    """f_k Tc >> 1: the mode follows the force quasi-statically and gives the energy back."""
    p = predict_timedomain(racket(stringbed(e_bg=1.0), one_mode(5000.0, 1.0)), PTS[:1], COND)
    assert p["contact_time_s"][0] * 5000.0 > 20
    assert p["vibration_energy_j"][0] / p["e0_j"][0] < 1e-4
    assert p["cor"][0] > 0.9999


def test_short_contact_approaches_spectral_e1():
    """f_k Tc << 1: the modal energy is (1/2) phi^2 |S(f_k)|^2 of the pulse; weak coupling: the approximate E1."""
    ratios = []
    for K in (1e5, 1e6, 1e7):
        m = racket(linear_bed(K), one_mode(30.0, 0.2))
        p = predict_timedomain(m, PTS[:1], COND)
        spec = 0.5 * 0.2 ** 2 * half_sine_spectrum(30.0, p["peak_force_n"], p["contact_time_s"]) ** 2
        ratios.append(p["vibration_energy_j"][0] / spec[0])
        a = predict(m, PTS[:1], COND)
    assert abs(ratios[-1] - 1) < 1e-3
    assert abs(ratios[-1] - 1) < abs(ratios[0] - 1)
    assert p["vibration_energy_j"][0] == pytest.approx(a["vibration_energy_j"][0], rel=0.01)


def test_twist_of_off_axis_impact_on_rigid_frame():
    """Symmetric pulse (elastic law): psi(Tc) = y P Tc / (2 I_GX), the rigid-body result (docs/equations.rst §11)."""
    p = predict_timedomain(racket(stringbed(e_bg=1.0)), PTS, COND)
    expect = PTS[:, 1] * p["impulse_n_s"] * p["contact_time_s"] / (2 * 0.00151)
    np.testing.assert_allclose(p["twist_angle_rad"], expect, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(p["twist_rate_rad_per_s"], PTS[:, 1] * p["impulse_n_s"] / 0.00151, rtol=1e-9,
                               atol=1e-12)
    assert p["twist_angle_rad"][3] > 0.05


COMPARED = ("reduced_mass_kg", "e_bg", "stiffness_n_per_m", "contact_time_s", "mean_force_n", "peak_force_n",
            "impulse_n_s", "deformation_m", "vibration_energy_j", "string_bed_energy_j", "cor", "rebound_power",
            "ball_exit_speed_m_per_s", "twist_angle_rad", "approach_speed_m_per_s", "racket_speed_m_per_s")


@pytest.mark.parametrize("cond", [COND, Conditions(ball_speed_m_per_s=10.0),
                                  Conditions(ball_speed_m_per_s=10.0, grip="hand", racket_speed_m_per_s=15.0)])
def test_both_methods_agree_on_rigid_frame_with_linear_spring(cond):
    m = racket(linear_bed(4.0e4))
    t, a = predict_timedomain(m, PTS, cond), predict(m, PTS, cond)
    for col in COMPARED:
        np.testing.assert_allclose(t[col], a[col], rtol=2e-6, atol=1e-9, err_msg=col)
    assert t.flags == a.flags


def test_methods_on_rigid_frame_with_damped_linear_spring():
    """With damping the force pulse is no longer a half-sine; the momentum and energy quantities still agree."""
    m = racket(linear_bed(4.0e4, e_bg=0.83))
    t, a = predict_timedomain(m, PTS, COND), predict(m, PTS, COND)
    for col in ("impulse_n_s", "cor", "rebound_power", "ball_exit_speed_m_per_s", "string_bed_energy_j"):
        np.testing.assert_allclose(t[col], a[col], rtol=1e-6, err_msg=col)
    np.testing.assert_allclose(t["contact_time_s"], a["contact_time_s"], rtol=0.03)


def test_swing_exit_speed_obeys_eq5_and_frame_invariance():
    """A swinging racket (rotation about the shoulder) vs the same point speed as a translation."""
    m = racket(stringbed())
    sw = Conditions(ball_speed_m_per_s=10.0, swing=Swing(torque_n_m=56.9))
    t = predict_timedomain(m, PTS, sw)
    v, vr, e = 10.0, t["racket_speed_m_per_s"], t["rebound_power"]
    np.testing.assert_allclose(t["ball_exit_speed_m_per_s"], e * v + (1 + e) * vr, rtol=1e-10)
    for i in range(len(PTS)):
        tr = predict_timedomain(m, PTS[i:i + 1], Conditions(ball_speed_m_per_s=10.0, racket_speed_m_per_s=vr[i]))
        for col in ("cor", "rebound_power", "contact_time_s", "vibration_energy_j", "twist_angle_rad"):
            assert t[col][i] == pytest.approx(tr[col][0], rel=1e-9, abs=1e-12), col


def test_flexible_frame_against_solve_ivp():
    """The batched RK4 with events against DOP853 at tight tolerance, two modes, damping, off-axis."""
    sb = stringbed()
    modal = ModalModel(natural_frequency_hz=[150.0, 420.0], damping_ratio=[0.01, 0.02], point_id=list("abcd"),
                       point_xy_m=[[0.40, 0.0], [0.51, 0.05], [0.62, 0.0], [0.51, -0.08]],
                       point_region=["face"] * 4, mode_shape=[[1.5, -1.0], [0.2, 1.2], [-1.8, -0.6], [0.1, 1.0]])
    m = racket(sb, modal)
    batch, info = setup(m, PTS, COND)
    p = predict_timedomain(m, PTS, COND)
    for i in range(len(PTS)):
        r = solve_one(batch, i)
        assert p["contact_time_s"][i] == pytest.approx(r["contact_time_s"], rel=1e-6)
        assert p["ball_exit_speed_m_per_s"][i] == pytest.approx(-r["ball_velocity_m_per_s"], rel=1e-6)
        w2 = batch.stiffness_diag[3:]
        e1 = 0.5 * np.sum(r["vel"][3:] ** 2 + w2 * r["pos"][3:] ** 2)
        assert p["vibration_energy_j"][i] == pytest.approx(e1, rel=1e-5)
        assert p["twist_angle_rad"][i] == pytest.approx(r["pos"][2], rel=1e-6, abs=1e-12)
    assert np.all(np.abs(p["energy_balance_j"] / p["e0_j"]) < 1e-7)
    # eq. 4 holds exactly by momentum
    mr = p["reduced_mass_kg"]
    np.testing.assert_allclose(p["rebound_power"], (p["cor"] - M_B / mr) / (1 + M_B / mr), rtol=1e-9)
    assert np.all(p["vibration_energy_j"] > 0)


def test_hand_held_reduced_mass_and_outside_points():
    m = racket(stringbed())
    pts = np.vstack([PTS, [[0.1, 0.0]]])
    p = predict_timedomain(m, pts, Conditions(ball_speed_m_per_s=20.0, racket_speed_m_per_s=0.0, grip="hand"))
    body = rigid_body(m.properties, "hand", 1.0)
    np.testing.assert_allclose(p["reduced_mass_kg"][:-1], body.reduced_mass(PTS[:, 0], PTS[:, 1]))
    assert "outside_face" in p.flags[-1] and np.isnan(p["cor"][-1])
    assert p.method == "timedomain" and list(p.to_dataframe().columns)[-1] == "flags"


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_predict_dispatches_to_timedomain_and_parallel_equals_serial():
    m = racket(stringbed(), one_mode(180.0, 1.1, 0.01))
    pts = np.column_stack([np.linspace(0.36, 0.66, 40), np.linspace(-0.05, 0.05, 40)])
    cond = Conditions(ball_speed_m_per_s=20.0, racket_speed_m_per_s=0.0, method="timedomain")
    a = predict(m, pts, cond)
    b = predict_timedomain(m, pts, cond, workers=2, chunk=16)
    assert a.method == "timedomain"
    for col in COMPARED:
        np.testing.assert_array_equal(a[col], b[col])


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=12, deadline=None)
@given(f1=st.floats(60.0, 900.0), phi=st.floats(0.0, 2.5), zeta=st.floats(0.0, 0.05),
       e_bg=st.floats(0.5, 1.0), v=st.floats(5.0, 35.0), vr=st.floats(0.0, 25.0),
       x=st.floats(0.36, 0.66), y=st.floats(-0.1, 0.1), hand=st.booleans())
def test_invariants_over_random_impacts(f1, phi, zeta, e_bg, v, vr, x, y, hand):
    """Energy balance, momentum (eq. 4), eq. 5, 0 < e_r <= 1, E1 >= 0 for random modes, speeds and points."""
    m = racket(stringbed(e_bg=e_bg), one_mode(f1, phi, zeta))
    cond = Conditions(ball_speed_m_per_s=v, racket_speed_m_per_s=vr, grip="hand" if hand else "free")
    p = predict_timedomain(m, [[x, y]], cond)
    if not p.has_flag("outside_face")[0]:
        e0 = p["e0_j"][0]
        assert abs(p["energy_balance_j"][0]) < 1e-6 * e0
        assert 0 < p["cor"][0] <= 1 + 1e-9 and p["vibration_energy_j"][0] >= 0
        assert p["string_bed_energy_j"][0] >= -1e-9 * e0
        mr = p["reduced_mass_kg"][0]
        assert p["rebound_power"][0] == pytest.approx((p["cor"][0] - M_B / mr) / (1 + M_B / mr), rel=1e-9, abs=1e-12)
        e = p["rebound_power"][0]
        assert p["ball_exit_speed_m_per_s"][0] == pytest.approx(e * v + (1 + e) * vr, rel=1e-9, abs=1e-9)
        assert p["impulse_n_s"][0] == pytest.approx(p["mean_force_n"][0] * p["contact_time_s"][0], rel=1e-12)
        assert p["peak_force_n"][0] >= p["mean_force_n"][0]


@pytest.mark.parametrize("g,root", [(lambda s: 0.3 - s, 0.3), (lambda s: np.maximum(0.3 - s, 0.0), 0.3),
                                    (lambda s: np.cos(3 * s) - 0.2, np.arccos(0.2) / 3)])
def test_the_separation_root_finder_finds_the_first_zero(g, root):
    """The force's root on partial steps (impact.timedomain.integrate._illinois): a simple root, and the first
    zero of a force clipped at zero (g(hi) = 0 exactly), to the bracket's tolerance."""
    from impact.timedomain.integrate import _illinois
    lo, hi = np.zeros(3), np.ones(3)
    r = _illinois(g, lo, hi, g(lo), g(hi), tol=1e-12)
    np.testing.assert_allclose(r, root, atol=1e-9)
