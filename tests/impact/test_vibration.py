"""Half-sine spectrum, modal amplitudes, E1, and mode shapes between face points (docs/equations.rst §5-7)."""
from __future__ import annotations


import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from tests.support.impact_models import face_points, is10_properties, modal_from_fields  # noqa: E402

from impact import vibration  # noqa: E402
from modalid.data import ModalModel  # noqa: E402
from modalid.errors import InputError  # noqa: E402

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics


def numeric_spectrum(f, fmax, tc):
    w = 2 * np.pi * f
    re = quad(lambda t: fmax * np.sin(np.pi * t / tc) * np.cos(w * t), 0, tc, limit=200)[0]
    im = quad(lambda t: fmax * np.sin(np.pi * t / tc) * np.sin(w * t), 0, tc, limit=200)[0]
    return np.hypot(re, im)


@pytest.mark.parametrize("f", [0.0, 50.0, 205.0, 400.0, 1000.0, 2500.0])
def test_spectrum_equals_fourier_integral(f):
    assert vibration.half_sine_spectrum(f, 1200.0, 0.004) == pytest.approx(numeric_spectrum(f, 1200.0, 0.004),
                                                                           rel=1e-9, abs=1e-12)


def test_spectrum_design_formula_and_special_values():
    fmax, tc = 1334.49, 0.00279344
    f = np.array([10.0, 205.0, 300.0, 700.0])
    design = np.abs(2 * fmax * tc * np.cos(np.pi * f * tc) / (np.pi * (1 - (2 * f * tc) ** 2)))
    assert np.allclose(vibration.half_sine_spectrum(f, fmax, tc), design, rtol=1e-12)
    # f = 0: the impulse F_mean Tc = 2 F_max Tc / pi
    assert vibration.half_sine_spectrum(0.0, fmax, tc) == pytest.approx(2 * fmax * tc / np.pi, rel=1e-15)
    # removable singularity at f = 1/(2 Tc): F_max Tc / 2, and continuous there
    f0 = 1 / (2 * tc)
    assert vibration.half_sine_spectrum(f0, fmax, tc) == pytest.approx(fmax * tc / 2, rel=1e-15)
    near = vibration.half_sine_spectrum(f0 * (1 + np.array([-1e-9, 1e-9])), fmax, tc)
    assert np.allclose(near, fmax * tc / 2, rtol=1e-8)
    # first zero at f = 1.5 / Tc (docs/defaults.rst)
    assert vibration.half_sine_spectrum(1.5 / tc, fmax, tc) == pytest.approx(0.0, abs=1e-12)


def test_worked_example_spectrum():
    assert vibration.half_sine_spectrum(205.0, 1334.49, 0.00279344) == pytest.approx(1.72261, rel=1e-5)
    assert vibration.half_sine_spectrum(205.0, 1161.19, 0.00275098) == pytest.approx(1.49113, rel=1e-5)


def test_vibration_energy_and_amplitudes_hand_calculation():
    phi_j = np.array([[1.2, -0.5]])
    S = np.array([[1.49113, 0.3]])
    assert vibration.vibration_energy(phi_j, S) == pytest.approx(0.5 * ((1.2 * 1.49113) ** 2 + (0.5 * 0.3) ** 2))
    assert vibration.vibration_energy(np.array([[1.2]]), np.array([[1.49113]]))[0] == pytest.approx(1.60089, rel=1e-5)
    phi_pts = np.array([[1.0, 2.0], [-0.4, 0.1], [0.0, 1.0]])
    V = vibration.modal_velocity_amplitude(phi_pts, phi_j, S)
    assert V.shape == (1, 3, 2)
    assert V[0, 1, 0] == pytest.approx(-0.4 * 1.2 * 1.49113)
    X = vibration.modal_displacement_amplitude(V, np.array([205.0, 400.0]))
    assert X[0, 0, 1] == pytest.approx(2.0 * -0.5 * 0.3 / (2 * np.pi * 400.0))


def test_e1_equals_mass_weighted_kinetic_energy_of_the_frame():
    """Seed: E1 from the velocity amplitudes and the frame's mass distribution.

    A lumped 3-mass chain; its mass-normalised modes satisfy Phi^T M Phi = I, so
    (1/2) sum_i m_i sum_k V_ik^2 (orthogonal modes) equals (1/2) sum_k phi_jk^2 S_k^2.
    """
    from scipy.linalg import eigh
    m = np.array([0.1, 0.05, 0.08])
    k = 1e6 * np.array([[2, -1, 0], [-1, 2, -1], [0, -1, 1.0]])
    w2, phi = eigh(k, np.diag(m))
    assert np.allclose(phi.T @ np.diag(m) @ phi, np.eye(3))
    f = np.sqrt(w2) / (2 * np.pi)
    S = vibration.half_sine_spectrum(f, 1000.0, 0.003)
    j = 1
    V = vibration.modal_velocity_amplitude(phi, phi[j][None], S[None])[0]     # (points, modes)
    kinetic = 0.5 * np.sum(m[:, None] * V ** 2)
    assert kinetic == pytest.approx(vibration.vibration_energy(phi[j], S), rel=1e-12)


def test_node_of_every_mode_gives_no_vibration_energy():
    props = is10_properties()
    xn, yn = 0.52, 0.0
    modal = modal_from_fields(props, [205.0, 400.0, 493.0],
                              [lambda x, y: 3.0 * (x - xn), lambda x, y: 4.0 * y, lambda x, y: 2 * (x - xn) - 3 * y])
    phi = vibration.shapes_at(modal, props, [[xn, yn]])
    assert np.allclose(phi, 0.0, atol=1e-12)
    S = vibration.half_sine_spectrum(modal.natural_frequency_hz[None], 1300.0, 0.0028)
    assert vibration.vibration_energy(phi, S)[0] == pytest.approx(0.0, abs=1e-20)


def test_impact_at_a_face_point_where_every_identified_shape_vanishes():
    props = is10_properties()
    xc = props.head_center_from_butt_m
    # nonlinear shapes, all zero at the face centre (a model point)
    modal = modal_from_fields(props, [205.0, 400.0], [lambda x, y: np.cos(9 * (x - xc)) - 1 + 20 * y ** 2,
                                                      lambda x, y: np.sin(30 * y) * (1 + x)])
    phi = vibration.shapes_at(modal, props, [[xc, 0.0]])
    assert np.allclose(phi, 0.0, atol=1e-12)


def test_shapes_exact_at_face_points_and_smooth_between():
    props = is10_properties()
    rng = np.random.default_rng(4)
    xy = face_points(props)
    shape = rng.normal(size=(len(xy), 2))
    modal = ModalModel(natural_frequency_hz=[205.0, 400.0], damping_ratio=[0.01, 0.01],
                       point_id=[f"p{i}" for i in range(len(xy))], point_xy_m=xy,
                       point_region=["face"] * len(xy), mode_shape=shape)
    fs = vibration.face_shapes(modal)
    assert fs.method == "tps"
    assert np.allclose(fs(xy), shape, atol=1e-10)
    # between points: bounded, continuous (small step -> small change)
    p = np.array([[0.55, 0.03]])
    d = fs(p + [1e-6, 0]) - fs(p)
    assert np.all(np.abs(d) < 1e-3)


def test_shapes_reproduce_linear_fields_anywhere_on_the_face():
    props = is10_properties()
    modal = modal_from_fields(props, [300.0], [lambda x, y: 0.7 + 2.0 * (x - 0.5) - 5.0 * y])
    q = np.array([[0.4, 0.02], [0.6, -0.09], [0.68, 0.0]])
    assert np.allclose(vibration.shapes_at(modal, props, q)[:, 0], 0.7 + 2.0 * (q[:, 0] - 0.5) - 5.0 * q[:, 1],
                       atol=1e-10)


def test_frame_points_are_not_used_for_face_interpolation():
    props = is10_properties()
    modal = modal_from_fields(props, [205.0], [lambda x, y: np.where(x < 0.3, 100.0, 1.2)])
    assert np.allclose(vibration.shapes_at(modal, props, [[0.4, 0.0], [0.6, 0.1]]), 1.2)


def test_centreline_only_face_points_use_a_line_spline():
    xs = np.linspace(0.36, 0.66, 7)
    modal = ModalModel(natural_frequency_hz=[205.0], damping_ratio=[0.01], point_id=[f"p{i}" for i in range(7)],
                       point_xy_m=np.column_stack([xs, 0 * xs]), point_region=["face"] * 7,
                       mode_shape=(xs - 0.5)[:, None] ** 3)
    fs = vibration.face_shapes(modal)
    assert fs.method == "line"
    assert np.allclose(fs(np.column_stack([xs, 0 * xs])), (xs - 0.5)[:, None] ** 3, atol=1e-12)
    # constant across the line
    assert np.allclose(fs([[0.55, 0.05]]), fs([[0.55, -0.08]]))


def test_single_face_point_and_rigid_and_outside():
    props = is10_properties()
    modal = ModalModel(natural_frequency_hz=[205.0, 400.0], damping_ratio=[0.01, 0.01], point_id=["a", "b"],
                       point_xy_m=[[0.5, 0.0], [0.1, 0.0]], point_region=["face", "frame"],
                       mode_shape=[[1.1, -0.3], [5.0, 5.0]])
    assert np.allclose(vibration.shapes_at(modal, props, [[0.6, 0.05]]), [[1.1, -0.3]])
    assert vibration.shapes_at(None, props, [[0.5, 0.0]]).shape == (1, 0)
    out = vibration.shapes_at(modal, props, [[0.9, 0.0], [0.5, 0.0]])
    assert np.all(np.isnan(out[0])) and np.allclose(out[1], [1.1, -0.3])


def test_refuses_degenerate_face_points():
    with pytest.raises(InputError, match="no face points"):
        vibration.FaceShapes(np.zeros((0, 2)), np.zeros((0, 1)))
    with pytest.raises(InputError, match="same coordinates"):
        vibration.FaceShapes([[0.5, 0.0], [0.6, 0.0], [0.5, 0.0]], [[1.0], [2.0], [3.0]])



@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 20), n=st.integers(3, 40))
def test_interpolation_is_exact_at_random_face_layouts(seed, n):
    props = is10_properties()
    rng = np.random.default_rng(seed)
    r, t = np.sqrt(rng.uniform(0, 1, n)), rng.uniform(0, 2 * np.pi, n)
    xy = np.column_stack([props.head_center_from_butt_m + 0.95 * r * props.head_semi_axis_long_m * np.cos(t),
                          0.95 * r * props.head_semi_axis_cross_m * np.sin(t)])
    d = np.sqrt(((xy[:, None] - xy[None]) ** 2).sum(-1)) + np.eye(n)
    assume(d.min() > 1e-3)
    phi = rng.normal(size=(n, 2))
    fs = vibration.FaceShapes(xy, phi)
    assert np.allclose(fs(xy), phi, atol=1e-7 * max(1.0, np.abs(phi).max()))
    S = vibration.half_sine_spectrum(np.array([205.0, 400.0])[None], 1300.0, rng.uniform(0.002, 0.006))
    assert np.all(vibration.vibration_energy(fs(xy), S) >= 0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_polyharmonic_spline_is_scipys_rbf_interpolator(seed):
    """The NumPy spline of FaceShapes against scipy.interpolate.RBFInterpolator (the same system): equal to
    rounding, exact at the data points; 2-D thin plate and 1-D cubic."""
    from scipy.interpolate import RBFInterpolator

    from impact.shapes import _Polyharmonic
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-0.1, 0.1, (25, 2)) + [0.5, 0.0]
    f = rng.normal(size=(25, 3))
    q = rng.uniform(-0.12, 0.12, (500, 2)) + [0.5, 0.0]
    want = RBFInterpolator(xy, f, kernel="thin_plate_spline", degree=1, smoothing=0.0)(q)
    spline = _Polyharmonic(xy, f, "thin_plate_spline")
    np.testing.assert_allclose(spline(q), want, rtol=0, atol=1e-9 * np.abs(want).max())
    np.testing.assert_allclose(spline(xy), f, rtol=0, atol=1e-9)
    s = np.sort(rng.uniform(0.0, 0.3, (7, 1)), axis=0)
    want = RBFInterpolator(s, f[:7], kernel="cubic", degree=1, smoothing=0.0)(q[:, :1] - 0.5)
    np.testing.assert_allclose(_Polyharmonic(s, f[:7], "cubic")(q[:, :1] - 0.5), want, rtol=0,
                               atol=1e-9 * np.abs(want).max())
    assert np.allclose(spline(q, chunk=7), spline(q), rtol=0, atol=1e-12)     # chunks change nothing
