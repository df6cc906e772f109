"""The sample lab campaigns: their physical truth and the committed files.

Checks the FE truth against analytic results (free-free beam and bar, with and
without point masses, the exact rigid-body change and the first-order shift of
a small mass), the fitted mass distribution against Table 1, the tuned
frequencies against Table 2, the mode shapes of real rackets (a node of mode 1
in the handle and one near the string centre, the head stiffer than the shaft),
the one ball + strings law (a linear spring's closed form, continuity, e_BG,
contact times and forces in the literature's ranges, the two-body reduction of a
rigid free racket, energy never created, convergence in the time step), the
consistency of the committed files (truth.json, points, campaign.toml, size), and
that regenerating sample_data/ reproduces the committed files (the four rackets'
hammer tests, COR and rebound tests are re-synthesised: the slowest test).

Tolerances come from the numerics, never from bytes: the truth's frequencies are
tuned by a root solve whose result moves by a few 1e-9 relative with the CPU's BLAS
kernels (seen: 205.0000011 vs 205.00000058 Hz), so the truth is compared at 1e-6;
regenerated files are compared by their decoded values: a CSV cell within one unit
of its last written digit, a UFF record within 2e-5 of its peak (a frequency moved
by 3e-9 drifts in phase by 2 pi f T df/f = 1.1e-5 rad at 2.3 kHz over the 0.25 s
record; seen: 1.0e-6 of the peak, 7 levels of the 24-bit converter, under
OPENBLAS_CORETYPE=Prescott), TOML and JSON numbers at 1e-6 relative.
"""
from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

SAMPLE = Path(__file__).resolve().parents[1] / "sample_data"
RACKETS = ("is10", "tsl", "eos120a", "wood")
TABLE2_HZ = {"is10": (205, 400, 493, 532), "tsl": (200, 474, 557, 581), "eos120a": (137, 322, 391, 605)}
TABLE1_REDUCED_MASS_KG = {"is10": 0.179, "tsl": 0.152, "eos120a": 0.206}
TRUTH_RTOL = 1e-6      # the tuned eigen-solution moves by ~3e-9 relative across BLAS kernels
from sample_data.compare import difference  # noqa: E402  (the tolerances: sample_data/compare.py)



from sample_data import generate as gen  # noqa: E402
from sample_data import racket_truth as rt  # noqa: E402

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics


@pytest.fixture(scope="module")
def truths():
    return {f: rt.solve_truth(gen.spec_of(f, tomllib.loads(gen.PROPERTIES[f]))) for f in RACKETS}


# ----------------------------------------------------------------------------- FE against analytic

def test_uniform_free_free_beam_matches_euler_bernoulli():
    L, mu, EI = 0.7, 0.35, 150.0
    edges = np.linspace(0, L, 57)
    K, M = rt._bending_matrices(edges, np.full(56, mu), np.full(56, EI))
    f, vec = rt._eig(K, M, 2)
    beta_l = np.array([4.730041, 7.853205, 10.995608])
    exact = beta_l ** 2 * math.sqrt(EI / (mu * L ** 4)) / (2 * math.pi)
    np.testing.assert_allclose(f[:3], exact, rtol=2e-4)
    np.testing.assert_allclose(vec[:, :3].T @ M @ vec[:, :3], np.eye(3), atol=1e-9)   # mass-normalised


def test_uniform_free_free_bar_torsion():
    L, j, GJ = 0.7, 3e-3, 120.0
    edges = np.linspace(0, L, 57)
    K, M = rt._torsion_matrices(edges, np.full(56, j), np.full(56, GJ))
    f, _ = rt._eig(K, M, 1)
    exact = np.arange(1, 3) * math.sqrt(GJ / j) / (2 * L)
    np.testing.assert_allclose(f[:2], exact, rtol=1e-3)


def _free_free_tip_mass_roots(ratio, n):
    """First n roots lambda = beta L of a uniform free-free beam with a tip mass ratio r = M_t/(mu L).

    w = A (cosh + cos) + B (sinh + sin) meets w'' = w''' = 0 at x = 0; at x = L,
    w''(L) = 0 and EI w'''(L) = -omega^2 M_t w(L) (the mass's inertia is the end
    shear), with omega^2 = EI beta^4 / mu.  The 2 x 2 determinant of (A, B) is zero.
    """
    from scipy.optimize import brentq

    def det(lam):
        ch, sh, c, s = math.cosh(lam), math.sinh(lam), math.cos(lam), math.sin(lam)
        a11, a12 = ch - c, sh - s
        a21 = (sh + s) + ratio * lam * (ch + c)
        a22 = (ch - c) + ratio * lam * (sh + s)
        return (a11 * a22 - a12 * a21) / ch ** 2

    grid = np.linspace(0.5, 4 * n + 4, 4000)
    vals = [det(g) for g in grid]
    roots = [brentq(det, a, b) for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]) if fa * fb < 0]
    return np.array(roots[:n])


def test_point_mass_on_a_uniform_free_free_beam_matches_the_frequency_equation():
    L, mu, EI, m_tip = 0.7, 0.35, 150.0, 0.05
    edges = np.linspace(0, L, 57)
    K, M = rt._bending_matrices(edges, np.full(56, mu), np.full(56, EI))
    dM, _, C = rt._point_mass_matrices(edges, [(m_tip, L, 0.0)])
    assert not np.any(C)                      # on the axis: no coupling with twist
    f, vec = rt._eig(K, M + dM, 2)
    lam = _free_free_tip_mass_roots(m_tip / (mu * L), 3)
    exact = lam ** 2 * math.sqrt(EI / (mu * L ** 4)) / (2 * math.pi)
    np.testing.assert_allclose(f[:3], exact, rtol=3e-4)
    # the mass lowers every frequency against the bare beam (4.730, 7.853, 10.996)
    assert np.all(lam < np.array([4.730041, 7.853205, 10.995608]))


def test_point_mass_pair_on_a_uniform_bar_matches_the_torsion_frequency_equation():
    """Masses m at (L, +-y): tip inertia J = 2 m y^2; theta = cos(k x), tan(kL) = -(J/(j L)) kL."""
    from scipy.optimize import brentq
    L, j, GJ, m, y = 0.7, 3e-3, 120.0, 0.02, 0.12
    edges = np.linspace(0, L, 57)
    K, M = rt._torsion_matrices(edges, np.full(56, j), np.full(56, GJ))
    _, dM, C = rt._point_mass_matrices(edges, [(m, L, y), (m, L, -y)])
    assert np.allclose(C, 0.0, atol=1e-15)    # the pair's couplings cancel
    f, _ = rt._eig(K, M + dM, 1)
    r = 2 * m * y * y / (j * L)
    lam = [brentq(lambda t: math.sin(t) + r * t * math.cos(t), (n - 0.5) * math.pi + 1e-9, n * math.pi)
           for n in (1, 2)]
    exact = np.array(lam) * math.sqrt(GJ / j) / (2 * math.pi * L)
    np.testing.assert_allclose(f[:2], exact, rtol=1e-3)


def test_point_masses_change_the_rigid_body_exactly(truths):
    t0 = truths["is10"]
    s = t0.spec
    pms = [(0.004, 0.69, 0.0), (0.003, 0.55, 0.14), (0.003, 0.55, -0.14), (0.010, 0.02, 0.0)]
    t = rt.solve_truth(s, point_masses=pms)
    m_add = sum(p[0] for p in pms)
    M = s.mass_kg + m_add
    xg = (s.mass_kg * s.cg_from_butt_m + sum(m * x for m, x, _ in pms)) / M
    igy = s.inertia_cg_kg_m2 + s.mass_kg * (s.cg_from_butt_m - xg) ** 2 + sum(m * (x - xg) ** 2 for m, x, _ in pms)
    igx = s.inertia_long_axis_kg_m2 + sum(m * y * y for m, _, y in pms)
    rb = t.rigid_body
    assert math.isclose(rb["mass_kg"], M, rel_tol=1e-12)
    assert math.isclose(rb["cg_from_butt_m"], xg, rel_tol=1e-12)
    assert abs(rb["cg_y_m"]) < 1e-15 and abs(rb["product_of_inertia_kg_m2"]) < 1e-15
    assert math.isclose(rb["inertia_cg_kg_m2"], igy, rel_tol=1e-12)
    assert math.isclose(rb["inertia_long_axis_kg_m2"], igx, rel_tol=1e-12)
    # the FE mass matrix holds the same rigid body: kinetic energy of w = 1, x - x_G, y
    edges = t.node_x_m
    _, Mb = rt._bending_matrices(edges, t.line_mass_kg_per_m, t.bending_stiffness_n_m2)
    _, Mt = rt._torsion_matrices(edges, t.polar_inertia_kg_m, t.torsion_stiffness_n_m2)
    dMb, dMt, _ = rt._point_mass_matrices(edges, pms)
    one = np.zeros(Mb.shape[0])
    one[0::2] = 1.0
    pitch = np.zeros(Mb.shape[0])
    pitch[0::2], pitch[1::2] = edges - xg, 1.0
    roll = np.ones(Mt.shape[0])
    assert math.isclose(one @ (Mb + dMb) @ one, M, rel_tol=1e-10)
    assert math.isclose(pitch @ (Mb + dMb) @ pitch, igy, rel_tol=1e-10)
    assert math.isclose(roll @ (Mt + dMt) @ roll, igx, rel_tol=1e-10)
    # reduced mass: 1/M_r = 1/M + (x - x_G)^2/I_GY + y^2/I_GX with the new rigid body
    x, y = np.array([0.45, 0.51, 0.6]), np.array([0.0, 0.05, -0.08])
    expect = 1.0 / (1.0 / M + (x - xg) ** 2 / igy + y ** 2 / igx)
    np.testing.assert_allclose(t.reduced_mass_kg(x, y), expect, rtol=1e-12)
    # stiffness is the bare racket's; every flexible frequency drops (Rayleigh)
    np.testing.assert_array_equal(t.bending_stiffness_n_m2, t0.bending_stiffness_n_m2)
    assert np.all(t.frequency_hz[:6] < t0.frequency_hz[:6])


def test_small_off_axis_point_mass_shifts_frequencies_to_first_order(truths):
    """df/f = -dm phi(x, y)^2 / 2 (mass-normalised phi); the mass couples bending and twist."""
    t0 = truths["tsl"]
    dm, x, y = 2e-5, 0.60, 0.09
    t = rt.solve_truth(t0.spec, point_masses=[(dm, x, y)])
    phi = t0.mode_shapes([x], [y])[0]
    pred = t0.frequency_hz * (1 - 0.5 * dm * phi ** 2)
    n = 6
    np.testing.assert_allclose(t.frequency_hz[:n], pred[:n], rtol=0, atol=2e-6 * t0.frequency_hz[n])
    assert list(t.kind[:n]) == list(t0.kind[:n])
    # coupled modes: a torsion mode now moves the long axis a little
    tors = [k for k in range(n) if t.kind[k] == "torsion"][0]
    assert abs(t.mode_shapes([x], [0.0])[0, tors]) > 0
    # mode shapes stay mass-normalised with the point mass included: phi^T M phi = 1
    edges = t.node_x_m
    _, Mb = rt._bending_matrices(edges, t.line_mass_kg_per_m, t.bending_stiffness_n_m2)
    _, Mt = rt._torsion_matrices(edges, t.polar_inertia_kg_m, t.torsion_stiffness_n_m2)
    dMb, dMt, C = rt._point_mass_matrices(edges, [(dm, x, y)])
    vb, vt = t._bend_vec[:, :n], t._tors_vec[:, :n]
    gram = vb.T @ (Mb + dMb) @ vb + vt.T @ (Mt + dMt) @ vt + vb.T @ C @ vt + vt.T @ C.T @ vb
    np.testing.assert_allclose(gram, np.eye(n), atol=1e-9)


def test_point_masses_are_checked(truths):
    s = truths["tsl"].spec
    for bad, word in (([(0.0, 0.5, 0.0)], "positive"), ([(0.01, 0.9, 0.0)], "outside"),
                      ([(0.01, 0.5)], "expected"), ([(0.01, 0.5, float("nan"))], "finite")):
        with pytest.raises(ValueError, match=word):
            rt.solve_truth(s, point_masses=bad)


# ----------------------------------------------------------------------------- truth against the tables

@pytest.mark.parametrize("folder", RACKETS)
def test_mass_distribution_reproduces_table1(truths, folder):
    t = truths[folder]
    s = t.spec
    x = t.node_x_m
    le, xm = np.diff(x), 0.5 * (x[1:] + x[:-1])
    mu = t.line_mass_kg_per_m
    assert np.all(mu > 0)
    assert math.isclose(np.sum(mu * le), s.mass_kg, rel_tol=1e-12)
    assert math.isclose(np.sum(mu * le * xm) / s.mass_kg, s.cg_from_butt_m, rel_tol=1e-12)
    igy = np.sum(mu * (le * (xm - s.cg_from_butt_m) ** 2 + le ** 3 / 12))
    assert math.isclose(igy, s.inertia_cg_kg_m2, rel_tol=1e-12)
    assert math.isclose(np.sum(t.polar_inertia_kg_m * le), s.inertia_long_axis_kg_m2, rel_tol=1e-12)
    # the rim carries most of I_GX, at about its own radius for the seed's frames (scale within 20 %
    # of 1); the wooden racket's uniform shape carries part of its heavy hoop, whose polar inertia
    # the scale puts back on the rim (racket_truth module doc)
    assert 0.8 < t.coefficients["rim_polar_scale"] < (1.2 if folder != "wood" else 1.8)


@pytest.mark.parametrize("folder", ("is10", "tsl", "eos120a"))
def test_tuned_frequencies_are_table2(truths, folder):
    t = truths[folder]
    np.testing.assert_allclose(t.frequency_hz[t.table2_index], TABLE2_HZ[folder], rtol=1e-6)
    # the four Table-2 modes are the four lowest flexible modes, in order
    np.testing.assert_array_equal(t.table2_index, np.arange(4))
    assert np.all(np.diff(t.frequency_hz) > 0)


@pytest.mark.parametrize("folder", ("is10", "tsl", "eos120a"))
def test_centre_reduced_mass_is_table1(truths, folder):
    t = truths[folder]
    xc = t.spec.head_center_from_butt_m
    assert abs(t.reduced_mass_kg([xc], [0.0])[0] - TABLE1_REDUCED_MASS_KG[folder]) < 0.0005


def test_torsion_modes_are_odd_in_y_and_bending_even(truths):
    t = truths["tsl"]
    x = np.array([0.5, 0.55, 0.6])
    a, b = t.mode_shapes(x, 0.05 * np.ones(3)), t.mode_shapes(x, -0.05 * np.ones(3))
    for k, kind in enumerate(t.kind):
        if kind == "torsion":
            np.testing.assert_allclose(a[:, k], -b[:, k], atol=1e-12)
        else:
            np.testing.assert_allclose(a[:, k], b[:, k], atol=1e-12)


# ----------------------------------------------------------------------------- mode shapes of real rackets

@pytest.mark.parametrize("folder", RACKETS)
def test_mode1_has_a_node_in_the_handle_and_one_near_the_string_centre(truths, folder):
    """Cross (1999), Brody, Cross & Lindsey (2002): one node near the centre of the strings, one in the handle."""
    t = truths[folder]
    nodes = t.bending_nodes_m()
    assert nodes.size == 2
    assert nodes[0] < rt.HANDLE_END_M
    s = t.spec
    # on the face's inner third: within 0.35 a of the head centre (57 mm for IS-10, 0.33 a)
    assert abs(nodes[1] - s.head_center_from_butt_m) < 0.35 * s.head_semi_axis_long_m
    # the head is stiffer than the shaft
    assert t.coefficients["head_to_shaft_bending_stiffness"] > 1.0


def test_modern_frames_node_lies_below_the_old_truths():
    """The old mid-shaft bump put IS-10's node 79 mm above the head centre; the truth now 57 mm or less."""
    for folder, most_mm in (("is10", 60.0), ("tsl", 50.0), ("eos120a", 53.0), ("wood", 10.0)):
        t = rt.solve_truth(gen.spec_of(folder, tomllib.loads(gen.PROPERTIES[folder])))
        assert 1e3 * (t.bending_nodes_m()[-1] - t.spec.head_center_from_butt_m) < most_mm, folder


# ----------------------------------------------------------------------------- the one law of ball + strings

def test_law_without_damping_is_a_spring_that_returns_every_joule():
    """beta -> 0: F = alpha beta d, a linear spring: Tc = pi sqrt(m/k), e = 1, peak force v sqrt(k m)."""
    k, m = 5.0e4, 0.057
    c = rt.BallContact(alpha_n=k / 1e-3, beta_per_m=1e-3, damping_s_per_m=0.0, ball_mass_kg=m)
    r = rt.clamped_tests(c, [10.0, 30.0], dt_s=1e-6)
    np.testing.assert_allclose(r.contact_time_s, math.pi * math.sqrt(m / k), rtol=1e-4)
    np.testing.assert_allclose(r.rebound_speed_m_per_s, [10.0, 30.0], rtol=1e-6)
    np.testing.assert_allclose(r.peak_force_n, np.array([10.0, 30.0]) * math.sqrt(k * m), rtol=1e-4)


def test_law_force_is_continuous_and_never_pulls():
    c = gen.contact_of("is10")
    d = np.linspace(-0.01, 0.05, 601)
    for rate in (-30.0, -1.0, 0.0, 1.0, 30.0):
        F = c.force(d, np.full_like(d, rate))
        assert np.all(F >= 0) and np.all(F[d <= 0] == 0)
    assert c.force(1e-9, 30.0) < 1.0          # no jump when the ball arrives
    np.testing.assert_allclose(c.force(d, 0.0), c.elastic_force(d))


@pytest.mark.parametrize("folder", RACKETS)
def test_clamped_tests_meet_the_literature(folder):
    """e_BG 0.77-0.87, falling gently with speed (Kawazoe: 0.80-0.85, almost independent of speed;
    Haake, Carre & Goodwill 2003: falls with speed); contact times about 4-6 ms (Brody; Cross: 4-5 ms);
    peak forces 1-2 kN at 25-30 m/s (Kawazoe: 1.0-1.5 kN in play); e_BG at 25 m/s as stated."""
    r = rt.clamped_tests(gen.contact_of(folder), [16.0, 25.0, 35.0], dt_s=2e-6)
    e = r.rebound_speed_m_per_s / np.array([16.0, 25.0, 35.0])
    assert abs(e[1] - gen.RACKETS[folder]["e_bg_25"]) < 2e-4
    assert np.all(np.diff(e) < 0) and 0.77 < e[-1] and e[0] < 0.87 and e[0] - e[-1] < 0.06
    assert np.all((3.5e-3 < r.contact_time_s) & (r.contact_time_s < 6.5e-3)) and np.all(np.diff(r.contact_time_s) < 0)
    assert 1000.0 < r.peak_force_n[1] < 2000.0
    assert np.all(r.energy_out_j <= r.energy_in_j)


def test_free_rigid_racket_reduces_to_the_two_body_problem(truths):
    """A rigid free racket (no modes): the relative motion is the clamped law with the reduced mass
    mu = m_B M_r / (m_B + M_r); momentum then gives the ball's rebound (the seed's eq. 4 with e_r the
    COR of that relative motion)."""
    t = truths["is10"]
    c = gen.contact_of("is10")
    x, y, v = np.array([0.45, 0.55, 0.6]), np.array([0.0, 0.03, -0.05]), np.array([28.0, 30.0, 31.0])
    free = rt.rebound_speeds(t, x, y, v, c, n_modes=0, dt_s=1e-6)
    mr = t.reduced_mass_kg(x, y)
    mu = c.ball_mass_kg * mr / (c.ball_mass_kg + mr)
    for i in range(3):
        rel = rt.clamped_tests(dataclasses.replace(c, ball_mass_kg=mu[i]), [v[i]], dt_s=1e-6)
        e_rel = rel.rebound_speed_m_per_s[0] / v[i]
        q = c.ball_mass_kg / mr[i]
        assert abs(free.rebound_speed_m_per_s[i] / v[i] - (e_rel - q) / (1 + q)) < 1e-5
        assert abs(free.contact_time_s[i] - rel.contact_time_s[0]) < 2e-6


def test_rebound_converges_with_time_step_and_never_creates_energy(truths):
    t = truths["eos120a"]
    c = gen.contact_of("eos120a")
    x, y = np.array([0.45, 0.50, 0.62]), np.array([0.0, 0.05, 0.0])
    a = rt.rebound_speeds(t, x, y, 30.0, c, dt_s=2e-6)
    b = rt.rebound_speeds(t, x, y, 30.0, c, dt_s=1e-6)
    np.testing.assert_allclose(a.rebound_speed_m_per_s, b.rebound_speed_m_per_s, rtol=2e-4)
    assert np.all(b.energy_out_j < b.energy_in_j)
    # flexible modes take energy: the ball comes back slower than from the rigid racket
    rigid = rt.rebound_speeds(t, x, y, 30.0, c, n_modes=0, dt_s=2e-6)
    assert np.all(a.rebound_speed_m_per_s < rigid.rebound_speed_m_per_s)
    assert math.isclose(rt.rebound_speed(t, 0.45, 0.0, 30.0, c, dt_s=1e-6), b.rebound_speed_m_per_s[0], rel_tol=1e-12)


# ----------------------------------------------------------------------------- committed files

@pytest.mark.parametrize("folder", RACKETS)
def test_committed_files_are_consistent(truths, folder):
    from modalid.pipeline.campaign import read_campaign
    from modalid.io.points import read_points
    from modalid.model.properties import properties_from_mapping

    d = SAMPLE / folder
    cfg = read_campaign(d)
    assert cfg.records.name == "hammer_test.uff" and cfg.rebound_tests is not None
    truth = json.loads((d / "truth.json").read_text())
    t = truths[folder]
    np.testing.assert_allclose(truth["modes"]["natural_frequency_hz"], t.frequency_hz, rtol=TRUTH_RTOL)
    props = properties_from_mapping(tomllib.loads((d / "properties.toml").read_text()))
    pts = read_points(d / "points.csv")
    face = np.array([r == "face" for r in pts.point_region])
    assert face.sum() >= 12 and (~face).sum() >= 6
    assert np.all(props.on_face(pts.point_xy_m[face, 0], pts.point_xy_m[face, 1]))
    shapes = np.array([truth["modes"]["mode_shape_at_points"][p] for p in pts.point_id])
    truth_shapes = t.mode_shapes(pts.point_xy_m[:, 0], pts.point_xy_m[:, 1])
    np.testing.assert_allclose(shapes, truth_shapes, rtol=TRUTH_RTOL, atol=TRUTH_RTOL * np.abs(truth_shapes).max())
    bad = truth["hammer_test"]["injected_bad_hits"]
    assert sorted(b["fault"] for b in bad) == ["clipping", "double hit", "double hit"]
    # the fit band holds the Table-2 modes and no other
    inband = np.flatnonzero(truth["modes"]["in_fit_band"])
    np.testing.assert_array_equal(inband, np.arange(len(truth["modes"]["table2_mode_index"])
                                                    if folder != "wood" else 3))


def test_sample_data_is_under_20_mb():
    total = sum(p.stat().st_size for p in SAMPLE.rglob("*") if p.is_file())
    assert total < 20e6


def test_regenerating_reproduces_committed_files(tmp_path):
    gen.main(["--out", str(tmp_path)])
    for folder in RACKETS:
        made = sorted(p.name for p in (tmp_path / folder).iterdir())
        committed = sorted(p.name for p in (SAMPLE / folder).iterdir() if p.suffix in (".toml", ".csv", ".uff", ".json"))
        assert made == committed
        for name in made:
            d = difference(tmp_path / folder / name, SAMPLE / folder / name)
            assert d is None, d


def test_compare_keeps_what_the_numerics_move_and_names_the_rest(tmp_path):
    """sample_data/compare.py: a regenerated file within the numerics' tolerances is the committed one
    (make sample-data keeps it); beyond them the difference is named."""
    import pyuff

    from modalid.io.uff import _write_sets

    def pair(name, made, committed):
        a, b = tmp_path / f"made_{name}", tmp_path / f"committed_{name}"
        a.write_text(made)
        b.write_text(committed)
        return difference(a, b)
    assert pair("t.csv", "x_m,region\n1.234568,face\n", "x_m,region\n1.234567,face\n") is None
    assert "line 2: 1.23458 != 1.234567" in pair("t.csv", "x_m,region\n1.23458,face\n", "x_m,region\n1.234567,face\n")
    assert "'frame' != 'face'" in pair("t.csv", "x_m,region\n1.234567,frame\n", "x_m,region\n1.234567,face\n")
    assert "nan != 1.0" in pair("t.csv", "x_m\nnan\n", "x_m\n1.0\n")
    assert "1.0 != nan" in pair("t.csv", "x_m\n1.0\n", "x_m\nnan\n")
    assert pair("t.csv", "x_m\nnan\n", "x_m\nnan\n") is None
    assert pair("t.json", '{"f": [205.00000058]}', '{"f": [205.0000011]}') is None      # BLAS kernels (seen)
    assert ".f[0]" in pair("t.json", '{"f": [205.001]}', '{"f": [205.0000011]}')
    # a UFF time record: 1e-7 of its peak kept (converter levels), 1e-3 named
    sets = pyuff.UFF(str(SAMPLE / "is10" / "hammer_test.uff")).read_sets([0, 1, 2])
    assert [s["type"] for s in sets][-1] == 58

    def uff(name, scale):
        path = tmp_path / name
        out = [dict(s, data=s["data"] + scale * np.abs(s["data"]).max()) if s["type"] == 58 else s for s in sets]
        _write_sets(path, out)               # pyuff's writer, its leaked handles closed (modalid.io.uff)
        return path
    base = uff("base.uff", 0.0)
    assert difference(uff("near.uff", 1e-7), base) is None
    assert "dataset 2 (data)" in difference(uff("far.uff", 1e-3), base)
