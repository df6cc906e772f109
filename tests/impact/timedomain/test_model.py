"""The time-domain model's pieces: the python-control state space, the
damping calibration, the step estimate and the beam-like racket."""
from __future__ import annotations

import math

import numpy as np
import pytest

from impact.massprops import rigid_body
from impact.timedomain.beam import beam_modal_model, beam_shape
from impact.timedomain.contact import calibrate_damping, contact_time_estimate, damping_number, elastic_energy
from impact.timedomain.model import check_structure, input_vectors, modal_diagonals, output_vectors, racket_state_space
from impact.timedomain.predict import setup
from impact.conditions import Conditions
from modalid.data import RacketModel
from modalid.stringbed.default import default_stringbed

from tests.impact.timedomain.test_engine import is10_props  # noqa: E402

# these tests exercise the fallback contact law of a string bed without a dynamic law (schema v1)
pytestmark = [pytest.mark.numerics, pytest.mark.filterwarnings("ignore:.*has no dynamic law:modalid.errors.PhysicsWarning")]


def test_state_space_receptance_equals_modal_formula():
    props = is10_props()
    body = rigid_body(props, "free")
    f, z, phi = np.array([205.0, 400.0]), np.array([0.01, 0.02]), np.array([1.2, -0.7])
    x, y = 0.60, 0.04
    sys = racket_state_space(body, f, z, x, y, phi)
    w = 2 * np.pi * np.array([50.0, 180.0, 333.0, 900.0])
    H = np.asarray(sys(1j * w))[0, 0, :]       # displacement per force
    mr = body.reduced_mass(x, y)
    wk = 2 * np.pi * f
    ref = -1.0 / (mr * w ** 2) + np.sum(phi[None, :] ** 2 / (wk ** 2 - w[:, None] ** 2 + 2j * z * wk * w[:, None]),
                                        axis=1)
    np.testing.assert_allclose(H, ref, rtol=1e-10)
    # velocity output = i w displacement; twist output = y / (-I_GX w^2)
    np.testing.assert_allclose(np.asarray(sys(1j * w))[1, 0, :], 1j * w * ref, rtol=1e-10)
    np.testing.assert_allclose(np.asarray(sys(1j * w))[2, 0, :], -y / (props.inertia_long_axis_kg_m2 * w ** 2),
                               rtol=1e-10)


def test_batched_vectors_match_the_state_space_object():
    props = is10_props()
    body = rigid_body(props, "hand", 1.0)
    f, z = np.array([150.0, 420.0, 610.0]), np.array([0.01, 0.0, 0.03])
    xs, ys = np.array([0.45, 0.58]), np.array([-0.05, 0.07])
    phi = np.array([[0.3, 1.1, -0.4], [-1.2, 0.5, 0.9]])
    c, g = output_vectors(body, xs, ys, phi), input_vectors(body, xs, ys, phi)
    k, d = modal_diagonals(f, z)
    for i in range(2):
        check_structure(racket_state_space(body, f, z, xs[i], ys[i], phi[i]), k, d, g[i], c[i])
    assert np.sum(c[0] * g[0]) - np.sum(phi[0] ** 2) == pytest.approx(1 / body.reduced_mass(xs[0], ys[0]))


def test_damping_number_closed_form():
    e = np.array([0.2, 0.5, 0.83, 0.999, 1.0])
    a = damping_number(e)
    g = a - np.log1p(a) + a * e + np.log1p(-a * e)
    assert np.all(np.abs(g[:-1]) < 1e-14) and a[-1] == 0
    assert np.all(a[:-1] * e[:-1] < 1)
    # Hunt & Crossley's small-loss limit a -> 3 (1 - e) / 2
    assert damping_number(0.999) == pytest.approx(1.5e-3, rel=2e-3)
    np.testing.assert_allclose(calibrate_damping([10.0, 20.0], 0.83) * [10.0, 20.0], damping_number(0.83))
    with pytest.raises(ValueError):
        calibrate_damping([10.0], 1.2)


def test_contact_time_estimate_and_energy():
    K = 2.0e4
    params = {"alpha_n": K / 1e-7, "beta_per_m": 1e-7}
    tc = contact_time_estimate("exponential", params, 0.05, 20.0)
    assert tc == pytest.approx(math.pi * math.sqrt(0.05 / K), rel=1e-6)
    p = {"alpha_n": 98.0, "beta_per_m": 57.7}
    x = 0.03
    assert elastic_energy("exponential", p, x) == pytest.approx(98.0 * (math.expm1(57.7 * x) / 57.7 - x), rel=1e-12)


def test_beam_modes_are_mass_normalised_and_orthogonal():
    L, M = 0.7, 0.25
    x = np.linspace(0, L, 20001)
    phi = np.stack([beam_shape(x, L, M, k) for k in range(3)])
    gram = np.trapezoid(phi[:, None, :] * phi[None, :, :], x, axis=2) * M / L
    np.testing.assert_allclose(gram, np.eye(3), atol=1e-6)
    # orthogonal to the uniform beam's rigid-body motions
    assert np.all(np.abs(np.trapezoid(phi, x, axis=1)) < 1e-6)
    assert np.all(np.abs(np.trapezoid(phi * (x - L / 2), x, axis=1)) < 1e-6)
    m = beam_modal_model(is10_props(), 205.0, n_modes=3)
    np.testing.assert_allclose(m.natural_frequency_hz, [205.0, 565.1, 1107.8], rtol=1e-3)


def test_step_respects_the_fastest_mode():
    props = is10_props()
    m = RacketModel(name="b", properties=props, stringbed=default_stringbed(),
                    modal=beam_modal_model(props, 205.0, n_modes=5))
    batch, info = setup(m, np.array([[0.5, 0.0]]), Conditions(ball_speed_m_per_s=20, racket_speed_m_per_s=0))
    assert batch.step_s[0] * np.sqrt(batch.stiffness_diag.max()) <= 0.25 + 1e-12
