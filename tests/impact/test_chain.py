"""The prediction chain (impact.predict): every number of docs/worked_example.rst, flags, limits,
refusals, and hypothesis property tests of the invariants over random rackets and speeds."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tests.support.impact_models import default_stringbed, is10, is10_properties, modal_from_fields  # noqa: E402

import impact  # noqa: E402
from impact import Conditions, Prediction, Swing, predict  # noqa: E402
from impact.result import COLUMNS  # noqa: E402
from modalid.data import ModalModel, RacketModel  # noqa: E402
from modalid.errors import InputError  # noqa: E402
from modalid.model.file import write_model  # noqa: E402

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

WORKED = Conditions(ball_speed_m_per_s=10.0, racket_speed_m_per_s=20.0)
# docs/worked_example.rst: column -> (centre (0.509, 0) rigid, (0.600, 0.040) one mode 205 Hz phi_j = 1.2)
WORKED_EXAMPLE = {
    "reduced_mass_kg": (0.178908, 0.105796),
    "stiffness_n_per_m": (54674.3, 48308.7),
    "contact_time_s": (0.00279344, 0.00275098),
    "mean_force_n": (849.562, 739.239),
    "peak_force_n": (1334.49, 1161.19),
    "impulse_n_s": (2.37320, 2.03363),
    "deformation_m": (0.0464853, 0.0442506),
    "vibration_energy_j": (0.0, 1.60089),
    "string_bed_energy_j": (6.05166, 5.18576),
    "cor": (0.83, 0.769974),
    "rebound_power": (0.387836, 0.150249),
    "ball_exit_speed_m_per_s": (31.6351, 24.5075),
    "twist_angle_rad": (0.0, 0.0740990),
}


def one_mode_model():
    props = is10_properties()
    return is10(modal=modal_from_fields(props, [205.0], [lambda x, y: np.full_like(x, 1.2)]))


@pytest.mark.parametrize("column", sorted(WORKED_EXAMPLE))
def test_worked_example_every_number(column):
    centre = predict(is10(), [[0.509, 0.0]], WORKED)
    off = predict(one_mode_model(), [[0.600, 0.040]], WORKED)
    for pred, expected in zip((centre, off), WORKED_EXAMPLE[column]):
        got = pred[column][0]
        if expected == 0.0:
            assert got == pytest.approx(0.0, abs=1e-12)
        else:
            assert got == pytest.approx(expected, rel=1e-5)


def test_worked_example_spectrum_swing_and_hand():
    off = predict(one_mode_model(), [[0.600, 0.040]], WORKED)
    assert off["spectrum_n_s"][0, 0] == pytest.approx(1.49113, rel=1e-5)
    assert off["mode_shape_at_impact"][0, 0] == pytest.approx(1.2, rel=1e-12)
    # the centre's S(205 Hz) with a 205 Hz mode of zero amplitude: the spectrum is still computed
    props = is10_properties()
    centre = predict(is10(modal=modal_from_fields(props, [205.0], [lambda x, y: 0 * x])), [[0.509, 0.0]], WORKED)
    assert centre["spectrum_n_s"][0, 0] == pytest.approx(1.72261, rel=1e-5)
    assert centre["vibration_energy_j"][0] == 0.0
    sw = Conditions(ball_speed_m_per_s=10.0, swing=Swing(torque_n_m=56.9, arm_inertia_kg_m2=0.3,
                                                         shoulder_to_grip_m=0.6, grip_axis_m=0.07))
    p = predict(is10(), [[0.509, 0.0]], sw)
    assert p["racket_speed_m_per_s"][0] == pytest.approx(19.4205, rel=1e-5)
    hand = predict(is10(), [[0.45, 0.0]], Conditions(racket_speed_m_per_s=0.0 + 20, grip="hand", hand_mass_kg=1.0))
    free = predict(is10(), [[0.45, 0.0]], WORKED)
    assert hand["M_r"][0] == pytest.approx(0.238390, rel=1e-5)
    assert free["M_r"][0] == pytest.approx(0.219191, rel=1e-5)


def test_columns_dataframe_and_intermediates():
    pred = predict(one_mode_model(), [[0.5, 0.0], [0.6, 0.04]], WORKED)
    assert isinstance(pred, Prediction) and len(pred) == 2
    df = pred.to_dataframe()
    assert list(df.columns) == list(COLUMNS)
    assert pred["modal_velocity_m_per_s"].shape == (2, len(pred["model_point_xy_m"]), 1)
    assert np.allclose(pred["twist_rate_rad_per_s"], pred["y_m"] * pred["impulse_n_s"] / 0.00151)
    assert np.allclose(pred["e0_j"] * (1 - 0.83 ** 2), pred["string_bed_energy_j"])
    assert np.allclose(pred["approach_speed_m_per_s"], 30.0)
    assert pred.method == "approximate" and pred.racket == "IS-10" and pred.conditions is WORKED


def test_rigid_frame_flag_and_e_r_equals_e_bg():
    pred = predict(is10(), [[0.45, 0.0], [0.6, 0.1], [0.66, 0.0]], WORKED)
    assert pred.has_flag("rigid").all()
    assert np.allclose(pred["cor"], pred["e_bg"])
    assert np.all(pred["vibration_energy_j"] == 0.0)


def test_outside_face_points_have_no_values():
    pred = predict(one_mode_model(), [[0.2, 0.0], [0.509, 0.0], [0.5, 0.3]], WORKED)
    out = pred.has_flag("outside_face")
    assert out.tolist() == [True, False, True]
    assert pred.flags[0] == ("outside_face",)
    for c in COLUMNS[3:-1]:
        assert np.all(np.isnan(pred[c][out])), c
    assert np.all(np.isfinite(pred["V_B"][~out]))
    assert pred["x_m"][0] == 0.2 and pred["ball_speed_m_per_s"][0] == 10.0


def test_speed_outside_tested_range_flag():
    pred = predict(is10(), [[0.5, 0.0]] * 3, WORKED)
    assert not pred.has_flag("speed_outside_tested_range").any()      # U = 30 m/s, the range's top
    low = predict(is10(), [[0.5, 0.0]], Conditions(ball_speed_m_per_s=5.0, racket_speed_m_per_s=5.0))
    assert low.flags[0] == ("rigid", "speed_outside_tested_range")


def test_cor_clamped_flag_when_the_vibration_loss_exceeds_the_energy():
    props = is10_properties()
    model = is10(modal=modal_from_fields(props, [60.0], [lambda x, y: np.full_like(x, 6.0)]))
    pred = predict(model, [[0.6, 0.0]], WORKED)
    assert "cor_clamped" in pred.flags[0]
    assert pred["cor"][0] == 0.0
    assert pred["rebound_power"][0] == pytest.approx(-(0.057 / pred["M_r"][0]) / (1 + 0.057 / pred["M_r"][0]))


def test_ball_law_split_reaches_the_columns():
    sb = default_stringbed(ball_law="power", ball_params={"k_n_per_m_p": 5.0e6, "exponent": 1.5})
    pred = predict(is10(stringbed=sb), [[0.5, 0.0]], WORKED)
    assert pred["ball_deformation_m"][0] + pred["string_deformation_m"][0] == pytest.approx(pred["deformation_m"][0])
    assert pred["ball_deformation_m"][0] == pytest.approx((pred["peak_force_n"][0] / 5e6) ** (1 / 1.5))


def test_power_law_string_bed_runs_through_the_root_solve():
    sb = default_stringbed(law="power", params={"k_n_per_m_p": 3.0e6, "exponent": 1.7})
    pred = predict(is10(stringbed=sb), [[0.5, 0.0], [0.55, 0.03]], WORKED)
    C = pred["contact_constant"]
    K = pred["stiffness_n_per_m"]
    x = (pred["mean_force_n"] / 3.0e6) ** (1 / 1.7)     # F_mean = f(K): K = p k x^(p-1) at F(x) = F_mean
    assert np.allclose(K, 1.7 * 3.0e6 * x ** 0.7, rtol=1e-10)
    assert np.allclose(pred["mean_force_n"], C * np.sqrt(K), rtol=1e-12)


def test_predict_reads_a_model_file_and_refuses_without_string_bed(tmp_path):
    path = write_model(tmp_path / "r.h5", is10())
    p = impact.predict(path, [[0.509, 0.0]], WORKED)
    assert p["reduced_mass_kg"][0] == pytest.approx(0.178908, rel=1e-5)
    assert impact.load_racket(str(path)).stringbed is not None
    bare = write_model(tmp_path / "bare.h5", RacketModel(name="x", properties=is10_properties()))
    with pytest.raises(InputError, match=r"modalid stringbed --default -o SB\.h5.*--stringbed SB\.h5"):
        impact.predict(bare, [[0.5, 0.0]])
    with pytest.raises(InputError, match="stringbed"):
        impact.predict(RacketModel(name="x", properties=is10_properties()), [[0.5, 0.0]])


def test_refusals_of_bad_points_conditions_and_shapes():
    with pytest.raises(InputError, match="shape"):
        predict(is10(), np.zeros((3, 3)))
    with pytest.raises(InputError, match="NaN"):
        predict(is10(), [[np.nan, 0.0]])
    with pytest.raises(InputError, match="Conditions"):
        predict(is10(), [[0.5, 0.0]], {"ball_speed_m_per_s": 3})
    with pytest.raises(InputError, match="ball_speed"):
        Conditions(ball_speed_m_per_s=-1.0)
    props = is10_properties()
    m = modal_from_fields(props, [205.0], [lambda x, y: 1.0 + 0 * x])
    un = ModalModel(natural_frequency_hz=m.natural_frequency_hz, damping_ratio=m.damping_ratio, point_id=m.point_id,
                    point_xy_m=m.point_xy_m, point_region=m.point_region, mode_shape=m.mode_shape,
                    mass_normalised=False)
    with pytest.raises(InputError, match="mass-normalised"):
        predict(is10(modal=un), [[0.5, 0.0]])
    frame_only = ModalModel(natural_frequency_hz=[205.0], damping_ratio=[0.01], point_id=["a", "b"],
                            point_xy_m=[[0.1, 0.0], [0.2, 0.0]], point_region=["frame", "frame"],
                            mode_shape=[[1.0], [2.0]])
    with pytest.raises(InputError, match="no point of /modal is on the face"):
        predict(is10(modal=frame_only), [[0.5, 0.0]])


def test_single_point_and_empty_points():
    assert len(predict(is10(), [0.5, 0.0])) == 1
    assert len(predict(is10(), np.zeros((0, 2)))) == 0


def test_the_registry_dispatches_with_the_methods_own_options(monkeypatch):
    import impact.chain as chain
    from impact.conditions import METHODS
    assert tuple(chain.PREDICTORS) == METHODS          # one vocabulary: the conditions' methods are the registry's
    calls = {}

    def fake(model, xy, conditions, **options):
        calls["args"] = (model.name, xy.shape, conditions.method, options)
        return "td"
    monkeypatch.setitem(chain.PREDICTORS, "timedomain", fake)
    out = predict(is10(), [[0.5, 0.0]], Conditions(method="timedomain"), workers=1, progress=False)
    assert out == "td" and calls["args"] == ("IS-10", (1, 2), "timedomain", {"workers": 1, "progress": False})
    calls.clear()
    assert predict(is10(), [[0.5, 0.0]], Conditions(), method="timedomain") == "td"    # method= overrides
    assert calls["args"][2] == "timedomain"
    with pytest.raises(InputError, match="must be one of approximate, timedomain"):
        predict(is10(), [[0.5, 0.0]], Conditions(), method="exact")


def test_the_timedomain_module_does_not_import_the_chain():
    """The arrow runs one way: impact.chain dispatches to impact.timedomain, never back."""
    import ast
    from pathlib import Path
    import impact
    root = Path(impact.__file__).parent / "timedomain"
    for f in root.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                assert node.module not in ("impact.chain", "impact.compare"), f"{f.name} imports {node.module}"
                assert not (node.module == "impact" and any(a.name in ("chain", "compare") for a in node.names))


def test_point_amplitudes_dropped_for_large_batches():
    pred = predict(one_mode_model(), [[0.5, 0.0]], WORKED, keep_point_amplitudes=False)
    assert "modal_velocity_m_per_s" not in pred.intermediate


# --------------------------------------------------------------------------- property tests


@st.composite
def rackets(draw):
    mass = draw(st.floats(0.2, 0.4))
    length = draw(st.floats(0.66, 0.74))
    cg = draw(st.floats(0.30, 0.40))
    a = draw(st.floats(0.14, 0.19))
    b = draw(st.floats(0.11, 0.14))
    xc = draw(st.floats(max(cg + 0.05, a + 0.05), length - a))
    props = is10_properties(mass_kg=mass, length_m=length, cg_from_butt_m=cg, head_center_from_butt_m=xc,
                            head_semi_axis_long_m=a, head_semi_axis_cross_m=b, face_area_m2=np.pi * a * b,
                            inertia_cg_kg_m2=draw(st.floats(0.008, 0.02)),
                            inertia_long_axis_kg_m2=draw(st.floats(0.001, 0.0025)), inertia_grip_kg_m2=None)
    n_modes = draw(st.integers(0, 3))
    modal = None
    if n_modes:
        rng = np.random.default_rng(draw(st.integers(0, 2 ** 16)))
        coef = rng.normal(size=(n_modes, 3)) * [1.0, 10.0, 10.0]
        freqs = np.sort(rng.uniform(100.0, 700.0, n_modes))
        fields = [lambda x, y, c=c: c[0] + c[1] * (x - xc) + c[2] * y * (x - xc) for c in coef]
        modal = modal_from_fields(props, freqs, fields)
        # only rackets that can exist: an effective modal mass 1/phi^2 of at least M/50 at every point
        # (modalid.model.checks.check_modal_masses_on_racket refuses the others; tested there)
        assume(np.max(np.abs(modal.mode_shape)) ** 2 * props.mass_kg / 50 < 1.0)
    eb = draw(st.floats(0.7, 0.9))
    sb = default_stringbed(e_bg_intercept=eb,
                           params={"alpha_n": draw(st.floats(50, 200)), "beta_per_m": draw(st.floats(40, 80))})
    return RacketModel(name="random", properties=props, modal=modal, stringbed=sb)


@settings(max_examples=40, deadline=None)
@given(racket=rackets(), v=st.floats(1.0, 60.0), vr=st.floats(0.0, 40.0), u=st.floats(-1, 1), w=st.floats(-1, 1))
def test_invariants_over_random_rackets_and_speeds(racket, v, vr, u, w):
    p = racket.properties
    pts = np.array([[p.head_center_from_butt_m + 0.9 * u * p.head_semi_axis_long_m * np.sqrt(1 - w * w / 2),
                     0.6 * w * p.head_semi_axis_cross_m], [p.head_center_from_butt_m, 0.0]])
    pred = predict(racket, pts, Conditions(ball_speed_m_per_s=v, racket_speed_m_per_s=vr))
    assert not pred.has_flag("outside_face").any()
    e_r, e_bg, m_r = pred["cor"], pred["e_bg"], pred["M_r"]
    assert np.all(e_r >= 0) and np.all(e_r <= e_bg + 1e-15)               # 0 <= e_r <= e_BG
    assert np.all(m_r > 0) and np.all(m_r <= p.mass_kg)
    assert np.allclose(pred["V_B"], pred["e"] * v + (1 + pred["e"]) * vr)   # eq. 5
    assert np.allclose(pred["impulse_n_s"], pred["mean_force_n"] * pred["contact_time_s"], rtol=1e-10)
    e0 = pred["e0_j"]
    ok = ~pred.has_flag("cor_clamped")
    assert np.all(pred["vibration_energy_j"][ok] + pred["string_bed_energy_j"][ok] <= e0[ok] * (1 + 1e-12))
    assert np.allclose(e_r[ok] ** 2, 1 - (pred["vibration_energy_j"][ok] + pred["string_bed_energy_j"][ok]) / e0[ok])
    assert np.all(e_r[~ok] == 0.0)
    if racket.modal is None:
        assert np.allclose(e_r, e_bg) and pred.has_flag("rigid").all()
    # e rises with M_r at fixed e_r: the hand-held racket (larger M_r, same frame) gives higher e where rigid
    rigid = racket.replace(modal=None)
    free = predict(rigid, pts, Conditions(ball_speed_m_per_s=v, racket_speed_m_per_s=vr))
    hand = predict(rigid, pts, Conditions(ball_speed_m_per_s=v, racket_speed_m_per_s=vr, grip="hand"))
    # (equal where the impact is the centre of percussion about the grip: the hand does not move there)
    assert np.all(hand["M_r"] >= free["M_r"] * (1 - 1e-12))
    grew = hand["M_r"] > free["M_r"] * (1 + 1e-9)
    assert np.all(hand["e"][grew] > free["e"][grew])
    assert np.allclose(hand["e"][~grew], free["e"][~grew], rtol=1e-6, atol=1e-9)


def test_linear_e_bg_extrapolation_is_clipped_and_flagged():
    sb = default_stringbed(e_bg_model="linear", e_bg_intercept=0.6, e_bg_slope_s_per_m=0.01)   # 0.8 .. 0.9
    pred = predict(is10(stringbed=sb), [[0.5, 0.0], [0.5, 0.0]], Conditions(ball_speed_m_per_s=25.0,
                                                                             racket_speed_m_per_s=25.0))
    assert pred["e_bg"][0] == 1.0 and pred.has_flag("speed_outside_tested_range").all()
    inside = predict(is10(stringbed=sb), [[0.5, 0.0]], Conditions(ball_speed_m_per_s=10.0, racket_speed_m_per_s=15.0))
    assert inside["e_bg"][0] == pytest.approx(0.85) and inside.flags[0] == ("rigid",)
