"""The estimated error of the mode shapes between the measured points (impact.shape_error).

Truth: the sample rackets' finite-element shapes (sample_data/racket_truth.py), known
everywhere on the face, interpolated from the 16 face points of their campaigns.
"""
from __future__ import annotations

import tomllib

import numpy as np
import pytest

from impact.points import face_grid
from impact.shape_error import interpolation_sigma, perturbations
from impact.vibration import FaceShapes
from modalid.model.properties import properties_from_mapping





@pytest.fixture(scope="module")
def truths():
    from sample_data import generate as gen, racket_truth as rt
    out = {}
    for folder in ("is10", "tsl", "eos120a", "wood"):
        props = tomllib.loads(gen.PROPERTIES[folder])
        truth = rt.solve_truth(gen.spec_of(folder, props))
        ids, xy, region = gen.make_points(props)
        P = xy[np.array([r == "face" for r in region])]
        lo, hi = gen.RACKETS[folder]["band_hz"]
        keep = (truth.frequency_hz >= lo) & (truth.frequency_hz <= hi)
        grid = face_grid(properties_from_mapping(props), 0.01)
        out[folder] = (P, truth.mode_shapes(P[:, 0], P[:, 1])[:, keep], grid,
                       truth.mode_shapes(grid[:, 0], grid[:, 1])[:, keep])
    return out


@pytest.mark.parametrize("folder", ("is10", "tsl", "eos120a", "wood"))
def test_sigma_is_the_size_of_the_true_interpolation_error(truths, folder):
    """Over a 1 cm face grid the RMS of the true error is 0.5-1.6 times the RMS of sigma for every mode,
    and the true error lies within 2 sigma at >= 85 % of the grid points (docs/uncertainty.rst)."""
    P, phiP, grid, phiG = truths[folder]
    err = FaceShapes(P, phiP)(grid) - phiG
    sig = interpolation_sigma(P, phiP, grid)
    ratio = np.sqrt((err ** 2).mean(0)) / np.sqrt((sig ** 2).mean(0))
    assert np.all((ratio > 0.5) & (ratio < 1.6)), ratio
    assert np.all((np.abs(err) <= 2 * sig).mean(0) >= 0.85)


def test_sigma_vanishes_at_the_measured_points_and_without_enough_of_them(truths):
    P, phiP, _, _ = truths["is10"]
    np.testing.assert_array_equal(interpolation_sigma(P, phiP, P), 0.0)
    assert np.all(interpolation_sigma(P, phiP, P + [0.01, 0.0]) > 0)
    np.testing.assert_array_equal(interpolation_sigma(P[:3], phiP[:3], P), 0.0)


def test_perturbations_are_repeatable_normal_draws_of_sigma():
    sig = np.array([[0.0, 1.0], [2.0, 0.5]])
    a, b = perturbations(sig, 4000), perturbations(sig, 4000)
    np.testing.assert_array_equal(a, b)
    assert np.all(a[:, 0, 0] == 0)
    np.testing.assert_allclose(a.std(axis=0), sig, rtol=0.05)     # 4000 draws: the std to ~1.1 %


def test_replica_intervals_widen_between_the_points_only():
    """With replicas all equal to the nominal model the intervals are the nominal value at the measured face
    points and open up between them."""
    from impact.conditions import Conditions
    from impact.analysis.uncertainty import predict_replicas
    from tests.support.impact_models import default_stringbed, is10_properties, modal_from_fields
    from modalid.data import RacketModel
    from modalid.data.replicas import ModalReplicas
    props = is10_properties()
    xc = props.head_center_from_butt_m
    fields = [lambda x, y: np.cos(12.0 * (x - xc)) + 0.3, lambda x, y: 8.0 * y * (x - xc + 0.2)]
    modal = modal_from_fields(props, np.array([180.0, 420.0]), fields)
    R = 30
    reps = ModalReplicas(np.repeat(modal.natural_frequency_hz[None], R, 0), np.repeat(modal.damping_ratio[None], R, 0),
                         np.repeat(np.asarray(modal.mode_shape)[None], R, 0), np.ones((R, 2), bool), np.ones((R, 2)),
                         modal.natural_frequency_hz, modal.damping_ratio)
    model = RacketModel(name="t", properties=props, modal=modal, stringbed=default_stringbed(), modal_replicas=reps)
    face = modal.point_xy_m[modal.face_mask]
    between = 0.5 * (face[:-1] + face[1:])
    rp = predict_replicas(model, np.vstack([face, between]), Conditions())
    assert any("interpolated between the measured points" in n for n in rp.notes)
    e = rp.columns["rebound_power"]
    n = len(face)
    assert np.ptp(e[:, :n], axis=0).max() < 1e-12
    assert np.median(np.ptp(e[:, n:], axis=0)) > 1e-4


def test_smooth_perturbations_have_unit_variance_and_neighbours_err_together(truths):
    P, _, grid, _ = truths["is10"]
    sig = np.ones((len(grid), 1))
    a = perturbations(sig, 3000, grid, P)
    np.testing.assert_allclose(a.std(axis=0), 1.0, rtol=0.06)          # 3000 draws: ~1.3 % per point
    near = np.argsort(np.hypot(*(grid - grid[0]).T))[1]                 # the grid point next to grid[0]
    assert np.corrcoef(a[:, 0, 0], a[:, near, 0])[0, 1] > 0.9
    far = int(np.argmax(np.hypot(*(grid - grid[0]).T)))
    assert abs(np.corrcoef(a[:, 0, 0], a[:, far, 0])[0, 1]) < 0.2


def test_perturbations_stay_finite_far_from_a_compact_set_of_points():
    """A 5 x 5 cluster of points 5 mm apart: Gaussian weights 0.3 m away underflow unless shifted."""
    g = np.linspace(0.0, 0.02, 5)
    P = np.array([[x, y] for x in g for y in g]) + [0.45, 0.0]
    q = np.array([[0.15, 0.0], [0.75, 0.1], [0.46, 0.01]])
    a = perturbations(np.ones((3, 2)), 10, q, P)
    assert np.all(np.isfinite(a))
    np.testing.assert_array_equal(perturbations(np.zeros((3, 2)), 10, q, P), 0.0)


@pytest.mark.parametrize("folder", ("is10", "tsl", "eos120a", "wood"))
def test_the_field_sigma_beside_the_throat_is_the_heads_not_the_shafts(folder):
    """Off the long axis in the lower head, beside the throat (5:30 o'clock, 1 cm inside the frame's centre
    line, 30-39 mm from the sample campaign's nearest point), the shapes come from the spline through the
    head's points, whose twist the shaft's points (on the axis, where every twist mode is nil) say nothing
    about: every mode's sigma is positive there -- it was zero for the twist modes, calibrated on the shaft --
    and the true error of the first five modes is within 2.5 sigma (1.3-2.1 measured)."""
    from impact.shape_error import field_sigma
    from impact.shapes import shape_field
    from tests.support import whatif_truth as wt
    tr = wt.truth(folder)
    m = wt.wide_model(folder, tr, "sample").modal
    xc, af, bf, _, _ = wt.frame_geometry(folder)
    t = np.radians(165.0)
    q = np.array([[xc + (af - 0.01) * np.cos(t), (bf - 0.01) * np.sin(t)]])
    sig = field_sigma(m.point_xy_m, m.mode_shape, m.face_mask, q)[0]
    assert np.all(sig > 0), sig
    err = np.abs(shape_field(m)(q) - tr.mode_shapes(q[:, 0], q[:, 1])[:, tr.frequency_hz < wt.WIDE_BAND_HZ])[0]
    assert np.all(err[:5] <= 2.5 * sig[:5]), err[:5] / sig[:5]
