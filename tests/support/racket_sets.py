"""Synthetic racket FRF sets with known modes (seeded), for the identification tests.

A free racket along x (butt at 0, tip at 0.68 m), the head an ellipse around
x = 0.53 m.  Bending modes are free-free beam shapes in x (the same across
the head); torsion modes are ``y g(x)`` (zero on the long axis y = 0).  The
shapes are mass-normalised for a lumped mass of ``MASS_KG / n_points`` at each
point (so the scaling of an estimate can be checked), and the rigid-body mass
line (mass, pitch and roll inertia) sits below the band.
"""
from __future__ import annotations

import numpy as np

from modalid.data import FrfSet
from modalid.synth import synthesize_real

LENGTH_M = 0.68
MASS_KG, I_GY, I_GX, X_G = 0.32, 0.0155, 0.0016, 0.33


def beam_shape(x, n):
    """Free-free beam mode n (1, 2, ...) at x [m] along the racket."""
    bl = [4.730041, 7.853205, 10.995608, 14.137165, 17.278760][n - 1]
    k = bl / LENGTH_M
    s = (np.cosh(bl) - np.cos(bl)) / (np.sinh(bl) - np.sin(bl))
    return np.cosh(k * x) + np.cos(k * x) - s * (np.sinh(k * x) + np.sin(k * x))


def racket_points(n_face=18, n_frame=6, accelerometers=((0.60, 0.115),)):
    """Face points on a grid in the head, frame points on the long axis, accelerometer points on the frame."""
    if n_face == 18:
        fx, fy = np.array([0.42, 0.47, 0.52, 0.57, 0.62, 0.66]), np.array([-0.06, 0.0, 0.06])
    else:                                               # 48 face points: 8 x 6
        fx, fy = np.linspace(0.40, 0.66, 8), np.linspace(-0.09, 0.09, 6)
    face = [(x, y) for x in fx for y in fy]
    frame = [(x, 0.0) for x in np.linspace(0.05, 0.36, n_frame)]
    pts = face + frame + [tuple(a) for a in accelerometers]
    region = ["face"] * len(face) + ["frame"] * (len(frame) + len(accelerometers))
    ids = [f"P{i + 1}" for i in range(len(pts))]
    return ids, np.array(pts, float), region


def truth_modes(xy, kinds):
    """Shapes (n_points, n_modes) of the modes named in ``kinds`` ("B1", "T1", "L" (local), ...), mass-normalised."""
    x, y = xy[:, 0], xy[:, 1]
    cols = []
    for kind in kinds:
        if kind.startswith("B"):
            c = beam_shape(x, int(kind[1:]))
        elif kind.startswith("T"):
            n = int(kind[1:])
            c = (y / 0.1) * (0.3 + x / LENGTH_M) * (np.cos(np.pi * n * (x - 0.4) / 0.3) if n > 1 else 1.0) * 2.0
        elif kind == "L":                               # a local mode of the head's side: y > 0.03, x > 0.5
            c = np.where((y > 0.03) & (x > 0.5), 0.5 + (x - 0.5) / 0.2, 0.0)
        else:
            raise ValueError(kind)
        cols.append(c / np.sqrt(MASS_KG / x.size * np.sum(c ** 2)))
    return np.array(cols).T


def rigid_residual(xy_out, xy_in):
    """Mass line of the free racket (translation, pitch, roll) [1/kg]."""
    def r(xy):
        return np.c_[np.full(len(xy), 1 / np.sqrt(MASS_KG)), (xy[:, 0] - X_G) / np.sqrt(I_GY), xy[:, 1] / np.sqrt(I_GX)]
    return r(xy_out) @ r(xy_in).T


def racket_set(modes, accelerometers=((0.60, 0.115),), n_face=18, n_frame=6, noise=0.01, seed=5, df=0.5,
               fmax=1200.0, sign=1.0, shape_override=None):
    """An FRF set of a roving-hammer test (accelerance) and its truth.

    Parameters
    ----------
    modes : sequence of (kind, f_hz, zeta)
    accelerometers : (x, y) of the fixed accelerometers (each also hit: the driving points)
    noise : complex noise, fraction of the RMS of each FRF (seeded)
    sign : -1 flips every FRF (hammer and accelerometer along opposite directions)
    shape_override : callable(shapes, xy) -> shapes, optional

    Returns
    -------
    (FrfSet, truth dict: frequency_hz, damping_ratio, shape (n_points, n_modes), kinds)
    """
    ids, xy, region = racket_points(n_face, n_frame, accelerometers)
    kinds = [m[0] for m in modes]
    fn = np.array([m[1] for m in modes], float)
    zeta = np.array([m[2] for m in modes], float)
    phi = truth_modes(xy, kinds)
    if shape_override is not None:
        phi = shape_override(phi, xy)
    n_acc = len(accelerometers)
    outs = list(range(len(ids) - n_acc, len(ids)))
    f = np.arange(1, int(fmax / df) + 1) * df
    H = synthesize_real(f, fn, zeta, phi[outs], phi, "accelerance", lower_residual=rigid_residual(xy[outs], xy))
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(np.abs(H) ** 2, axis=0, keepdims=True))
    H = sign * (H + noise * rms * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2))
    s = FrfSet(f, H, np.ones(H.shape), [ids[o] for o in outs], ids, ids, xy, region, frf_kind="accelerance",
               estimator="H1")
    return s, dict(frequency_hz=fn, damping_ratio=zeta, shape=phi, kinds=kinds)


# a racket whose 1st torsion lies 3 % below its 2nd bending (a close bending/torsion pair)
RACKET = [("B1", 150.0, 0.010), ("T1", 412.0, 0.008), ("B2", 424.0, 0.009), ("B3", 760.0, 0.011),
          ("T2", 905.0, 0.012), ("B4", 1080.0, 0.013)]
# an EOS120A-like racket, 60 FRFs: 391 Hz torsion next to 378.5 Hz bending
EOS = [("B1", 128.0, 0.009), ("B2", 378.5, 0.008), ("T1", 391.0, 0.007), ("B3", 690.0, 0.010),
       ("T2", 860.0, 0.012), ("B4", 1020.0, 0.012)]


def check_modes(ident, truth, f_tol=3e-3, z_tol=0.25, mac_min=0.98, scale_tol=0.10, subset=None):
    """Every truth mode found once and nothing else: frequency, damping, MAC and mass normalisation."""
    from modalid.identify.metrics import mac
    keep = np.arange(truth["frequency_hz"].size) if subset is None else np.asarray(subset)
    fn, zeta, phi = truth["frequency_hz"][keep], truth["damping_ratio"][keep], truth["shape"][:, keep]
    assert ident.n_modes == fn.size, (ident.natural_frequency_hz, fn)
    np.testing.assert_allclose(ident.natural_frequency_hz, fn, rtol=f_tol)
    np.testing.assert_allclose(ident.damping_ratio, zeta, rtol=z_tol)
    mm = ident.modal_model()
    rows = [list(ident.frf_set.point_id).index(p) for p in mm.point_id]
    est, ref = mm.mode_shape, phi[rows]
    m = np.diag(mac(est, ref))
    assert np.all(m > mac_min), m
    if scale_tol is not None:
        assert mm.mass_normalised
        msf = np.sum(est * ref, axis=0) / np.sum(ref * ref, axis=0)
        np.testing.assert_allclose(np.abs(msf), 1.0, atol=scale_tol)
    return mm
