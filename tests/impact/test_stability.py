"""Twist about the long axis (docs/equations.rst §11): hand calculation, the ODE it integrates, Kawazoe's range."""
from __future__ import annotations


import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tests.support.impact_models import is10  # noqa: E402

from impact import Conditions, predict, stability  # noqa: E402


def test_twist_hand_calculation_worked_example():
    assert stability.twist_angle(0.04, 2.03363, 0.00275098, 0.00151) == pytest.approx(0.0740990, rel=1e-5)
    assert stability.twist_rate(0.04, 2.03363, 0.00151) == pytest.approx(0.04 * 2.03363 / 0.00151)
    assert stability.twist_angle(-0.04, 2.0, 0.003, 0.0015) == -stability.twist_angle(0.04, 2.0, 0.003, 0.0015)


def test_twist_equals_integrated_half_sine_torque():
    y, fmax, tc, igx = 0.06, 1300.0, 0.0035, 0.0014
    sol = solve_ivp(lambda t, s: [s[1], y * fmax * np.sin(np.pi * t / tc) / igx], (0, tc), [0.0, 0.0],
                    rtol=1e-11, atol=1e-14)
    P = 2 * fmax * tc / np.pi
    assert sol.y[0, -1] == pytest.approx(stability.twist_angle(y, P, tc, igx), rel=1e-7)
    assert sol.y[1, -1] == pytest.approx(stability.twist_rate(y, P, igx), rel=1e-7)


@pytest.mark.parametrize("speed", [20.0, 30.0])
def test_kawazoe_twist_range_at_80_mm(speed):
    """Kawazoe's figure: 0-12 degrees over 0-80 mm off-axis; at 80 mm about 7-12 degrees (IS-10)."""
    model = is10()
    x = model.properties.head_center_from_butt_m
    pred = predict(model, [[x, 0.08], [x, 0.0]], Conditions(ball_speed_m_per_s=speed, racket_speed_m_per_s=0.0))
    deg = np.degrees(pred["twist"])
    assert 7.0 <= deg[0] <= 12.0
    assert deg[1] == 0.0
