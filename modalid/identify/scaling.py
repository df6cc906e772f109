"""Real mode shapes from complex residues, mass-normalised at the driving points, with scaling checks.

Notes
-----
Complex residues become modal residues of real modes (docs/conventions.rst)

    r_ijk = phi_ik phi_jk = 2 i w_dk A_ijk,   w_dk = Im(lambda_k)

(partial fractions of ``1 / (w_k^2 - w^2 + 2 i zeta_k w_k w)`` with
``s = i w``).  Real shapes: the real part of ``r_k`` (n_outputs x n_inputs) is
approximated by rank one, ``sigma u v^T``; shapes at the outputs are
``psi = c u`` and at the inputs ``l = (sigma / c) v``; reciprocity at the
driving points d (a point that is both an output and an input) fixes
``c^2 = sigma sum_d u_d v_d / sum_d u_d^2``, which makes the shapes
mass-normalised [1/sqrt(kg)].  With a single driving point this is
``phi_d = sqrt(r_dd)``, ``phi_i = r_id / phi_d``.  Without a driving point the
scale between the output side and the input side is unknown, so the shapes are
given at the points of the larger side only (the inputs on a tie: a roving
hammer), scaled to a largest component of 1 and flagged not mass-normalised.

Scaling checks (docs/identification_selection.rst)
---------------------------------------------------
A driving point scales mode k *reliably* when

- its share of the mode is not near a node:
  ``q_dk = |u_d v_d| / (max|u| max|v|) >= min_share`` (default 0.1: the
  driving point moves at least a tenth as much as the mode's largest
  point), and
- its residue is known: the LSFD standard error of ``Re r_ddk`` (from the
  residual of that FRF and the normal matrix) is at most ``max_error`` (10 %)
  of ``|Re r_ddk|``.

Mode k is scaled with its reliable driving points only; when none is
reliable it is scaled with all of them and flagged (``scale_reliable``
False).  A driving-point residue must be positive (``phi_d^2``); a negative
one leaves the mode unscaled (``mode_scaled`` False).  When *every* mode's
driving-point residue is negative, the likely cause is a sign convention,
not the modes: the hammer and the accelerometer were taken along opposite
directions (a hammer hitting along -z with the accelerometer measuring +z);
:func:`sign_diagnosis` says so and names the fixes (``modalid fit
--flip-response-sign``, or the direction sign of the UFF records).

References
----------
D. J. Ewins, *Modal Testing*, 2nd ed., Research Studies Press (2000), 4.3, 6.6.
W. Heylen, S. Lammens, P. Sas, *Modal Analysis Theory and Testing*, KU Leuven (1997), ch. 3.4.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from modalid.errors import FitError, PhysicsWarning

MIN_SHARE = 0.1
MAX_ERROR = 0.1
SIGNIFICANT = 3.0        # a row of a masked rank-one fit sees a mode beyond 3 sigma of a chi-square of noise
VISIBLE = 1e-3           # ... and with an RMS of at least this fraction of the largest row's


def modal_residues(residues, poles):
    """r_ijk = 2 i w_dk A_ijk [1/kg] of receptance residues A (..., n_modes) and poles [rad/s]."""
    lam = np.asarray(poles, dtype=complex)
    return 2j * lam.imag * np.asarray(residues, dtype=complex)


@dataclass(frozen=True, eq=False)
class RealModes:
    """Real mode shapes at the union of output and input points.

    Attributes
    ----------
    point_id : tuple of str (n_points,)
    shape : ndarray (n_points, n_modes)   [1/sqrt(kg)] when ``mass_normalised``
    mass_normalised : bool                every mode scaled
    driving_points : tuple of str         points that may scale the modes
    modal_residues : ndarray complex (n_outputs, n_inputs, n_modes)   r = 2 i w_d A [1/kg]
    mode_scaled : ndarray of bool (n_modes,)  True where that mode is mass-normalised
    scale_reliable : ndarray of bool (n_modes,)  False where no driving point scales it reliably
    scale_points : tuple of str (n_modes,)    driving points that scaled each mode ("+"-joined)
    driving_share : ndarray (n_driving, n_modes)   q_dk of each driving point [-]
    driving_error : ndarray (n_driving, n_modes)   relative standard error of Re r_ddk [-] (nan: unknown)
    driving_residue : ndarray (n_driving, n_modes)  Re r_ddk of the rank-one fit [1/kg]
    undetermined : ndarray of bool (n_points, n_modes)  the point's value rests only on FRFs whose other
                   point sits near a node of the mode (several runs with an incomplete matrix: set to 0,
                   :func:`rank_one`); all False for a complete matrix
    """

    point_id: tuple
    shape: Any
    mass_normalised: bool
    driving_points: tuple
    modal_residues: Any
    mode_scaled: Any = None
    scale_reliable: Any = None
    scale_points: tuple = ()
    driving_share: Any = None
    driving_error: Any = None
    driving_residue: Any = None
    undetermined: Any = None


def real_shapes(residues, poles, output_point_id, input_point_id, driving_points=None, residue_stderr=None,
                min_share=MIN_SHARE, max_error=MAX_ERROR, warn=True, measured=None) -> RealModes:
    """Real (mass-normalised when possible) shapes from complex residues.

    Parameters
    ----------
    residues : ndarray complex (n_outputs, n_inputs, n_modes)   A of the receptance
    poles : ndarray complex (n_modes,)                         true poles [rad/s] (w_d = Im)
    output_point_id, input_point_id : sequences of str
    driving_points : sequence of str, optional
        Points to scale with; default every point that is both an output and an input.
    residue_stderr : ndarray complex (n_outputs, n_inputs, n_modes), optional
        Standard errors of Re A and Im A (as real + 1j imag) from the LSFD.
    min_share, max_error : float
        Reliability of a driving point (module notes).
    warn : bool
        Warn (PhysicsWarning) about wrong-sign and unreliable scaling.
    measured : ndarray of bool (n_outputs, n_inputs), optional
        The FRFs measured (several runs combined; None: all): the rank-one
        approximation is fitted to the measured residues only
        (:func:`rank_one`), and a driving point needs its own FRF measured.

    Returns
    -------
    RealModes
    """
    outs = [str(p) for p in output_point_id]
    ins = [str(p) for p in input_point_id]
    lam = np.asarray(poles, dtype=complex)
    r = modal_residues(residues, lam)
    n_o, n_i, m = r.shape
    mask = None if measured is None or np.all(measured) else np.asarray(measured, dtype=bool)

    def has_own_frf(p):
        return mask is None or bool(mask[outs.index(p), ins.index(p)])
    if driving_points is None:
        driving = [p for p in outs if p in ins and has_own_frf(p)]
    else:
        driving = [str(p) for p in driving_points]
        bad = [p for p in driving if p not in outs or p not in ins or not has_own_frf(p)]
        if bad:
            raise FitError(f"point {bad[0]!r} is not both an output and an input, so it is no driving point",
                           place="fit.driving_point")
    if driving:
        points = outs + [p for p in ins if p not in outs]
    else:
        points = list(ins) if len(ins) >= len(outs) else list(outs)
    oi = np.array([outs.index(d) for d in driving], dtype=int)
    ii = np.array([ins.index(d) for d in driving], dtype=int)
    nd = len(driving)
    shape = np.zeros((len(points), m))
    share = np.full((nd, m), np.nan)
    err = np.full((nd, m), np.nan)
    rdd = np.full((nd, m), np.nan)
    scaled = np.zeros(m, dtype=bool)
    reliable = np.zeros(m, dtype=bool)
    used = []
    undetermined = np.zeros((len(points), m), dtype=bool)
    for k in range(m):
        noise = None
        if mask is not None and residue_stderr is not None:     # se of Re r = 2 w_d se(Im A)
            noise = np.maximum(2 * abs(lam[k].imag) * np.asarray(residue_stderr)[:, :, k].imag, 1e-300)
        u, v, sig, und_u, und_v = rank_one(r[:, :, k].real, mask, noise=noise, full=True)
        if nd:
            share[:, k] = np.abs(u[oi] * v[ii]) / max(np.max(np.abs(u)) * np.max(np.abs(v)), 1e-300)
            rdd[:, k] = sig * u[oi] * v[ii]
            if residue_stderr is not None:
                se = 2 * abs(lam[k].imag) * np.asarray(residue_stderr)[oi, ii, k].imag     # se of Re r = 2 w_d se(Im A)
                err[:, k] = se / np.maximum(np.abs(r[oi, ii, k].real), 1e-300)
            ok = (share[:, k] >= min_share) & ~(err[:, k] > max_error)
            reliable[k] = bool(ok.any())
            sel = ok if ok.any() else np.ones(nd, dtype=bool)
            ud, vd = u[oi[sel]], v[ii[sel]]
            c2 = sig * float(np.dot(ud, vd)) / float(np.dot(ud, ud)) if np.dot(ud, ud) > 0 else -1.0
            scaled[k] = c2 > 0
            used.append("+".join(d for d, s in zip(driving, sel) if s))
            c = np.sqrt(c2 if c2 > 0 else sig)
            psi, lv = c * u, (sig / c) * v
        else:
            used.append("")
            psi, lv = np.sqrt(sig) * u, np.sqrt(sig) * v
        col, undetermined[:, k] = _point_values(points, outs, ins, psi, lv, und_u, und_v,
                                                 sides=(nd or len(ins) < len(outs), nd or len(ins) >= len(outs)))
        if col[np.argmax(np.abs(col))] < 0:
            col = -col
        if not nd:
            col = col / np.max(np.abs(col))
        shape[:, k] = col
    rm = RealModes(tuple(points), shape, bool(nd) and bool(scaled.all()), tuple(driving), r, scaled,
                   reliable if nd else np.zeros(m, dtype=bool), tuple(used), share, err, rdd, undetermined)
    if warn and nd:
        _warn(rm, lam)
    return rm


def _point_values(points, outs, ins, psi, lv, und_u, und_v, sides):
    """One shape value per point: the mean of its determined values as an output (psi) and as an input (lv).

    ``sides`` = (use the outputs, use the inputs). A point with no determined value takes the mean of the
    others and is marked undetermined. Returns (values (n_points,), undetermined (n_points,)).
    """
    vals = {}
    if sides[0]:
        for j, p in enumerate(outs):
            vals.setdefault(p, []).append((psi[j], und_u[j]))
    if sides[1]:
        for j, p in enumerate(ins):
            vals.setdefault(p, []).append((lv[j], und_v[j]))
    und = np.zeros(len(points), dtype=bool)
    for n, p in enumerate(points):          # the determined values of a point, where it has any
        known = [x for x, u in vals[p] if not u]
        und[n] = not known
        vals[p] = known or [x for x, _ in vals[p]]
    return np.array([np.mean(vals[p]) for p in points]), und


def rank_one(a, mask=None, noise=None, iterations=2000, tol=1e-9, full=False):
    """Best rank-one approximation ``sigma u v^T`` of a real matrix (u, v unit vectors), of its entries in ``mask``.

    Without a mask (or with every entry in it): the leading singular triplet.
    With a mask (several runs, an incomplete matrix): alternating least
    squares over the masked entries, started from the leading singular vectors
    of the matrix with the unmasked entries 0, after a test of what the data
    determine.  A row *sees* the component when its entries stand out of their
    noise, ``chi2_o = sum_i (a_oi / s_oi)^2 > n_o + 3 sqrt(2 n_o)`` (the 3-sigma
    bound of a chi-square of ``n_o`` entries of pure noise), and its RMS is at
    least ``VISIBLE`` (1e-3) of the largest row's (noise-free data: the
    standard errors are those of round-off and leakage), a column likewise;
    a column none of whose measured rows sees it (a point measured only against
    references on a node of the mode: its value would be a ratio of noises) is
    undetermined and set to 0, a row likewise; the others are fitted on the
    entries between determined rows and columns.  ``noise`` is the standard
    error ``s_oi`` of each entry (a matrix, or one value; None: the RMS misfit of
    the plain fit over its degrees of freedom ``n_masked - (n_rows + n_columns - 1)``).

    Returns
    -------
    (u, v, sigma), and with ``full`` also (undetermined_u, undetermined_v) bool arrays
    """
    a = np.asarray(a, dtype=float)
    U, S, Vt = np.linalg.svd(np.where(mask, a, 0.0) if mask is not None else a, full_matrices=False)
    u, v, sig = U[:, 0], Vt[0], S[0]
    und_u, und_v = np.zeros(u.size, bool), np.zeros(v.size, bool)
    if mask is None or np.all(mask):
        return (u, v, sig) + ((und_u, und_v) if full else ())
    mask = np.asarray(mask, dtype=bool)
    if noise is None:
        u0, v0, s0 = _masked_als(a, mask, u * np.sqrt(sig), v * np.sqrt(sig), iterations, tol)
        dof = int(mask.sum()) - (a.shape[0] + a.shape[1] - 1)
        res = float(np.sum(np.where(mask, a - s0 * np.outer(u0, v0), 0.0) ** 2))
        noise = np.sqrt(res / dof) if dof > 0 else 0.0
    se = np.broadcast_to(np.asarray(noise, dtype=float), a.shape)
    if np.all(se > 0):
        z2 = np.where(mask, (a / se) ** 2, 0.0)
        n_row, n_col = mask.sum(axis=1), mask.sum(axis=0)
        a2 = np.where(mask, a, 0.0) ** 2
        rms_row, rms_col = np.sqrt(a2.sum(axis=1) / n_row), np.sqrt(a2.sum(axis=0) / n_col)
        sees_row = ((z2.sum(axis=1) > n_row + SIGNIFICANT * np.sqrt(2 * n_row))
                    & (rms_row >= VISIBLE * rms_row.max()))
        sees_col = ((z2.sum(axis=0) > n_col + SIGNIFICANT * np.sqrt(2 * n_col))
                    & (rms_col >= VISIBLE * rms_col.max()))
        und_v = ~(mask & sees_row[:, None]).any(axis=0)
        und_u = ~(mask & sees_col[None, :]).any(axis=1)
        if und_u.all() or und_v.all():              # nothing stands out: no component is singled out
            und_u, und_v = np.zeros(u.size, bool), np.zeros(v.size, bool)
    keep = mask & ~und_u[:, None] & ~und_v[None, :]
    u, v, sig = _masked_als(a, keep, u * np.sqrt(sig), v * np.sqrt(sig), iterations, tol)
    u, v = np.where(und_u, 0.0, u), np.where(und_v, 0.0, v)        # undetermined: 0, not a ratio of noises
    nu, nv = np.linalg.norm(u), np.linalg.norm(v)
    out = (U[:, 0], Vt[0], 0.0) if nu == 0 or nv == 0 else (u / nu, v / nv, float(sig * nu * nv))
    return out + ((und_u, und_v) if full else ())


def _masked_als(a, mask, u, v, iterations, tol):
    """Alternating least squares of ``u v^T`` on the entries in ``mask`` -> (u, v unit vectors, sigma)."""
    m = mask.astype(float)
    am = np.where(mask, a, 0.0)
    prev, total = np.inf, float(np.sum(am ** 2))
    for _ in range(iterations):
        v = (am.T @ u) / np.maximum(m.T @ (u * u), 1e-300)
        u = (am @ v) / np.maximum(m @ (v * v), 1e-300)
        res = float(np.sum((am - m * np.outer(u, v)) ** 2))
        if res <= 1e-30 * total or prev - res <= tol * res:
            break
        prev = res
    nu, nv = np.linalg.norm(u), np.linalg.norm(v)
    if nu == 0 or nv == 0:
        return u, v, 0.0
    return u / nu, v / nv, float(nu * nv)


def _hz(lam, ks):
    return ", ".join(f"{np.abs(lam[k]) / (2 * np.pi):.2f}" for k in ks)


def _warn(rm: RealModes, lam):
    bad = np.flatnonzero(~rm.mode_scaled)
    diag = sign_diagnosis(rm)
    if diag:
        warnings.warn(diag, PhysicsWarning, stacklevel=3)
    elif bad.size:
        warnings.warn(f"driving-point residue of the mode(s) at {_hz(lam, bad)} Hz has the wrong sign; those "
                      "shapes are not mass-normalised", PhysicsWarning, stacklevel=3)
    weak = np.flatnonzero(~rm.scale_reliable & rm.mode_scaled)
    if weak.size:
        warnings.warn(f"mode(s) at {_hz(lam, weak)} Hz: no driving point scales them reliably (near a node of the "
                      f"mode, or its residue is poorly determined); their mass normalisation is uncertain",
                      PhysicsWarning, stacklevel=3)


def sign_diagnosis(rm: RealModes) -> str:
    """The likely cause and fix when every mode's driving-point residue is negative ("" otherwise)."""
    if not rm.driving_points or rm.mode_scaled is None or rm.mode_scaled.size == 0 or rm.mode_scaled.any():
        return ""
    return (f"every driving-point residue is negative (driving point(s) {', '.join(rm.driving_points)}): the hammer "
            "and the accelerometer were most likely taken along opposite directions (hammer along -z, accelerometer "
            "along +z, or the reverse); refit with 'modalid fit --flip-response-sign', or give the records the "
            "direction they were measured with (UFF reference or response direction -3 instead of 3); the shapes "
            "are not mass-normalised")
