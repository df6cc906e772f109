"""Reduced mass, free and hand-held (docs/equations.rst §1): hand calculations and the worked example."""
from __future__ import annotations


import numpy as np
import pytest

from tests.support.impact_models import is10_properties  # noqa: E402

from impact.massprops import hand_held_rigid_body, reduced_mass, reduced_mass_of, rigid_body  # noqa: E402
from modalid.errors import InputError  # noqa: E402


def test_reduced_mass_hand_calculation():
    # 1/M_r = 1/0.2 + 0.1^2/0.01 + 0.05^2/0.0025 = 5 + 1 + 1 = 7
    assert reduced_mass(0.4, 0.05, 0.2, 0.3, 0.01, 0.0025) == pytest.approx(1 / 7, rel=1e-15)
    # at the CG on the axis: the whole mass
    assert reduced_mass(0.3, 0.0, 0.2, 0.3, 0.01, 0.0025) == pytest.approx(0.2, rel=1e-15)


def test_reduced_mass_vectorised_shape():
    x = np.linspace(0.35, 0.65, 7)[:, None]
    y = np.linspace(-0.1, 0.1, 5)[None, :]
    m = reduced_mass(x, y, 0.241, 0.382, 0.0112, 0.00151)
    assert m.shape == (7, 5)
    assert np.allclose(m[:, 0], m[:, -1])           # symmetric in y
    assert np.all(m <= 0.241)


def test_worked_example_reduced_masses():
    p = is10_properties()
    assert reduced_mass_of(p, 0.509, 0.0) == pytest.approx(0.178908, rel=1e-5)
    assert reduced_mass_of(p, 0.600, 0.040) == pytest.approx(0.105796, rel=1e-5)
    assert reduced_mass_of(p, 0.45, 0.0) == pytest.approx(0.219191, rel=1e-5)
    assert reduced_mass_of(p, 0.45, 0.0, grip="hand", hand_mass_kg=1.0) == pytest.approx(0.238390, rel=1e-5)


def test_table1_centre_reduced_mass():
    # the properties' head centre reproduces Table 1's 179 g
    p = is10_properties()
    assert reduced_mass_of(p, p.head_center_from_butt_m, 0.0) == pytest.approx(0.179, abs=0.0005)


def test_hand_held_parallel_axis_rule():
    m, xg, i = hand_held_rigid_body(0.3, 0.35, 0.015, 1.0, 0.07)
    assert m == pytest.approx(1.3)
    assert xg == pytest.approx((0.3 * 0.35 + 0.07) / 1.3)
    # inertia about the butt is additive: I_butt = I_GY + M x_G^2 (+ M_H x_h^2)
    i_butt = 0.015 + 0.3 * 0.35 ** 2 + 1.0 * 0.07 ** 2
    assert i + m * xg ** 2 == pytest.approx(i_butt, rel=1e-13)
    # a hand mass at the CG leaves the CG and I_GY unchanged
    m2, xg2, i2 = hand_held_rigid_body(0.3, 0.35, 0.015, 1.0, 0.35)
    assert (m2, xg2, i2) == pytest.approx((1.3, 0.35, 0.015))


def test_hand_raises_reduced_mass_most_near_the_throat():
    p = is10_properties()
    x = np.array([0.36, 0.45, 0.51, 0.6])
    free = reduced_mass_of(p, x, 0 * x)
    hand = reduced_mass_of(p, x, 0 * x, grip="hand")
    assert np.all(hand > free)
    gain = hand / free - 1
    assert np.all(np.diff(gain[:3]) < 0)   # the hand matters less toward the centre (Kawazoe)


def test_rigid_body_refuses_bad_grip():
    with pytest.raises(InputError, match="grip"):
        rigid_body(is10_properties(), grip="glove")
    with pytest.raises(InputError, match="hand_mass_kg"):
        rigid_body(is10_properties(), grip="hand", hand_mass_kg=0.0)


def test_hand_mass_has_no_effect_at_the_centre_of_percussion_about_the_grip():
    p = is10_properties()
    x_cop = p.cg_from_butt_m + p.inertia_cg_kg_m2 / (p.mass_kg * (p.cg_from_butt_m - p.grip_axis_from_butt_m))
    for y in (0.0, 0.05):
        assert reduced_mass_of(p, x_cop, y, grip="hand", hand_mass_kg=1.0) == pytest.approx(
            reduced_mass_of(p, x_cop, y), rel=1e-12)
