"""The time domain on the string bed's dynamic law, against independent truths.

The truths are hysteresis laws of tests/support/dynamic_truth.py (not the toolkit's law
family), integrated by scipy's solve_ivp: COR tests on the clamped bed, and
rebound tests on a free racket at rest (rigid body + two modes).  The dynamic
law is fitted to the COR tests only; the racket's modes are the true ones.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from impact import massprops
from impact.conditions import Conditions
from impact.timedomain.beam import beam_modal_model
from impact.timedomain.contact import clamped_impacts_of
from impact.timedomain.predict import predict_timedomain
from impact.vibration import face_shapes
from modalid.data import RacketModel
from modalid.errors import PhysicsWarning
from modalid.stringbed.dynamic import fit_dynamic_law

from tests.support.impact_models import default_stringbed, is10_properties  # noqa: E402

from tests.support import dynamic_truth as dt  # noqa: E402

SPEEDS = np.linspace(15.0, 35.0, 10)
DAMPING = "auto"


def _model(truth, seed):
    props = is10_properties()
    modal = beam_modal_model(props, 150.0, n_modes=2, damping_ratio=0.01)
    c = dt.cor_tests(truth, SPEEDS, e_noise=0.002, tc_noise_relative=0.004, seed=seed)
    fit = fit_dynamic_law(c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"], c["contact_time_s"], dt.M_BALL,
                          damping=DAMPING)
    e_mean = float(np.mean(c["rebound_speed_m_per_s"] / c["inbound_speed_m_per_s"]))
    sb = default_stringbed(e_bg_intercept=e_mean, speed_min_m_per_s=15.0, speed_max_m_per_s=35.0,
                           dynamic=fit.law)
    return RacketModel(name="truth", properties=props, modal=modal, stringbed=sb), c, fit


@pytest.mark.parametrize("truth,speeds", [(dt.HuntCrossleyPower(), (15.0, 30.0)), (dt.KelvinVoigt(), (15.0, 30.0)),
                                          (dt.Series(c_b=0.05), (25.0,))],   # the stiff series truth is slow
                         ids=["hunt_crossley_power", "kelvin_voigt", "ball_and_strings_in_series"])
def test_rebound_power_within_001_rms_of_an_independent_truth(truth, speeds):
    model, c, fit = _model(truth, seed=3)
    # every clamped test reproduced by the integrated law: Tc within 3 %, e_BG within 0.01 (of the truth)
    ci = clamped_impacts_of(model, SPEEDS)
    assert np.max(np.abs(ci["contact_time_s"] / c["tc_true"] - 1)) < 0.03
    assert np.max(np.abs(ci["cor"] - c["e_true"])) < 0.01
    props = model.properties
    xc, a, b = props.head_center_from_butt_m, props.head_semi_axis_long_m, props.head_semi_axis_cross_m
    xy = np.array([[xc - 0.6 * a, 0.0], [xc - 0.3 * a, 0.0], [xc, 0.0], [xc + 0.3 * a, 0.0], [xc + 0.6 * a, 0.0],
                   [xc, 0.5 * b], [xc + 0.3 * a, -0.4 * b]])
    body = massprops.rigid_body(props, "free", 0.0)
    phi = face_shapes(model.modal)(xy)
    for speed in speeds:
        truth_e = np.array([dt.free_racket_rebound(truth, speed, body.mass_kg, body.inertia_cg_kg_m2,
                                                   body.inertia_long_axis_kg_m2, x - body.cg_from_butt_m, y,
                                                   model.modal.natural_frequency_hz, model.modal.damping_ratio,
                                                   phi[i])[0] for i, (x, y) in enumerate(xy)])
        p = predict_timedomain(model, xy, Conditions(ball_speed_m_per_s=speed, racket_speed_m_per_s=0.0))
        diff = p["rebound_power"] - truth_e
        assert math.sqrt(float(np.mean(diff ** 2))) < 0.01, diff
        # the energy ledger: what the ball lost went into the bed and the frame, nothing created
        inter = p.intermediate
        assert np.all(inter["energy_out_j"] <= inter["energy_in_j"] * (1 + 1e-9))
        lost = inter["energy_in_j"] - inter["energy_out_j"]
        np.testing.assert_allclose(lost, p["string_bed_energy_j"] + inter["modal_damping_energy_j"],
                                   rtol=1e-5, atol=1e-9 * float(np.max(inter["energy_in_j"])))
        np.testing.assert_allclose(inter["frame_energy_j"],
                                   p["vibration_energy_j"] + inter["modal_damping_energy_j"], rtol=1e-12)


def test_kelvin_voigt_law_lets_go_of_the_ball_with_strain_left():
    """A dashpot makes the force vanish before x does: the bed keeps strain energy, counted as its loss."""
    model, c, fit = _model(dt.KelvinVoigt(), seed=4)
    assert fit.law.damping_law in ("kelvin_voigt", "power")
    p = predict_timedomain(model, [[model.properties.head_center_from_butt_m, 0.0]],
                           Conditions(ball_speed_m_per_s=25.0, racket_speed_m_per_s=0.0))
    assert p.intermediate["string_bed_residual_energy_j"][0] > 0
    np.testing.assert_allclose(p["string_bed_energy_j"], p.intermediate["string_bed_hysteresis_energy_j"]
                               + p.intermediate["string_bed_residual_energy_j"], rtol=1e-12)


def test_model_without_dynamic_law_warns_and_runs_on_its_elastic_law():
    props = is10_properties()
    model = RacketModel(name="old", properties=props, stringbed=default_stringbed())
    with pytest.warns(PhysicsWarning, match="has no dynamic law.*elastic \\(Kawazoe\\) law"):
        p = predict_timedomain(model, [[props.head_center_from_butt_m, 0.0]], Conditions(ball_speed_m_per_s=20.0))
    assert np.isfinite(p["rebound_power"][0])


def test_dynamic_law_shortens_the_integrated_contact_time_to_the_tests():
    """The seed-relation law integrated lasts much longer than the tests; the dynamic law does not."""
    model, c, fit = _model(dt.HuntCrossleyExp(), seed=5)
    old = dataclasses.replace(model, stringbed=dataclasses.replace(model.stringbed, dynamic=None))
    new_tc = clamped_impacts_of(model, SPEEDS)["contact_time_s"]
    np.testing.assert_allclose(new_tc, c["tc_true"], rtol=0.03)
    old_tc = clamped_impacts_of(old, SPEEDS)["contact_time_s"]
    assert not np.allclose(old_tc, c["tc_true"], rtol=0.1)


def test_energy_created_is_refused():
    from impact.timedomain.predict import _check_energy
    from modalid.errors import ValidationError
    _check_energy(np.array([1.0, 1.0]), np.array([0.9, 1.0 + 1e-9]), np.array([True, True]))
    with pytest.raises(ValidationError, match="time-domain impact 1: the integration created energy"):
        _check_energy(np.array([1.0, 1.0]), np.array([0.9, 1.001]), np.array([True, True]))
