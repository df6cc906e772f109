"""The free rod fitted to the identified twist modes (impact.twist).

Truths: the uniform free-free rod (its elastic flexibility at the end, L / (3 GJ), in closed form), the
finite differences of the fit's own residuals (its Jacobian), rods not of the fit's class (smooth j and
GJ given per element), and the finite-element racket truths of the tests (whatif_truth.VARIANTS), whose
torsion modes above the band are the tail to recover.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy import linalg

from tests.support import whatif_truth as wt

from impact.shapes import shape_field
from impact import twist as R
from impact.whatif.residual import LAW_FACTOR, ROD_FACTOR, family_tail, residual_flexibility, twist_family, twist_rod
from sample_data import beam_fe
from sample_data import racket_truth as rt

pytestmark = pytest.mark.numerics

L_M = 0.685


def _rod(j_of, gj_of):
    edges = np.linspace(0.0, L_M, R.N_ELEMENTS + 1)
    mid = 0.5 * (edges[1:] + edges[:-1])
    return R.rod_of(edges, j_of(mid), gj_of(mid))


def _heavy_head():
    """A rod outside the fit's class: a heavy head (a Gaussian of j) and a smooth step of GJ at the throat."""
    return _rod(lambda x: 2e-3 * (1 + 4 * np.exp(-((x / L_M - 0.78) / 0.12) ** 2)),
                lambda x: 30.0 * (1 + 1.5 / (1 + np.exp(-(x - 0.40) / 0.015))))


def _data(rod, n, rng, n_points=16):
    xy = np.column_stack([rng.uniform(0.42, 0.66, n_points), rng.choice([-1, 1], n_points) * rng.uniform(0.02, 0.12, n_points)])
    return xy, rod.twist(xy[:, 0], slice(0, n)) * xy[:, 1:2]


def test_the_elastic_flexibility_of_a_uniform_rod_is_exact():
    """All the elastic modes of a uniform free rod sum, at its end, to its inertia-relieved flexibility
    L / (3 GJ) (the torque a unit end torque leaves at s is s / L), and its frequencies are n pi c / L to
    the linear elements' (n pi h / L)^2 / 24 (the flexibility to their O(h^2): the mean rotation that the
    modes are orthogonal to is taken over the interpolated twist)."""
    j, gj = 1.7e-3, 45.0
    rod = _rod(lambda x: np.full_like(x, j), lambda x: np.full_like(x, gj))
    theta = rod.twist([L_M])[0]
    np.testing.assert_allclose(np.sum(theta ** 2 / rod.omega_rad_s ** 2), L_M / (3 * gj), rtol=0.5 / R.N_ELEMENTS ** 2)
    n = np.arange(1, 5)
    exact = n * np.pi / L_M * np.sqrt(gj / j)
    h = L_M / R.N_ELEMENTS
    assert np.all(np.abs(rod.omega_rad_s[:4] / exact - 1) < 1.05 * (n * np.pi * h / L_M) ** 2 / 24)


def test_the_jacobian_is_the_derivative_of_the_residuals():
    rng = np.random.default_rng(3)
    rod = _heavy_head()
    xy, phi = _data(rod, 4, rng)
    prob = R._Problem(L_M, 1.2e-3, rod.omega_rad_s[:4], xy, phi)
    p = np.concatenate([np.log(2e-3) + 0.3 * rng.standard_normal(R.KNOTS), np.log(40.0) + 0.3 * rng.standard_normal(R.KNOTS)])
    for m in (1, 4):
        jac = prob.jacobian(p, m)
        num = np.column_stack([(prob.residuals(p + h, m) - prob.residuals(p - h, m)) / 2e-6
                               for h in 1e-6 * np.eye(p.size)])
        np.testing.assert_allclose(jac, num, atol=1e-5 * np.abs(num).max())     # central differences' error


@pytest.mark.parametrize("n", [2, 3, 5])
def test_the_fit_recovers_the_tail_of_a_rod_outside_its_class(n):
    """From its first n modes at 16 points of the head and its I_GX: the frequencies within 0.5 %, and the
    tail above them at the head's centre within 5 %, its second-order term too (measured: 0.4-3.4 % and
    1.4-2.6 %; the uniform rod of the first frequency, the fit's start, is 2.2-2.6 times off)."""
    rng = np.random.default_rng(n)
    rod = _heavy_head()
    xy, phi = _data(rod, n, rng)
    inertia = float(np.sum(rod.inertia_kg_m * np.diff(rod.edges_m)))
    fit = R.fit_rod(L_M, inertia, rod.omega_rad_s[:n], xy, phi)
    assert fit.ok and fit.frequency_misfit < 5e-3, fit
    at = np.array([[0.55, 0.1]])
    true = float(((rod.twist(at[:, 0], slice(n, None)) * 0.1) ** 2 / rod.omega_rad_s[n:] ** 2).sum())
    assert fit.tail(at, at)[0, 0] == pytest.approx(true, rel=0.05)
    # the second-order term: the same modes over omega^4
    true_2 = float(((rod.twist(at[:, 0], slice(n, None)) * 0.1) ** 2 / rod.omega_rad_s[n:] ** 4).sum())
    assert fit.tail(at, at, order=2)[0, 0] == pytest.approx(true_2, rel=0.05)
    uniform = _rod(lambda x: np.full_like(x, inertia / L_M),
                   lambda x: np.full_like(x, inertia / L_M * (rod.omega_rad_s[0] * L_M / np.pi) ** 2))
    start = float(((uniform.twist(at[:, 0], slice(n, None)) * 0.1) ** 2 / uniform.omega_rad_s[n:] ** 2).sum())
    assert start / true > 2.0


def test_a_missed_mode_fails_the_fit_and_the_law_takes_over():
    """An identification that missed the rod's second mode (here simply dropped: it is not nil at the points):
    the first, third and fourth cannot be a rod's first three, so the fit is refused and residual_flexibility
    takes the twist tail from the law."""
    rng = np.random.default_rng(7)
    rod = _heavy_head()
    xy, phi = _data(rod, 4, rng)
    keep = [0, 2, 3]
    inertia = float(np.sum(rod.inertia_kg_m * np.diff(rod.edges_m)))
    fit = R.fit_rod(L_M, inertia, rod.omega_rad_s[keep], xy, phi[:, keep])
    assert not fit.ok and fit.frequency_misfit > R.FREQUENCY_FIT_TOL
    from impact.shapes import ShapeField
    from modalid.data import ModalModel
    pts = np.vstack([xy, xy * [1, -1]])
    model = ModalModel(rod.omega_rad_s[keep] / (2 * np.pi), np.full(3, 0.01), tuple(str(i) for i in range(len(pts))),
                       pts, ("face",) * len(pts), np.vstack([phi[:, keep], -phi[:, keep]]))
    field = ShapeField(model.point_xy_m, model.mode_shape, model.face_mask)
    res = residual_flexibility(field, pts, rod.omega_rad_s[keep], [[0.55, 0.1]], rod=fit)
    assert res.twist.source == "law" and res.twist.factor == LAW_FACTOR and res.rod is fit


def test_two_twist_modes_at_one_frequency_take_the_law():
    """A model with two twist modes at one frequency (a file can hold it): no rod has them, so no fit -- and
    no error: the what-if runs on the law (fit_rod itself refuses the frequencies)."""
    import dataclasses
    import warnings

    from impact.whatif import apply_edits
    model = wt.identified_model("is10")
    m = model.modal
    tw = twist_family(shape_field(m), m.point_xy_m)
    f = m.natural_frequency_hz.copy()
    f[np.flatnonzero(tw)] = f[np.flatnonzero(tw)].mean()
    same = model.replace(modal=dataclasses.replace(m, natural_frequency_hz=f))
    assert twist_rod(same.modal, model.properties, tw) is None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        new, report = apply_edits(same, [(0.005, 0.5089, 0.1446), (0.005, 0.5089, -0.1446)])
    assert report.modification.twist_tail == "law" and np.all(np.isfinite(new.modal.natural_frequency_hz))


def test_fit_rod_refuses_what_it_cannot_fit():
    rod = _heavy_head()
    xy, phi = _data(rod, 3, np.random.default_rng(1))
    w = rod.omega_rad_s[:3]
    for args, words in (((w[:0], xy, phi[:, :0]), "0 frequencies"), ((w[::-1], xy, phi[:, ::-1]), "ascending"),
                        ((w, xy, 0 * phi), "not all zero"), ((w, xy, phi[:, :2]), "3 frequencies and 2 shapes")):
        with pytest.raises(ValueError, match=words):
            R.fit_rod(L_M, 1e-3, *args)


def test_the_fit_is_cached_by_the_models_content():
    """A what-if builds its modification three times: the fit is made once, and a model whose shapes differ
    (a refit, another racket) gets its own."""
    import dataclasses
    model = wt.wide_model("is10", wt.truth("is10"), "sample", band_hz=1000.0)
    m = model.modal
    tw = twist_family(shape_field(m), m.point_xy_m)
    first = twist_rod(m, model.properties, tw)
    assert twist_rod(dataclasses.replace(m), model.properties, tw) is first
    other = dataclasses.replace(m, mode_shape=m.mode_shape * 1.01)
    again = twist_rod(other, model.properties, tw)
    assert again is not first and again.ok
    assert again.tail([[0.5, 0.1]], [[0.5, 0.1]]) != pytest.approx(first.tail([[0.5, 0.1]], [[0.5, 0.1]]), rel=1e-3)


@pytest.mark.parametrize("band", [1000.0, 1400.0, 2000.0])
def test_the_twist_tail_at_3_and_9_oclock_against_the_fe_truth(band):
    """On the four racket truths not in sample_data, identified to 1-2 kHz at the sample campaigns' points:
    the fit is used, and its tail at tape on the rim at 3 and 9 o'clock is within 1.3 of the truth's own
    torsion modes above the band (0.88-1.25 measured; ROD_FACTOR, 1.5, leaves room for an error of I_GX),
    where the law is 0.6-1.6 off."""
    worst_rod, worst_law = 1.0, 1.0
    for name, (folder, changes) in wt.VARIANTS.items():
        spec = wt.spec(folder, **changes)
        model = wt.wide_model(folder, wt.solve(spec), "sample", band_hz=band)
        m, props = model.modal, model.properties
        field = shape_field(m)
        tw = twist_family(field, m.point_xy_m)
        fit = twist_rod(m, props, tw)
        assert fit is not None and fit.ok, (name, fit)
        xy = np.array([[x, y] for _, x, y in wt.lead_places(folder)["3 and 9 o'clock"]])
        edges, _, j, _, gj, _ = rt._tuned_distributions(spec)
        lam, vec = linalg.eigh(*rt._torsion_matrices(edges, j, gj))
        lam, vec = lam[1:], vec[:, 1:]                                   # the rigid rotation
        up = np.sqrt(lam) > 2 * np.pi * band
        w = beam_fe.linear_interp(edges, vec[:, up], xy[:, 0]) * xy[:, 1:2]
        truth = (w / lam[up]) @ w.T
        res = residual_flexibility(field, m.point_xy_m, 2 * np.pi * m.natural_frequency_hz, xy, twist=tw, rod=fit)
        assert res.twist.source == "rod" and res.twist.factor == ROD_FACTOR
        ratio = np.diag(res.twist.masses_m_per_n) / np.diag(truth)
        phi = field(xy)
        law = np.diag((phi * np.where(tw, family_tail(2 * np.pi * m.natural_frequency_hz, tw), 0.0)) @ phi.T)
        worst_rod = max(worst_rod, float(np.max(np.maximum(ratio, 1 / ratio))))
        worst_law = max(worst_law, float(np.max(np.maximum(law / np.diag(truth), np.diag(truth) / law))))
        # the two pieces twist against each other: the cross term is the negative of the diagonal
        np.testing.assert_allclose(res.twist.masses_m_per_n[0, 1], -res.twist.masses_m_per_n[0, 0], rtol=0.02)
    assert worst_rod < 1.3 < ROD_FACTOR, worst_rod
    assert worst_law < LAW_FACTOR and worst_law > worst_rod, (worst_law, worst_rod)


def test_the_rods_matrices_and_interpolation_are_the_fe_truths():
    """impact cannot import sample_data (the truth is kept apart from the toolkit), so the rod's linear elements
    are written twice: they must be the same matrices, and the same interpolation between the nodes."""
    rng = np.random.default_rng(5)
    edges = np.sort(np.concatenate([[0.0, L_M], rng.uniform(0.0, L_M, 20)]))
    j, gj = rng.uniform(1e-4, 1e-2, 21), rng.uniform(10.0, 100.0, 21)
    for ours, theirs in zip(R.rod_matrices(edges, j, gj), beam_fe.torsion_matrices(edges, j, gj)):
        np.testing.assert_allclose(ours, theirs, rtol=1e-13, atol=1e-13 * np.abs(theirs).max())
    vec = rng.standard_normal((edges.size, 3))
    x = rng.uniform(0.0, L_M, 50)
    np.testing.assert_allclose(R._interpolation(edges, x) @ vec, beam_fe.linear_interp(edges, vec, x), rtol=1e-12,
                               atol=1e-14)


def test_the_fit_survives_what_no_rod_can_be():
    """Four twist frequencies within 2 Hz of each other (random shapes, a reviewer's seeded search): a long step
    of the fit made the rod's mass matrix indefinite and raised LinAlgError; such a step is refused, and the fit
    ends refused, with a finite answer.  Likewise a 50 m 'racket'."""
    rng = np.random.default_rng(1)
    for trial in range(34):                       # the draws of the search, up to its failing case (trial 33)
        n, npts = int(rng.integers(1, 9)), int(rng.integers(2, 30))
        length, inertia = float(rng.choice([0.3, 0.686, 2.0, 50.0])), float(10 ** rng.uniform(-6, -1))
        kind = trial % 4
        if kind == 0:
            f = np.unique(np.sort(10 ** rng.uniform(1, 4.5, n)))
        elif kind == 1:
            f = 200 + np.cumsum(10 ** rng.uniform(-3, 0, n))
        elif kind == 2:
            f = np.unique(np.sort(10 ** rng.uniform(0, 6, n)))
        else:
            f = 100 * np.arange(1, n + 1) ** 2.0
        x = rng.uniform(-0.2 * length, 1.2 * length, npts) if kind != 3 else np.full(npts, 0.5 * length)
        y = rng.choice([-1, 1], npts) * rng.uniform(0.011, 0.15, npts)
        phi = rng.normal(size=(npts, f.size)) * 10 ** rng.uniform(-3, 3)
    assert np.ptp(f) < 2.0 and f.size == 4
    fit = R.fit_rod(length, inertia, 2 * np.pi * f, np.column_stack([x, y]), phi)
    assert not fit.ok and np.all(np.isfinite(fit.rod.omega_rad_s))
    rod = _heavy_head()
    xy, phi = _data(rod, 3, np.random.default_rng(2))
    fit = R.fit_rod(50.0, 1e-3, rod.omega_rad_s[:3], xy, phi)
    assert np.all(np.isfinite(fit.rod.omega_rad_s)) and np.isfinite(fit.frequency_misfit)
