"""python-control state-space of the modes: forced_response to the half-sine pulse
reproduces the spectral amplitudes of docs/equations.rst §6 after the pulse."""
from __future__ import annotations


import numpy as np
import pytest

from tests.support.impact_models import is10, is10_properties, modal_from_fields  # noqa: E402

from impact import Conditions, predict  # noqa: E402
from impact.timedomain.statespace import half_sine_force, impact_vibration, modal_state_space, vibration_response  # noqa: E402
from impact.vibration import half_sine_spectrum  # noqa: E402

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics


def test_half_sine_force():
    t = np.array([-1e-3, 0.0, 0.0015, 0.003, 0.004])
    assert np.allclose(half_sine_force(t, 1000.0, 0.003), [0, 0, 1000.0, 0, 0], atol=1e-9)


def test_state_space_frf_matches_modal_receptance_sum():
    f, z = np.array([205.0, 400.0]), np.array([0.01, 0.02])
    phi_o, phi_j = np.array([[1.0, -0.5]]), np.array([1.2, 0.7])
    sys_d = modal_state_space(f, z, phi_o, phi_j, output="displacement")
    w = 2 * np.pi * 300.0
    h = complex(np.squeeze(sys_d(1j * w)))
    wk = 2 * np.pi * f
    expected = np.sum(phi_o[0] * phi_j / (wk ** 2 - w ** 2 + 2j * z * wk * w))
    assert h == pytest.approx(expected, rel=1e-12)


def test_forced_response_amplitude_after_pulse_equals_spectral_formula_undamped():
    f = np.array([205.0, 400.0, 493.0])
    phi_o = np.array([[1.0, -0.5, 0.2], [0.3, 0.8, -1.1]])
    phi_j = np.array([1.2, 0.7, -0.4])
    fmax, tc = 1161.19, 0.00275098
    r = vibration_response(f, np.zeros(3), phi_o, phi_j, fmax, tc)
    expected = np.abs(phi_o * phi_j * half_sine_spectrum(f, fmax, tc))
    assert np.allclose(r.point_amplitude_after_pulse(), expected, rtol=1e-4)
    # and the modal amplitude stays constant after the pulse (undamped)
    amp = r.modal_amplitude()[:, r.time_s > tc]
    assert np.allclose(amp, amp[:, :1], rtol=1e-9)
    # the point velocity's peak over the free vibration of a single mode equals the amplitude
    r1 = vibration_response(f[:1], [0.0], phi_o[:1, :1], phi_j[:1], fmax, tc)
    after = np.abs(r1.velocity_m_per_s[0, r1.time_s > tc])
    assert after.max() == pytest.approx(expected[0, 0], rel=1e-3)


def test_light_damping_decays_from_the_spectral_amplitude():
    f, zeta = np.array([205.0]), 0.005
    fmax, tc = 1300.0, 0.0028
    r = vibration_response(f, [zeta], [[1.0]], [1.2], fmax, tc)
    expected = 1.2 * half_sine_spectrum(f, fmax, tc)[0]
    amp = r.point_amplitude_after_pulse()[0, 0]
    assert amp == pytest.approx(expected, rel=0.01)
    # envelope decays as exp(-zeta w t)
    i1, i2 = np.searchsorted(r.time_s, [0.01, 0.02])
    a = r.modal_amplitude()[0]
    ratio = a[i2] / a[i1]
    assert ratio == pytest.approx(np.exp(-zeta * 2 * np.pi * 205.0 * (r.time_s[i2] - r.time_s[i1])), rel=0.01)


def test_impact_vibration_from_a_prediction_matches_its_modal_velocities():
    props = is10_properties()
    modal = modal_from_fields(props, [205.0, 400.0], [lambda x, y: 2 * (x - 0.52), lambda x, y: 6 * y], damping=0.0)
    model = is10(modal=modal)
    pred = predict(model, [[0.62, 0.05]], Conditions(ball_speed_m_per_s=10, racket_speed_m_per_s=20))
    r = impact_vibration(pred, modal, 0)
    assert np.allclose(r.point_amplitude_after_pulse(), np.abs(pred["modal_velocity_m_per_s"][0]), rtol=1e-4)
    from modalid.errors import InputError
    out = predict(model, [[0.9, 0.0]], Conditions(ball_speed_m_per_s=10, racket_speed_m_per_s=20))
    with pytest.raises(InputError, match="outside the face"):
        impact_vibration(out, modal, 0)
