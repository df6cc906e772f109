"""The residual flexibility of the left-out modes at added masses (impact.whatif.residual).

Truths: the free-free uniform rod and beam, whose left-out modes are known in closed form
(Meirovitch, Fundamentals of Vibrations, ch. 8), and the finite-element racket truths of
sample_data and their variants (tests/support/whatif_truth.py), whose residual flexibility
is the sum over their own modes above the identified band.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from tests.support import whatif_truth as wt

from impact.shapes import shape_field
from impact.whatif import apply_edits
from impact.whatif.residual import residual_flexibility, twist_family
from modalid.data import ModalModel
from modalid.errors import PhysicsWarning

pytestmark = pytest.mark.numerics

L_M = 0.68          # the rod / beam length [m]
MASS_KG = 0.3
INERTIA_KG_M2 = 1.5e-3


def _grid():
    x = np.linspace(0.30, L_M, 9)
    y = np.array([-0.1, -0.05, 0.0, 0.05, 0.1])
    return np.array([(a, b) for a in x for b in y])


def _model(xy, shapes, omega):
    n = len(xy)
    return ModalModel(omega / (2 * np.pi), np.full(len(omega), 0.01), tuple(str(i + 1) for i in range(n)), xy,
                      ("face",) * n, shapes)


def _series(omega_of_n, n_modes, terms=2_000_000):
    """sum_{n > n_modes} 1 / omega_n^2: the first ``terms`` summed, the remainder by its integral from
    n = n_modes + terms + 1/2 (midpoint rule; omega_n grows at least linearly, so it is below 1e-12 of the sum)."""
    n = np.arange(n_modes + 1, n_modes + terms + 1, dtype=float)
    a = n_modes + terms + 0.5
    grid = a * np.geomspace(1.0, 1e9, 200_001)
    g = 1.0 / omega_of_n(grid) ** 2
    return float(np.sum(1.0 / omega_of_n(n) ** 2) + np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(grid)))


def test_uniform_rod_twist_residual_is_exact_at_the_free_end():
    """A uniform free-free rod: theta_n = sqrt(2 / I) cos(n pi x / L), omega_n = n omega_1, so at the end
    every mode has theta^2 = 2 / I and the left-out ones give R = y^2 (2 / I) sum_{n > N} 1 / omega_n^2."""
    xy = _grid()
    w1 = 2 * np.pi * 400.0
    n_modes = 4
    k = np.arange(1, n_modes + 1)
    shapes = xy[:, 1:2] * np.sqrt(2 / INERTIA_KG_M2) * np.cos(np.outer(xy[:, 0] / L_M, k) * np.pi)
    model = _model(xy, shapes, k * w1)
    field = shape_field(model)
    assert twist_family(field, xy).all()
    mass = np.array([[L_M, 0.1]])
    r, r_pts, _ = residual_flexibility(field, xy, k * w1, mass).scaled()
    exact = 0.1 ** 2 * (2 / INERTIA_KG_M2) * _series(lambda n: n * w1, n_modes)
    np.testing.assert_allclose(r[0, 0], exact, rtol=1e-6)
    # between the model points and the mass: the same sum over the identified shapes (symmetric in them)
    at = np.flatnonzero(np.all(np.isclose(xy, mass[0]), axis=1))[0]
    np.testing.assert_allclose(r_pts[at, 0], r[0, 0], rtol=1e-12)


def test_uniform_beam_bending_residual_at_the_free_end():
    """A uniform free-free beam: beta_n L = 4.730, 7.853, ... -> (n + 1/2) pi, phi_n(L)^2 = 4 / M for every
    mode; the estimate continues the top identified mode by (n + 1/2)^2, within 1e-3 of the true tail."""
    xy = _grid()
    roots = np.array([4.730040745, 7.853204624, 10.99560784, 14.13716549])
    beta = roots / L_M

    def raw(b, x):
        s = (np.cosh(b * L_M) - np.cos(b * L_M)) / (np.sinh(b * L_M) - np.sin(b * L_M))
        return np.cosh(b * x) + np.cos(b * x) - s * (np.sinh(b * x) + np.sin(b * x))
    shapes = np.column_stack([raw(b, xy[:, 0]) for b in beta]) / np.sqrt(MASS_KG)    # int phi^2 dx = L
    c = 2 * np.pi * 150.0 / roots[0] ** 2                                           # omega = c (beta L)^2
    omega = c * roots ** 2
    field = shape_field(_model(xy, shapes, omega))
    assert not twist_family(field, xy).any()
    r, _, _ = residual_flexibility(field, xy, omega, [[L_M, 0.0]]).scaled()
    # the true left-out modes: beta_n L = (n + 1/2) pi to 1e-7 from n = 5 (cos cosh = 1)
    exact = (4 / MASS_KG) * _series(lambda n: c * ((n + 0.5) * np.pi) ** 2, len(roots))
    np.testing.assert_allclose(r[0, 0], exact, rtol=1e-3)


@pytest.mark.parametrize("variant", sorted(wt.VARIANTS))
def test_families_and_the_residual_at_3_and_9_oclock_against_the_fe_truth(variant):
    """On racket truths not in sample_data: the twist family is the truth's torsion modes, and the estimated
    residual at tape on the rim at 3 and 9 o'clock is within the factor the error estimate allows (2) of the
    truth's own modes above 2 kHz."""
    folder, changes = wt.VARIANTS[variant]
    spec = wt.spec(folder, **changes)
    tr = wt.solve(spec)
    m = wt.wide_model(folder, tr).modal
    field = shape_field(m)
    kinds = np.array(tr.kind[:m.n_modes]) == "torsion"
    np.testing.assert_array_equal(twist_family(field, m.point_xy_m), kinds)
    xy = np.array([[x, y] for _, x, y in wt.lead_places(folder)["3 and 9 o'clock"]])
    r, _, _ = residual_flexibility(field, m.point_xy_m, 2 * np.pi * m.natural_frequency_hz, xy).scaled()
    truth = wt.residual_truth(spec, xy)
    ratio = np.diag(r) / np.diag(truth)
    assert np.all((ratio > 0.5) & (ratio < 2.0)), (variant, ratio)
    # the twist of the two pieces: the off-diagonal term has the truth's sign (torsion dominates)
    assert np.sign(r[0, 1]) == np.sign(truth[0, 1])


def test_the_residual_halves_the_error_of_tape_at_3_and_9_oclock():
    """15 g of tape at 3 and 9 o'clock on the four variant rackets: with the residual the first five modes
    are at most half as far from the FE truth as without it (the plain SDM's 1.3-1.6 % upper bound)."""
    from impact.whatif.masses import check_masses
    from impact.whatif.sdm import modify
    worst_with, worst_without = 0.0, 0.0
    for folder, changes in wt.VARIANTS.values():
        spec = wt.spec(folder, **changes)
        model = wt.wide_model(folder, wt.solve(spec))
        masses = [(w * 0.015, x, y) for w, x, y in wt.lead_places(folder)["3 and 9 o'clock"]]
        truth = wt.solve(spec, masses)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PhysicsWarning)
            new, _ = apply_edits(model, masses)
        plain = modify(model.modal, model.properties, check_masses(model.properties, masses), warn=False,
                       residual=False)
        worst_with = max(worst_with, np.abs(wt.paired_errors(new.modal, truth)[:, 0]).max())
        worst_without = max(worst_without, np.abs(wt.paired_errors(plain.modal, truth)[:, 0]).max())
    assert worst_without > 0.01
    assert worst_with < 0.5 * worst_without, (worst_with, worst_without)


@pytest.mark.parametrize("case", ["clustered", "three_close", "tiny", "heavy"])
def test_the_residual_only_lowers_the_frequencies_however_small_or_clustered(case):
    """More basis vectors can only lower each ordered eigenvalue (Courant-Fischer): with the residual's
    pseudo-coordinates every new frequency is at most the plain SDM's, also for masses 0.1 mm apart, tiny
    masses and a residual many orders of magnitude smaller (the eigenproblem must stay well conditioned)."""
    from impact.whatif.masses import PointMass
    from impact.whatif.sdm import modify
    from tests.support.whatif_truth import identified_model
    model = identified_model("is10")
    masses = {"clustered": [PointMass(1e-5, 0.5, 0.1), PointMass(1e-5, 0.5, 0.1001)],
              "three_close": [PointMass(1e-4, 0.5, 0.1 + d) for d in (0.0, 0.005, 0.01)],
              "tiny": [PointMass(1e-8, 0.6, -0.05)],
              "heavy": [PointMass(0.0075, 0.5089, 0.1446), PointMass(0.0075, 0.5089, -0.1446)]}[case]
    with_r = modify(model.modal, model.properties, masses, warn=False)
    plain = modify(model.modal, model.properties, masses, warn=False, residual=False)
    f, f0 = with_r.modal.natural_frequency_hz, plain.modal.natural_frequency_hz
    assert np.all(f <= f0 * (1 + 1e-10)), (case, f - f0)        # eigh's rounding: eps x 1e6 (sdm doc)
    # the truncation error (the change when the residual is halved or doubled) is of the size of the
    # change the residual made: about it for a small residual, never many times it
    assert np.all(with_r.truncation_error <= 3 * (f0 - f) / f + 1e-10), (case, with_r.truncation_error, (f0 - f) / f)


def test_the_second_order_term_takes_the_rest_of_the_truncation_away():
    """With the FE truth's own left-out modes as the residual -- R = sum phi phi^T / omega^2 and its second-order
    term R_2 = sum phi phi^T / omega^4 (the residual inertia, the pseudo-coordinates' own mass block) -- 15 g at
    3 and 9 o'clock on the four variants identified to 1 kHz: R alone leaves 0.1-0.3 % (the static correction
    is too stiff), R + R_2 the FE truth's own discretisation (0.01-0.02 %)."""
    from scipy import linalg

    from sample_data import beam_fe
    from sample_data import racket_truth as rt
    from impact.whatif.residual import Residual, Tail
    from impact.whatif.sdm import _solve, modification_basis, shapes_at_points
    band = 1000.0
    worst_r, worst_r2 = 0.0, 0.0
    for folder, changes in wt.VARIANTS.values():
        spec = wt.spec(folder, **changes)
        model = wt.wide_model(folder, wt.solve(spec), "sample", band_hz=band)
        m, props = model.modal, model.properties
        masses = [(w * 0.015, x, y) for w, x, y in wt.lead_places(folder)["3 and 9 o'clock"]]
        xy, mk = np.array([[x, y] for _, x, y in masses]), np.array([a for a, _, _ in masses])
        edges, mu, j, ei, gj, _ = rt._tuned_distributions(spec)
        lb, vb = linalg.eigh(*rt._bending_matrices(edges, mu, ei))
        lt, vt = linalg.eigh(*rt._torsion_matrices(edges, j, gj))
        lam, up_b, up_t = np.concatenate([lb[2:], lt[1:]]), vb[:, 2:], vt[:, 1:]

        def shapes(p):
            return np.hstack([beam_fe.hermite_interp(edges, up_b, p[:, 0]),
                              beam_fe.linear_interp(edges, up_t, p[:, 0]) * p[:, 1:2]])
        up = np.sqrt(lam) > 2 * np.pi * band
        pm, pp, w2 = shapes(xy)[:, up], shapes(m.point_xy_m)[:, up], lam[up]
        z = np.zeros((2, 2))
        truth = wt.solve(spec, masses)
        for second, name in ((z, "R"), ((pm / w2 ** 2) @ pm.T, "R2")):
            res = Residual(Tail((pm / w2) @ pm.T, (pp / w2) @ pm.T, second, 1.0, "exact"),
                           Tail(z, np.zeros((len(pp), 2)), z, 1.0, "none"))
            psi, _, stiffness, own = modification_basis(m, props, xy, shapes_at_points(m, props, xy, warn=False),
                                                        residual=res, mass_kg=mk)
            omega, _ = _solve(psi, mk, 2 * np.pi * m.natural_frequency_hz, m.n_modes, stiffness, own)
            err = float(np.max(np.abs(omega[:5] / (2 * np.pi) / truth.frequency_hz[:5] - 1)))
            if name == "R":
                worst_r = max(worst_r, err)
            else:
                worst_r2 = max(worst_r2, err)
    assert worst_r > 1e-3 and worst_r2 < 3e-4, (worst_r, worst_r2)
