"""Swing model and post-impact ball speed (docs/equations.rst §9-10, seed eq. 5)."""
from __future__ import annotations


import numpy as np
import pytest

from tests.support.impact_models import is10_properties  # noqa: E402

from impact import swing  # noqa: E402
from impact.conditions import DEFAULT_ARM_INERTIA_KG_M2, DEFAULT_SHOULDER_TO_GRIP_M, Swing  # noqa: E402


def test_swing_pieces_hand_calculation():
    Is = swing.swing_inertia(0.3, 0.0112, 0.241, 0.6, 0.382, 0.07)
    assert Is == pytest.approx(0.3 + 0.0112 + 0.241 * 0.912 ** 2, rel=1e-15)
    assert swing.angular_speed(56.9, Is) == pytest.approx(np.sqrt(np.pi * 56.9 / Is), rel=1e-15)
    assert swing.lever_arm(0.509, 0.6, 0.07) == pytest.approx(1.039)
    # the work of the torque through a quarter turn equals the kinetic energy
    w = swing.angular_speed(56.9, Is)
    assert 0.5 * Is * w ** 2 == pytest.approx(56.9 * np.pi / 2, rel=1e-14)


def test_worked_example_swing_speed():
    v = swing.racket_speed(0.509, torque_n_m=56.9, arm_inertia_kg_m2=0.3, shoulder_to_grip_m=0.6, grip_axis_m=0.07,
                           mass_kg=0.241, cg_from_butt_m=0.382, inertia_cg_kg_m2=0.0112)
    assert v == pytest.approx(19.4205, rel=1e-5)
    p = is10_properties()
    assert swing.racket_speed_of(p, 0.509, Swing(56.9, 0.3, 0.6)) == pytest.approx(19.4205, rel=1e-5)


def test_racket_speed_is_linear_in_x_and_grip_axis_override():
    p = is10_properties()
    x = np.linspace(0.35, 0.68, 5)
    v = swing.racket_speed_of(p, x, Swing())
    assert np.allclose(np.diff(v, 2), 0.0, atol=1e-12)
    v2 = swing.racket_speed_of(p, x, Swing(grip_axis_m=0.07))
    assert np.allclose(v, v2)


def test_default_swing_gives_kawazoe_racket_speed_at_the_centre():
    """Kawazoe's V_B of 30-38 m/s (N_s 56.9 N m, ball 10 m/s) implies about 21-22 m/s at the centre
    (docs/defaults.rst); the default arm is chosen for it (see impact.swing)."""
    p = is10_properties()
    assert Swing().arm_inertia_kg_m2 == DEFAULT_ARM_INERTIA_KG_M2
    assert Swing().shoulder_to_grip_m == DEFAULT_SHOULDER_TO_GRIP_M
    v = swing.racket_speed_of(p, p.head_center_from_butt_m, Swing())
    assert 21.0 <= v <= 22.0


def test_ball_exit_speed_eq5():
    assert swing.ball_exit_speed(0.4, 10.0, 20.0) == pytest.approx(0.4 * 10 + 1.4 * 20)
    assert swing.ball_exit_speed(0.387836, 10.0, 20.0) == pytest.approx(31.6351, rel=1e-5)
    # a racket at rest: V_B = e v (the definition of e, seed eq. 4)
    assert swing.ball_exit_speed(0.35, 25.0, 0.0) == pytest.approx(0.35 * 25)
