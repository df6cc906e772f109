"""Pole refinement, conjugate-symmetric Aberth roots, the masked border products, LSFD standard errors, threads."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.identify.plscf import _border_products
from modalid.identify.poles import _degrees
from modalid.identify.refine import refine_poles
from modalid.identify.residues import lsfd
from modalid.identify.roots import aberth_roots
from modalid.synth import poles_from_modal, synthesize_real

FN = np.array([120.0, 260.0, 268.0, 430.0])
ZETA = np.array([0.01, 0.006, 0.012, 0.02])


def simo(noise=0.0, seed=0, n_out=6):
    rng = np.random.default_rng(4)
    f = np.arange(1, 1201) * 0.5
    phi = rng.normal(size=(n_out + 1, FN.size))
    H = synthesize_real(f, FN, ZETA, phi[:n_out], phi[n_out:], "accelerance", lower_residual=np.full((n_out, 1), 2.0))
    if noise:
        r = np.random.default_rng(seed)
        H = H + noise * (r.standard_normal(H.shape) + 1j * r.standard_normal(H.shape)) / np.sqrt(2)
    return f, H, phi


def test_refinement_recovers_exact_poles_from_a_biased_start():
    f, H, _ = simo()
    true = poles_from_modal(FN, ZETA)
    start = poles_from_modal(FN * (1 + np.array([1, -1, 1, -1]) * 5e-4), ZETA * np.array([1.3, 0.75, 1.25, 0.8]))
    got = refine_poles(f, H, start, "accelerance")
    np.testing.assert_allclose(got, true, rtol=1e-8)
    # a pole held fixed stays where it is, the others still converge (to the fit with that pole)
    free = np.array([True, True, True, False])
    held = refine_poles(f, H, np.r_[start[:3], true[3]], "accelerance", free=free)
    assert held[3] == true[3]
    np.testing.assert_allclose(held[:3], true[:3], rtol=1e-8)


def test_refinement_is_dropped_when_a_pole_would_leave_its_peak():
    f, H, _ = simo()
    start = poles_from_modal(np.r_[FN, 500.0], np.r_[ZETA, 0.01])     # a fifth pole where no mode is
    got = refine_poles(f, H, start, "accelerance")
    assert np.all(got.real < 0)
    moved = np.abs(np.abs(got) - np.abs(start)) > 0.5 * np.abs(start.real)
    assert not moved.any() or np.array_equal(got, start)


def test_lsfd_standard_errors_match_the_scatter_over_noise_draws():
    # 20 seeded noise draws: the spread of Re A of the 260 Hz mode against the LSFD standard error
    lam = poles_from_modal(FN, ZETA)
    fits = [lsfd(*simo(noise=0.05, seed=s)[:2], lam, "accelerance") for s in range(20)]
    vals = np.array([fit.residues[:, 0, 1].real for fit in fits])
    se = np.mean([fit.residue_stderr[:, 0, 1].real for fit in fits], axis=0)
    ratio = vals.std(axis=0, ddof=1) / se
    assert np.all((ratio > 0.6) & (ratio < 1.5)), ratio


@pytest.mark.parametrize("n_real", [0, 2, 3])
def test_conjugate_symmetric_aberth_equals_the_eigenvalues(n_real):
    rng = np.random.default_rng(n_real)
    pairs = 0.97 * np.exp(1j * rng.uniform(0.1, 3.0, 15))
    reals = rng.uniform(-0.9, 0.9, n_real)
    roots = np.r_[pairs, np.conj(pairs), reals]
    c = np.real(np.poly(roots))[::-1]
    start = np.r_[pairs[:-1] * 1.002, np.conj(pairs[:-1]) * 1.002, reals * 0.99, 0.5j, -0.5j]
    z = aberth_roots(c, start)
    assert z is not None
    np.testing.assert_allclose(np.sort_complex(z), np.sort_complex(np.roots(c[::-1])), atol=1e-9)
    # exactly symmetric: the conjugate of every root is a root
    assert np.allclose(np.sort_complex(np.conj(z)), np.sort_complex(z), atol=0, rtol=0) or \
        np.max(np.abs(np.sort_complex(np.conj(z)) - np.sort_complex(z))) < 1e-14


def test_aberth_splits_a_pair_that_became_two_real_roots():
    rng = np.random.default_rng(9)
    pairs = 0.95 * np.exp(1j * rng.uniform(0.2, 2.8, 8))
    roots = np.r_[pairs, np.conj(pairs), 0.31, 0.33]                   # two close real roots
    c = np.real(np.poly(roots))[::-1]
    start = np.r_[pairs, np.conj(pairs), 0.32 + 0.004j, 0.32 - 0.004j]  # started as a pair
    z = aberth_roots(c, start)
    assert z is not None
    np.testing.assert_allclose(np.sort_complex(z), np.sort_complex(np.roots(c[::-1])), atol=1e-9)


@pytest.mark.parametrize("n_i", [1, 2])
def test_masked_border_products_equal_the_order_by_order_sums(n_i):
    rng = np.random.default_rng(n_i)
    n_o, max_order = 5, 9
    degrees = _degrees(max_order, n_i)
    P = int(degrees[-1]) + 1
    G = rng.normal(size=(P * n_o, P * n_i))
    K = _border_products(G, degrees, n_o, n_i, n_chunks=3)
    Q_prev = 0
    for p in degrees:
        Q = (int(p) + 1) * n_i
        rows = G[:(int(p) + 1) * n_o, :Q]
        np.testing.assert_allclose(K[:Q, Q_prev:Q], rows.T @ rows[:, Q_prev:Q], rtol=1e-12, atol=1e-12)
        Q_prev = Q


def test_blas_threads_are_limited_inside_and_restored_after():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from modalid.identify.threads import blas_threads
    before = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    with blas_threads(1):
        inside = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    after = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    assert inside and all(n == 1 for n in inside)
    assert after == before
