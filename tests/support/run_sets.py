"""Synthetic runs of one racket (seeded): the runs a lab measures, each an FRF set of a part of one truth.

The truth is :mod:`racket_sets`'s racket (free-free bending, torsion zero on the long axis, mass-normalised
shapes, the rigid-body mass line below the band) on the face grid, the frame points and two accelerometer
positions: ``A`` at (0.53, 0.115) m on the node line of the 1st bending mode, ``B`` at (0.30, 0) m on the long
axis, where the torsion modes are zero.
"""
from __future__ import annotations

import numpy as np

from modalid.data import FrfSet
from modalid.synth import convert_frf, synthesize_real
from tests.support.racket_sets import RACKET, racket_points, rigid_residual, truth_modes

ACCELEROMETERS = ((0.53, 0.115), (0.30, 0.0))


def truth(modes=RACKET):
    """(ids, xy, region, dict(frequency_hz, damping_ratio, shape (n_points, n_modes)))."""
    ids, xy, region = racket_points(18, 6, ACCELEROMETERS)
    phi = truth_modes(xy, [m[0] for m in modes])
    return ids, xy, region, dict(frequency_hz=np.array([m[1] for m in modes], float),
                                 damping_ratio=np.array([m[2] for m in modes], float), shape=phi)


A, B = "P25", "P26"          # the accelerometer positions' ids
FACE = tuple(f"P{i}" for i in range(1, 19))
FRAME = tuple(f"P{i}" for i in range(19, 25))


def run(outputs, inputs, noise=0.01, seed=1, modes=RACKET, df=0.5, fmax=1200.0, kind="accelerance",
        direction="none", tau_s=0.0, transpose=False):
    """One run's FRF set: ``outputs`` the accelerometers, ``inputs`` the points hit (ids of :func:`truth`).

    ``transpose`` gives the run as a shaker would measure it (the points as outputs, the references as inputs).
    """
    ids, xy, region, t = truth(modes)
    io = [ids.index(p) for p in outputs]
    ii = [ids.index(p) for p in inputs]
    f = np.arange(1, int(fmax / df) + 1) * df
    phi = t["shape"]
    H = synthesize_real(f, t["frequency_hz"], t["damping_ratio"], phi[io], phi[ii], "accelerance",
                        lower_residual=rigid_residual(xy[io], xy[ii]))
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(np.abs(H) ** 2, axis=0, keepdims=True))
    H = H + noise * rms * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)
    H = convert_frf(H, f, "accelerance", kind)
    outs, ins = list(outputs), list(inputs)
    if transpose:
        H, outs, ins = H.transpose(0, 2, 1), ins, outs
    return FrfSet(f, H, np.ones(H.shape), outs, ins, ids, xy, region, frf_kind=kind, estimator="H1",
                  exponential_window_tau_s=tau_s, measured_direction=direction)


def check_union(ident, t, ids, f_tol=3e-3, z_tol=0.25, mac_min=0.98, scale_tol=0.10):
    """Every truth mode found once within the tolerances, shapes over the points of the fit, mass normalisation."""
    from modalid.identify.metrics import mac
    assert ident.n_modes == t["frequency_hz"].size, ident.natural_frequency_hz
    np.testing.assert_allclose(ident.natural_frequency_hz, t["frequency_hz"], rtol=f_tol)
    np.testing.assert_allclose(ident.damping_ratio, t["damping_ratio"], rtol=z_tol)
    mm = ident.modal_model()
    ref = t["shape"][[ids.index(p) for p in mm.point_id]]
    m = np.diag(mac(mm.mode_shape, ref))
    assert np.all(m > mac_min), m
    if scale_tol is not None:
        assert mm.mass_normalised
        msf = np.sum(mm.mode_shape * ref, axis=0) / np.sum(ref * ref, axis=0)
        np.testing.assert_allclose(np.abs(msf), 1.0, atol=scale_tol)
    return mm
