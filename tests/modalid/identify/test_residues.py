"""LSFD residues, the 2 i w_d A factor, real mass-normalised shapes, window correction, metrics."""
from __future__ import annotations

import numpy as np
import pytest

from modalid.errors import FitError, PhysicsWarning
from modalid.identify.metrics import auto_mac, fit_error, mac, mpc
from modalid.identify.residues import lsfd, modal_residues, real_shapes, remove_window_damping
from modalid.synth import convert_frf, poles_from_modal, synthesize_poles, synthesize_real

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

F = np.arange(20.0, 800.0, 0.5)
FN = np.array([150.0, 330.0, 520.0])
ZETA = np.array([0.01, 0.02, 0.005])


def test_receptance_partial_fractions_use_2_i_wd():
    """1/(w_k^2 - w^2 + 2 i zeta w_k w) = A/(iw - lam) + conj(A)/(iw - conj(lam)) with A = 1/(2 i w_d)."""
    lam = poles_from_modal([200.0], [0.03])[0]
    w = 2 * np.pi * F
    wk = 2 * np.pi * 200.0
    exact = 1.0 / (wk ** 2 - w ** 2 + 2j * 0.03 * wk * w)
    A = 1.0 / (2j * lam.imag)
    pf = A / (1j * w - lam) + np.conj(A) / (1j * w - np.conj(lam))
    np.testing.assert_allclose(pf, exact, rtol=1e-12)


@pytest.mark.parametrize("kind", ["receptance", "mobility", "accelerance"])
def test_lsfd_recovers_residues_and_residual_terms_and_the_factor(kind):
    rng = np.random.default_rng(2)
    phi = rng.normal(size=(4, 3))
    lr = rng.uniform(1, 3, size=(2, 2))            # 1/kg
    ur = rng.uniform(-1, 1, size=(2, 2)) * 1e-7    # m/N
    H = synthesize_real(F, FN, ZETA, phi[:2], phi[2:], kind, lower_residual=lr, upper_residual=ur)
    lam = poles_from_modal(FN, ZETA)
    fit = lsfd(F, H, lam, kind)
    r = modal_residues(fit.residues, lam)                              # 2 i w_d A
    np.testing.assert_allclose(r.real, np.einsum("ok,ik->oik", phi[:2], phi[2:]), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(r.imag, 0, atol=1e-8)
    np.testing.assert_allclose(fit.lower_residual, lr, rtol=1e-6)
    np.testing.assert_allclose(fit.upper_residual, ur, rtol=1e-5, atol=1e-13)
    assert np.all(fit.fit_error < 1e-20)
    np.testing.assert_allclose(fit.synthesized, H, rtol=1e-8)


def test_pole_residue_synthesis_equals_real_mode_synthesis_in_every_kind():
    rng = np.random.default_rng(4)
    phi = rng.normal(size=(3, 3))
    lam = poles_from_modal(FN, ZETA)
    A = np.einsum("ok,ik->oik", phi, phi) / (2j * lam.imag)
    for kind in ("receptance", "mobility", "accelerance"):
        np.testing.assert_allclose(synthesize_poles(F, lam, A, kind), synthesize_real(F, FN, ZETA, phi, phi, kind),
                                   rtol=1e-10)
    rec = synthesize_real(F, FN, ZETA, phi, phi, "receptance")
    acc = synthesize_real(F, FN, ZETA, phi, phi, "accelerance")
    np.testing.assert_allclose(convert_frf(rec, F, "receptance", "accelerance"), acc, rtol=1e-12)
    # a free mass m: accelerance 1/m (e^{+i w t}: a = -w^2 x)
    one = synthesize_real(F, [], [], np.zeros((1, 0)), np.zeros((1, 0)), "accelerance",
                          lower_residual=np.array([[1 / 0.3]]))
    np.testing.assert_allclose(one, 1 / 0.3)


def test_real_shapes_mass_normalised_from_the_driving_point():
    rng = np.random.default_rng(7)
    phi = rng.normal(size=(6, 3))                  # points A..F
    ids = list("ABCDEF")
    outs, ins = ["B", "E"], ["A", "B", "C", "D"]   # B is hit and measured
    o = [ids.index(p) for p in outs]
    i = [ids.index(p) for p in ins]
    lam = poles_from_modal(FN, ZETA)
    A = np.einsum("ok,ik->oik", phi[o], phi[i]) / (2j * lam.imag)
    rm = real_shapes(A, lam, outs, ins)
    assert rm.mass_normalised and rm.driving_points == ("B",)
    assert rm.point_id == ("B", "E", "A", "C", "D")
    truth = phi[[ids.index(p) for p in rm.point_id]]
    truth = truth * np.sign(truth[np.argmax(np.abs(truth), axis=0), range(3)])   # largest entry positive
    np.testing.assert_allclose(rm.shape, truth, rtol=1e-10)


def test_without_driving_point_shapes_are_unscaled_and_flagged():
    rng = np.random.default_rng(8)
    phi = rng.normal(size=(5, 2))
    lam = poles_from_modal(FN[:2], ZETA[:2])
    A = np.einsum("ok,ik->oik", phi[:1], phi[1:]) / (2j * lam.imag)
    rm = real_shapes(A, lam, ["S"], ["1", "2", "3", "4"])
    assert not rm.mass_normalised and rm.driving_points == ()
    # the scale between the measured and the hit side is unknown: shapes at the hit points only
    assert rm.point_id == ("1", "2", "3", "4")
    np.testing.assert_allclose(np.max(np.abs(rm.shape), axis=0), 1.0)
    assert np.all(np.diag(mac(rm.shape, phi[1:])) > 1 - 1e-12)
    with pytest.raises(FitError, match="no driving point"):
        real_shapes(A, lam, ["S"], ["1", "2", "3", "4"], driving_points=["2"])


def test_negative_driving_point_residue_warns_and_flags():
    phi = np.array([[1.0, 0.5], [0.7, -0.2]])
    lam = poles_from_modal(FN[:2], ZETA[:2])
    A = np.einsum("ok,ik->oik", phi[:1], phi) / (2j * lam.imag)
    A[0, :, 1] *= -1                               # mode 2 with a negative r_dd: not a driving point response
    with pytest.warns(PhysicsWarning, match="330.00 Hz has the wrong sign"):
        rm = real_shapes(A, lam, ["1"], ["1", "2"])
    assert not rm.mass_normalised


def test_remove_window_damping():
    lam = poles_from_modal(FN, ZETA)
    tau = 0.5
    np.testing.assert_allclose(remove_window_damping(lam - 1 / tau, tau), lam, rtol=1e-14)
    np.testing.assert_array_equal(remove_window_damping(lam, 0.0), lam)
    with pytest.raises(FitError, match="150.00 Hz with no damping"):
        remove_window_damping(lam, 0.01)           # 1/tau = 100 1/s is more than zeta w at 150 Hz (9.4 1/s)


def test_lsfd_refuses_too_few_lines():
    with pytest.raises(FitError, match="cannot fit"):
        lsfd(F[:4], np.ones((4, 1, 1)), poles_from_modal(FN, ZETA), "receptance")


def test_metrics():
    a = np.array([1.0, 2.0, 3.0])
    assert mac(a, -2 * a) == pytest.approx(1.0)
    assert mac(a, np.array([3.0, 0.0, -1.0])) == pytest.approx(0.0)
    m = auto_mac(np.c_[a, [0, 1, 0]])
    np.testing.assert_allclose(np.diag(m), 1.0)
    np.testing.assert_allclose(m[0, 1], 4 / 14)
    # MPC: 1 for a real vector times a phase, 0 for a circular one
    np.testing.assert_allclose(mpc(np.c_[a * np.exp(0.7j), [1, 1j, -1], [1, 1j, 0]]), [1.0, 1 / 9, 0.0], atol=1e-12)
    h = np.array([1.0, 2.0, 2.0])
    assert fit_error(h, h * 1.1) == pytest.approx(0.01)
