"""Pole estimators: exponential sums, the order-by-order normal equations, Aberth roots, truth recovery."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.errors import FitError
from modalid.identify.poles import _exp_sums, aberth_roots, band_lines, estimate_poles, lsce_poles, plscf_poles
from modalid.synth import poles_from_modal, synthesize_real

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

FN = np.array([120.0, 260.0, 275.0, 430.0])
ZETA = np.array([0.01, 0.006, 0.012, 0.02])


def simo(n_out=5, n_in=1, df=0.5, fmax=600.0, seed=3):
    rng = np.random.default_rng(seed)
    f = np.arange(1, int(fmax / df) + 1) * df
    phi = rng.normal(size=(n_out + n_in, FN.size))
    H = synthesize_real(f, FN, ZETA, phi[:n_out], phi[n_out:], "receptance")
    return f, H


@pytest.mark.parametrize("f0", [10.0, 10.25])
def test_exp_sums_equal_direct_sums(f0):
    rng = np.random.default_rng(0)
    df, n, L = 0.5, 40, 300
    f = f0 + df * np.arange(n)
    x = rng.normal(size=(2, n)) + 1j * rng.normal(size=(2, n))
    lags = np.arange(-7, 8)
    dt = 1 / (L * df)
    direct = np.array([[np.sum(xi * np.exp(2j * np.pi * f * dt * m)) for m in lags] for xi in x])
    np.testing.assert_allclose(_exp_sums(x, f, df, L, lags), direct, rtol=1e-10, atol=1e-10)


def direct_plscf_poles(f, H, p, dt):
    """Brute force: the linearised LS problem with alpha_p = I solved by lstsq, poles from det A(z)."""
    nf, n_o, n_i = H.shape
    z = np.exp(2j * np.pi * f * dt)
    X = z[:, None] ** np.arange(p + 1)[None, :]                     # (nf, p+1)
    alpha = np.zeros(((p + 1) * n_i, n_i))
    for j in range(n_i):
        # unknowns: beta_o[:, j] for every o, then alpha[:p n_i, j]
        rows = []
        rhs = []
        for o in range(n_o):
            Y = -(X[:, :, None] * H[:, o, None, :]).reshape(nf, (p + 1) * n_i)   # -z^r H_oi
            block = np.zeros((nf, n_o * (p + 1)), dtype=complex)
            block[:, o * (p + 1):(o + 1) * (p + 1)] = X
            rows.append(np.hstack([block, Y[:, :p * n_i]]))
            rhs.append(-Y[:, p * n_i + j])
        A = np.vstack(rows)
        b = np.concatenate(rhs)
        sol = np.linalg.lstsq(np.vstack([A.real, A.imag]), np.concatenate([b.real, b.imag]), rcond=None)[0]
        alpha[:p * n_i, j] = sol[n_o * (p + 1):]
        alpha[p * n_i + j, j] = 1.0
    comp = np.zeros((p * n_i, p * n_i))
    comp[:-n_i, n_i:] = np.eye((p - 1) * n_i)
    comp[-n_i:] = -np.hstack([alpha[r * n_i:(r + 1) * n_i].T for r in range(p)])
    lam = np.log(np.linalg.eigvals(comp).astype(complex)) / dt
    return np.sort_complex(lam[(lam.imag > 0) & (lam.real < 0)])


def test_order_updated_normal_equations_equal_the_direct_least_squares():
    f, H = simo(n_out=3, n_in=2, df=2.0, fmax=500)
    H = H + 1e-3 * np.abs(H).max() * np.random.default_rng(5).normal(size=H.shape)   # not an exact model
    H = H / np.sqrt(np.mean(np.abs(H) ** 2, axis=(0, 2)))[None, :, None]            # unit-RMS rows
    band = (0.0, 500.0)
    ps = plscf_poles(f, H, band, max_order=5)
    assert list(ps.orders) == [1, 2, 3, 4, 5]                      # degree p = 1..5 with 2 references
    for k, p in enumerate([1, 3, 5]):
        direct = direct_plscf_poles(f, H, p, ps.sample_time_s)
        got = ps.poles[[0, 2, 4][k]]
        inside = (np.abs(direct) / 2 / np.pi >= band[0]) & (np.abs(direct) / 2 / np.pi <= band[1])
        np.testing.assert_allclose(np.sort_complex(got), direct[inside], rtol=1e-7)


def test_aberth_roots_equal_eigenvalues_and_refuse_a_bad_start():
    rng = np.random.default_rng(1)
    roots = 0.98 * np.exp(1j * rng.uniform(0.1, 3.0, 20))
    roots = np.r_[roots, np.conj(roots)]
    c = np.real(np.poly(roots))[::-1]                              # ascending, monic
    start = np.r_[roots[:19] * 1.001, np.conj(roots[:19]) * 1.001, 0.5j, -0.5j]
    z = aberth_roots(c, start)
    # the roots of the rounded coefficients, as the companion eigenvalues give them
    np.testing.assert_allclose(np.sort_complex(z), np.sort_complex(np.roots(c[::-1])), atol=1e-8)
    assert aberth_roots(c, start[:-1]) is None                     # wrong number of estimates


def test_plscf_recovers_exact_poles_on_noise_free_data():
    f, H = simo()
    ps = plscf_poles(f, H, (50, 600), max_order=12)
    top = ps.poles[-1]
    true = poles_from_modal(FN, ZETA)
    for lam in true:
        assert np.min(np.abs(top - lam) / np.abs(lam)) < 1e-8
    # the vectors are the residue-shape vectors: one per pole, n_outputs x n_inputs long
    assert ps.vectors[-1].shape == (top.size, 5)


def test_more_inputs_than_outputs_use_the_transpose_with_the_same_poles():
    f, H = simo(n_out=1, n_in=4)
    a = plscf_poles(f, H, (50, 600), max_order=10)
    b = plscf_poles(f, np.transpose(H, (0, 2, 1)), (50, 600), max_order=10)
    np.testing.assert_allclose(a.poles[-1], b.poles[-1], rtol=1e-12)
    assert (a.n_outputs, a.n_inputs) == (1, 4) and a.vectors[-1].shape[1] == 4


def test_lsce_recovers_poles_on_noise_free_data():
    f, H = simo()
    ps = lsce_poles(f, H, (50, 600), max_order=12)
    top = ps.poles[-1]
    for lam in poles_from_modal(FN, ZETA):
        assert np.min(np.abs(top - lam) / np.abs(lam)) < 1e-4
    assert ps.vectors[-1] is None


def test_refusals():
    f, H = simo()
    with pytest.raises(FitError, match="holds 2 frequency lines"):
        band_lines(f, (100.0, 100.6))
    with pytest.raises(FitError, match="unknown method"):
        estimate_poles("rfp", f, H, (50, 600))
    g = f.copy()
    g[10:] += 0.1
    with pytest.raises(FitError, match="not uniformly spaced"):
        plscf_poles(g, H, (1, 600), max_order=5)
    with pytest.raises(FitError, match="too few"):
        plscf_poles(f, H, (100, 110), max_order=40)
