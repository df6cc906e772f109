"""The refits of a modal bootstrap: local (poles refined on every replica at once) or full, and the matching.

Step 4-5 of :mod:`modalid.identify.bootstrap` (docs/uncertainty.rst), and the
per-line noise variance of the fit-covariance stand-in.
"""
from __future__ import annotations

import dataclasses
import warnings

import numpy as np

from modalid.errors import FitError, PhysicsWarning
from modalid.identify.metrics import mac as mac_matrix
from modalid.identify.refine_batch import refine_poles_batch
from modalid.identify.residues import real_shapes, remove_window_damping
from modalid.synth import kind_factor, modal_from_poles

#: largest |f - f0| / f0 + (1 - MAC) at which a replica's mode is the nominal mode
MATCH_DISTANCE = 0.1
#: share of the band's lines over which the fit-covariance stand-in averages the residuals' power
VARIANCE_WINDOW = 0.1


def _accelerance(f_hz, H, kind):
    w = 2 * np.pi * np.asarray(f_hz, float)
    if kind == "accelerance":
        return H
    fac = kind_factor(w, "accelerance") / kind_factor(w, kind)
    return H * fac[None, :, None, None]


def _line_variance(resid, dof):
    """Noise variance of every line of every FRF from the fit residuals (nf, no, ni) [squared FRF unit].

    |r|^2 averaged over a window of :data:`VARIANCE_WINDOW` of the band's lines
    (at least 9): the noise of an FRF changes along the band (it follows the
    response noise over the force spectrum), so one variance per FRF would
    overstate it at strong lines and understate it at weak ones.  Scaled by
    2 n_lines / dof (the residual of 2 n_lines real values keeps dof of them): E|noise|^2.
    """
    from scipy.ndimage import uniform_filter1d
    nf = resid.shape[0]
    width = max(9, int(VARIANCE_WINDOW * nf) | 1)
    p = uniform_filter1d(np.abs(resid) ** 2, size=min(width, nf), axis=0, mode="nearest")
    return p * 2.0 * nf / max(dof, 1.0)


def _shapes(spec, residues, poles, nominal):
    """Mass-normalised shapes (m columns) at the /modal points of one replica, signs aligned."""
    s = spec.frf_set
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        modes = real_shapes(residues, poles, s.output_point_id, s.input_point_id,
                            driving_points=list(spec.driving_points) or None, measured=s.measured)
    ids = [p for p in s.point_id if p in modes.point_id]
    rows = [modes.point_id.index(p) for p in ids]
    phi = modes.shape[rows]
    sign = np.sign(np.sum(phi * nominal, axis=0))
    sign[sign == 0] = 1.0
    scaled = np.asarray(modes.mode_scaled if modes.mode_scaled is not None else np.ones(phi.shape[1], bool))
    return phi * sign[None, :], scaled


def _local(spec, f_band, H_acc, nominal_phi, band, max_damping):
    """Refine the selected poles on every replica; (f, zeta, phi, ok) arrays."""
    st = spec.settings
    ref = refine_poles_batch(f_band, H_acc, spec.basis_poles, "accelerance", lower=st["lower_residual"],
                       upper=st["upper_residual"])
    m = np.asarray(spec.identified_poles).size                # the reported modes; the others stay in the basis
    R = ref.poles.shape[0]
    tau = spec.frf_set.exponential_window_tau_s
    fr = np.full((R, m), np.nan)
    zr = np.full((R, m), np.nan)
    phi = np.full((R,) + nominal_phi.shape, np.nan)
    ok = np.zeros((R, m), bool)
    for r in range(R):
        if not ref.converged[r]:
            continue
        try:
            lam = remove_window_damping(ref.poles[r, :m], tau)
        except FitError:
            continue
        f, z = modal_from_poles(lam)
        p, scaled = _shapes(spec, ref.residues[r][..., :m], lam, nominal_phi)
        good = (z > 0) & (z < max_damping) & (f - z * f > band[0]) & (f + z * f < band[1])
        good &= scaled | ~spec.mode_scaled
        fr[r], zr[r], phi[r], ok[r] = f, z, p, good
    return fr, zr, phi, ok, ref


def _match(f0, phi0, f, phi):
    """One-to-one assignment of candidate modes (f, phi) to the nominal ones; index or -1 per nominal mode."""
    from scipy.optimize import linear_sum_assignment
    m = f0.size
    if f.size == 0:
        return np.full(m, -1), np.full(m, np.nan)
    macs = mac_matrix(phi0, phi)                                            # (m, n)
    d = np.abs(f[None, :] - f0[:, None]) / f0[:, None] + (1 - macs)
    big = 1e6
    rows, cols = linear_sum_assignment(np.where(d <= MATCH_DISTANCE, d, big))
    out = np.full(m, -1)
    dist = np.full(m, np.nan)
    for i, j in zip(rows, cols):
        if d[i, j] <= MATCH_DISTANCE:
            out[i], dist[i] = j, d[i, j]
    return out, dist


def _full(spec, f_band, H, coh, nominal, identify_fn, progress):
    """Rerun the identification on every replica; match its modes to the nominal ones."""
    from tqdm import tqdm
    s = spec.frf_set
    R = H.shape[0]
    m = nominal.n_modes
    f0 = nominal.natural_frequency_hz
    phi0 = np.asarray(nominal.mode_shape)
    fr = np.full((R, m), np.nan)
    zr = np.full((R, m), np.nan)
    phi = np.full((R,) + phi0.shape, np.nan)
    ok = np.zeros((R, m), bool)
    for r in tqdm(range(R), desc="bootstrap (full refit)", unit="replica", leave=False,
                  disable=None if progress is None else not progress):
        rs = dataclasses.replace(s, frequency_hz=f_band, frf=H[r], coherence=np.clip(coh[r], 0, 1), spectra=None,
                                 n_averaged=s.n_averaged)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                rep = identify_fn(rs)
        except FitError:
            continue
        mm = rep.modal_model()
        if tuple(mm.point_id) != tuple(nominal.point_id):
            continue
        idx, _ = _match(f0, phi0, mm.natural_frequency_hz, np.asarray(mm.mode_shape))
        for k, j in enumerate(idx):
            if j < 0:
                continue
            v = np.asarray(mm.mode_shape)[:, j]
            v = v if v @ phi0[:, k] >= 0 else -v
            fr[r, k], zr[r, k], phi[r, :, k], ok[r, k] = mm.natural_frequency_hz[j], mm.damping_ratio[j], v, True
    return fr, zr, phi, ok


def _check_distance(f0, phi0, fr, phi, ok):
    """Matched only where the replica's mode lies within MATCH_DISTANCE of the nominal one."""
    R, m = fr.shape
    macs = np.zeros((R, m))
    for r in range(R):
        for k in range(m):
            if ok[r, k]:
                macs[r, k] = mac_matrix(phi0[:, k], phi[r, :, k])
    d = np.abs(fr - f0[None, :]) / f0[None, :] + (1 - macs)
    ok = ok & (d <= MATCH_DISTANCE)
    return ok, np.where(ok, macs, np.nan)
