"""Structural dynamic modification (SDM) of a racket's modal model by point masses.

The racket's motion out of the string plane is written in its modal coordinates q: the
three rigid-body modes of the free racket, built from its properties (mass-normalised),

.. math::

    \\psi_1 = 1/\\sqrt{M}, \\quad \\psi_2 = (x - x_G)/\\sqrt{I_{GY}}, \\quad
    \\psi_3 = y/\\sqrt{I_{GX}}

(translation along z, rotation about the cross axis through the CG, rotation about the
long axis), and the N identified flexible modes phi_k (mass-normalised, [1/sqrt(kg)]),
w(x, y, t) = sum_r psi_r(x, y) q_r(t).  In these coordinates the racket's mass matrix is
the identity and its stiffness diag(0, 0, 0, omega_1^2, ..., omega_N^2).  Point masses
m_i at (x_i, y_i) add the kinetic energy (1/2) sum_i m_i w(x_i, y_i)^2, so

.. math::

    \\tilde M = I + \\sum_i m_i \\, \\psi(x_i, y_i) \\psi(x_i, y_i)^T, \\qquad
    \\tilde K = \\mathrm{diag}(0, 0, 0, \\omega_1^2, \\dots, \\omega_N^2),

and the modified racket's modes solve :math:`\\tilde K v = \\lambda \\tilde M v` (a
symmetric-definite eigenproblem of size N + 3; scipy.linalg.eigh, v^T M~ v = 1).  Three
eigenvalues are zero (the rigid-body modes of the modified racket); the other N give the
new natural frequencies f'_k = sqrt(lambda_k) / (2 pi) and, at the model points, the new
mass-normalised shapes phi' = [psi phi] v_k.  The rigid-body modes must be in the basis:
a mass moves the CG and the nodes, and a new flexible mode is orthogonal to the new
rigid-body motion only through its rigid-body components.  The shapes at a mass's point
come from the one shape field of the predictions (:mod:`impact.shapes`: through every model
point, face and frame; exact at them).  Each new frequency carries two estimated errors:
the truncation's (below) and the shape's at the masses (:func:`shape_frequency_error`).

Damping: the modal damping of the racket, C~ = diag(0, 0, 0, 2 zeta_k omega_k), is
carried into the new modes by its diagonal projection, zeta'_k = v_k^T C~ v_k /
(2 omega'_k) (the off-diagonal coupling is neglected: light damping).

Truncation (residual flexibility).  The basis holds the N identified modes: the modes above
the highest identified frequency are left out, and with them their flexibility at the masses'
points, R.  On the N modes alone the result is their Rayleigh-Ritz approximation, every new
frequency an upper bound -- 1.3-1.6 % too high for 15 g of tape at 3 and 9 o'clock with modes
to 2 kHz, where a point inertia loads a twisting frame.  R is estimated at the masses
(:mod:`impact.whatif.residual`) and added as r static pseudo-coordinates [MacNeal1971]: with
R = U diag(s) U^T, coordinates p whose displacement at the masses is c_j u_j p_j and whose
stiffness is c_j^2 / s_j, so that a static force f at the masses deflects them by R f on top of
the identified modes (c_j = 1 / sqrt(u_j^T diag(m) u_j) keeps the masses' block at 1, whatever
the size of R: :func:`modification_basis`).  Their own mass is the racket's moving in those
static deflections, M_r = F^T R_2 F with F = U C S^-1 their static forces and R_2 the
second-order term of the left-out modes (sum of phi phi^T / omega^4: the residual inertia
[Rubin1975]), zero where R comes from the asymptotic laws:

.. math::

    \\psi = [\\psi_{rigid}\\; \\phi\\; U C], \\quad
    \\tilde M = \\mathrm{diag}(I_{3+N}, M_r) + \\sum_i m_i \\psi_i \\psi_i^T, \\quad
    \\tilde K = \\mathrm{diag}(0_3, \\omega^2, C^2 S^{-1}).

The r extra eigenvalues are the masses on the residual flexibility alone, far above the band,
and are dropped (the N modes descending from the identified ones are kept by an assignment on
their flexible components).  Each family's estimate is uncertain by a factor (1.5 for the twist
of a fitted rod, 2 for an asymptotic law: :mod:`impact.whatif.residual`), so the truncation error
of each new frequency is its larger change when every tail is divided or multiplied by its factor.
The mass loading of mode k, epsilon_k = sum_i m_i phi_k(x_i, y_i)^2 (the added fraction of its modal
mass), measures how far the modification reaches; the first-order frequency change is
f'_k ~ f_k / sqrt(1 + epsilon_k).

References
----------
A. Sestieri, "Structural dynamic modification", Sadhana 25 (2000) 247-259: the modification
from a modal database (lumped masses, springs, dampers) and the limits of a truncated one.
P. Wallack, P. Skoog, M. Richardson, "Simultaneous structural dynamics modification (S2DM)",
Proc. IMAC VI (1988): point-mass modifications as an eigenproblem in modal coordinates.
R. H. MacNeal, "A hybrid method of component mode synthesis", Computers & Structures 1 (1971)
581-601: the residual flexibility of the left-out modes.
S. Rubin, "Improved component-mode representation for structural dynamic analysis", AIAA J. 13
(1975) 995-1006: their residual inertia.
D. J. Ewins, *Modal Testing: Theory, Practice and Application*, 2nd ed., Research Studies
Press (2000): residual terms of a truncated modal model.
"""
from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from impact.shapes import EXTRAPOLATION_M, HULL_TOLERANCE_M, shape_field
from modalid.data import ModalModel
from modalid.errors import InputError, PhysicsWarning
from impact.shape_error import field_sigma
from impact.whatif.residual import estimate as estimate_residual
from impact.twist import RodFit

N_RIGID = 3
#: pseudo-coordinates of the residual flexibility below this fraction of its largest eigenvalue are dropped
RESIDUAL_RANK_RTOL = 1e-8
#: ... and those that change the top frequency by less than this, relative (m s omega_N^2): nothing to add,
#: and their stiffness 1 / (m s) would be over 1e6 omega_N^2, where eigh's absolute error (eps ||K~||) spoils
#: the frequencies below
RESIDUAL_MIN_EFFECT = 1e-6
#: a mass farther than this from every model point has extrapolated shapes (a warning) [m]
EXTRAPOLATION_WARNING_M = EXTRAPOLATION_M
#: a mass outside the model points' convex hull by more than this has extrapolated shapes [m]
HULL_TOLERANCE_M = HULL_TOLERANCE_M


@dataclass(frozen=True)
class Modification:
    """The result of a structural dynamic modification.

    Attributes
    ----------
    modal : ModalModel or None
        The modified modal model (the same points; new frequencies, damping, shapes).
    base_index : ndarray of int (n_modes,)
        For each new mode, the identified mode it descends from.
    mass_loading : ndarray (n_modes,)
        epsilon_k = sum_i m_i phi_k(x_i, y_i)^2 of each identified mode [-].
    n_basis : int
        Size of the modal basis (3 rigid-body + N identified modes).
    highest_mode_hz : float
        The highest identified frequency: the truncation of the basis [Hz] (NaN without modes).
    truncation_error : ndarray (n_modes,)
        Estimated relative frequency error of each new mode from the truncation [-], >= 0, either
        way: the larger change of the frequency when each family's estimated residual is divided or
        multiplied by its factor (:data:`impact.whatif.residual.ROD_FACTOR`, ``LAW_FACTOR``).
    shape_error : ndarray (n_modes,)
        Estimated standard deviation of each new frequency, relative [-], from the error of the
        interpolated shapes at the masses (:func:`shape_frequency_error`).
    coordinates : ndarray (3 + N + r, n_modes)
        The new modes in the modification's basis (:func:`modification_basis`): 3 rigid-body, N
        identified, r residual pseudo-coordinates; v^T M~ v = I.
    near_image : ndarray of bool (n_masses,)
        For each mass given (zero ones included), True when its nearest point of the shape field is a
        mirror image of a measured point across the long axis (:mod:`impact.mirror`), not a measured point.
    extrapolated : ndarray of bool (n_masses,)
        For each mass given (zero ones included, always False), True when its shapes are extrapolated (farther than
        :data:`EXTRAPOLATION_WARNING_M` from every point of the field, or outside their hull): its
        ``shape_error`` says nothing of how far off they are.
    twist_tail : str or None
        Where the twist family's residual came from: "rod" (a rod fitted to the twist modes,
        :mod:`impact.twist`), "law" (the asymptotic law), "none" (no twist mode); None: no residual.
    rod : impact.twist.RodFit or None
        The rod fitted to the twist modes, used or not (its ``ok``).
    """

    modal: ModalModel | None
    base_index: np.ndarray
    mass_loading: np.ndarray
    n_basis: int
    highest_mode_hz: float
    truncation_error: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    shape_error: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    coordinates: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))
    near_image: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, bool))
    extrapolated: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, bool))
    twist_tail: str | None = None
    rod: RodFit | None = None


def rigid_shapes(props, xy_m) -> np.ndarray:
    """Mass-normalised rigid-body shapes at points (n, 2) [m] -> (n, 3) [1/sqrt(kg)].

    Translation 1/sqrt(M), rotation about the cross axis (x - x_G)/sqrt(I_GY), rotation
    about the long axis y/sqrt(I_GX) (module doc).
    """
    xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
    return np.column_stack([np.full(len(xy), 1.0 / np.sqrt(props.mass_kg)),
                            (xy[:, 0] - props.cg_from_butt_m) / np.sqrt(props.inertia_cg_kg_m2),
                            xy[:, 1] / np.sqrt(props.inertia_long_axis_kg_m2)])


def extrapolated(modal, xy_m) -> np.ndarray:
    """True where a point (n, 2) [m] lies outside the model points' convex hull by more than
    :data:`HULL_TOLERANCE_M`, or farther than :data:`EXTRAPOLATION_WARNING_M` from every
    model point: its shapes are extrapolated (:meth:`impact.shapes.ShapeField.extrapolated`)."""
    return shape_field(modal).extrapolated(xy_m)


def shapes_at_points(modal, props, xy_m, *, warn=True, field=None) -> np.ndarray:
    """Flexible mode shapes at the masses' points (n, 2) [m] -> (n, n_modes) [1/sqrt(kg)].

    The one shape field of the predictions (:class:`impact.shapes.ShapeField`): the face
    spline inside the face points, the spline through every model point (face and frame) at
    the rim, along the long axis on the shaft and handle.  A point outside the model points
    (:func:`extrapolated`) gives a PhysicsWarning: extrapolated shapes can be far off
    (docs/whatif.rst measures it).  ``field``: the model's field when the caller has built it.
    """

    xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
    field = shape_field(modal, props) if field is None else field
    out = field(xy)
    if warn:
        near = field.nearest_m(xy)
        for (x, y), ext, d in zip(xy, field.extrapolated(xy), near):
            if ext:
                warnings.warn(f"the mass at ({x:g}, {y:g}) m lies outside the points of /modal (nearest "
                              f"{d * 1e3:.0f} mm away): its mode shapes there are extrapolated and can be far "
                              f"off (measure a frame or handle point there)", PhysicsWarning, stacklevel=3)
    return out


def modify(modal, props, masses, *, warn=True, residual=True) -> Modification:
    """Add point masses to a modal model by SDM in modal coordinates (module doc).

    Parameters
    ----------
    modal : modalid.data.ModalModel or None
        Mass-normalised identified modes; None or no modes: nothing to modify.
    props : modalid.data.Properties
        The racket's properties before the edit (its rigid-body modes).
    masses : sequence of impact.whatif.masses.PointMass
        The masses; zero masses are skipped (they change nothing).
    warn : bool
        Warn about extrapolated shapes.
    residual : bool
        Add the estimated residual flexibility of the left-out modes (:mod:`impact.whatif.residual`);
        False: the identified modes alone (the Rayleigh-Ritz upper bounds).

    Returns
    -------
    Modification

    Raises
    ------
    InputError
        Shapes that are not mass-normalised.
    """
    given = list(masses)
    masses = [m for m in given if m.mass_kg > 0]
    if modal is None or modal.n_modes == 0:
        return Modification(modal, np.zeros(0, int), np.zeros(0), N_RIGID, float("nan"))
    n = modal.n_modes
    f_max = float(np.max(modal.natural_frequency_hz))
    if not modal.mass_normalised:
        raise InputError("the mode shapes are not mass-normalised (no driving point), so masses cannot be "
                         "added to them; refit with a driving point", place="group /modal")
    if not masses:
        return Modification(modal, np.arange(n), np.zeros(n), N_RIGID + n, f_max, np.zeros(n), np.zeros(n))
    mk = np.array([m.mass_kg for m in masses])
    xy = np.array([[m.x_m, m.y_m] for m in masses])
    field = shape_field(modal, props)            # one field for the shapes at the masses and the residual
    phi_m = shapes_at_points(modal, props, xy, warn=warn, field=field)
    omega = 2 * np.pi * np.asarray(modal.natural_frequency_hz, float)
    tail = estimate_residual(field, modal, props, xy) if residual else None
    # the estimate, and each family's tail divided and multiplied by its factor (the truncation error)
    bases = [modification_basis(modal, props, xy, phi_m, residual=tail, mass_kg=mk, field=field, scale=k)
             for k in ((0, -1, 1) if tail is not None else (0,))]
    solved = [_solve(b_psi, mk, omega, n, stiffness, own) for b_psi, _, stiffness, own in bases]
    psi, at_points = bases[0][:2]
    omega_new, vec = solved[0]
    damping = np.concatenate([np.zeros(N_RIGID), 2 * np.asarray(modal.damping_ratio, float) * omega,
                              np.zeros(psi.shape[1] - N_RIGID - n)])
    zeta_new = np.einsum("ik,i,ik->k", vec, damping, vec) / (2 * omega_new)
    # which identified mode each new one descends from: the assignment maximising |v| in the flexible rows
    rows, cols = optimize.linear_sum_assignment(-np.abs(vec[N_RIGID:N_RIGID + n, :]))
    base = np.empty(n, int)
    base[cols] = rows
    sign = np.sign(vec[N_RIGID + base, np.arange(n)])
    vec = vec * np.where(sign == 0, 1.0, sign)[None, :]
    shape_new = at_points @ vec
    # the same points and any other attribute of the group; the fit's extras (residues,
    # residual terms) describe the measured racket, not this one
    new = dataclasses.replace(modal, natural_frequency_hz=omega_new / (2 * np.pi), damping_ratio=zeta_new,
                              mode_shape=shape_new, mass_normalised=True, extras={})
    loading = (phi_m ** 2 * mk[:, None]).sum(axis=0)
    u = psi @ vec                                                            # new shapes at the masses
    trunc = (np.max([np.abs(w / omega_new - 1) for w, _ in solved[1:]], axis=0) if len(solved) > 1
             else np.zeros(n))
    sigma = field_sigma(modal.point_xy_m, modal.mode_shape, modal.face_mask, xy)
    shape = shape_frequency_error(mk, u, vec[N_RIGID:N_RIGID + n], sigma)
    at = np.array([[m.x_m, m.y_m] for m in given])                      # every mass given, zero ones too
    near_image = field.mirrored_mask[np.argmin(((at[:, None, :] - field.point_xy_m[None]) ** 2).sum(-1), axis=1)]
    far = field.extrapolated(at) & np.array([m.mass_kg > 0 for m in given])       # a zero mass changes nothing
    return Modification(new, base, loading, N_RIGID + n, f_max, trunc, shape, vec, near_image, far,
                        None if tail is None else tail.twist.source, None if tail is None else tail.rod)


def modification_basis(modal, props, xy_m, phi_at_masses=None, *, residual=True, mass_kg=None, field=None,
                       scale=0):
    """The modification's basis at the masses and at the model points, and its pseudo-coordinates' stiffness and mass.

    The rigid-body modes (:func:`rigid_shapes`), the N identified modes and r static
    pseudo-coordinates of the residual R at the masses (:mod:`impact.whatif.residual`; module doc).
    With R = U diag(s) U^T, pseudo-coordinate j has the shape c_j u_j at the masses, c_j R_pm u_j / s_j
    at the model points, the stiffness c_j^2 / s_j (a static flexibility s_j u_j u_j^T) and the mass
    block C S^-1 U^T R_2 U S^-1 C of the racket's own mass moving in those static shapes (R_2 the
    second-order term), scaled by c_j = 1 / sqrt(u_j^T diag(m) u_j) so that the masses' block is 1 and
    the eigenproblem stays well conditioned however small R is.  An s_j below :data:`RESIDUAL_RANK_RTOL`
    of the largest, or one whose frequency change m s_j omega_N^2 is below :data:`RESIDUAL_MIN_EFFECT`,
    is dropped.

    Parameters
    ----------
    residual : bool or impact.whatif.residual.Residual
        True: estimate it here; False or None: none (the identified modes alone); a Residual: that one.
    mass_kg : (n_masses,), optional   the masses (default 1 kg each) [kg]
    field : impact.shapes.ShapeField, optional   the model's field when the caller has built it
    scale : int
        Each family's tail times its factor ** scale (:meth:`impact.whatif.residual.Residual.scaled`).

    Returns
    -------
    psi : ndarray (n_masses, 3 + N + r)        at the masses [1/sqrt(kg)]
    at_points : ndarray (n_points, 3 + N + r)  at the model points [1/sqrt(kg)]
    stiffness : ndarray (r,)                   of the pseudo-coordinates [1/s^2]
    pseudo_mass : ndarray (r, r)               the racket's own mass in them [-]
    """
    xy = np.asarray(xy_m, float).reshape(-1, 2)
    field = shape_field(modal, props) if field is None else field
    phi_m = shapes_at_points(modal, props, xy, warn=False, field=field) if phi_at_masses is None else phi_at_masses
    mk = np.ones(len(xy)) if mass_kg is None else np.asarray(mass_kg, float)
    omega = 2 * np.pi * np.asarray(modal.natural_frequency_hz, float)
    if residual is True:
        residual = estimate_residual(field, modal, props, xy)
    if residual is None or residual is False:
        r_mm = r_2 = np.zeros((len(xy), len(xy)))
        r_pm = np.zeros((len(modal.point_xy_m), len(xy)))
    else:
        r_mm, r_pm, r_2 = residual.scaled(scale)
    s, vecs = np.linalg.eigh(0.5 * (r_mm + r_mm.T))
    m_dir = (vecs ** 2 * mk[:, None]).sum(axis=0)                     # u_j^T diag(m) u_j [kg]
    keep = np.zeros(s.size, bool)
    if s.size and s.max() > 0:
        keep = (s > RESIDUAL_RANK_RTOL * float(s.max())) & (m_dir * s * float(omega.max()) ** 2 > RESIDUAL_MIN_EFFECT)
    u, s, c = vecs[:, keep], s[keep], 1.0 / np.sqrt(m_dir[keep])
    psi = np.hstack([rigid_shapes(props, xy), phi_m, u * c])
    at_points = np.hstack([rigid_shapes(props, modal.point_xy_m), modal.mode_shape, r_pm @ u * (c / s)])
    force = u * (c / s)                                                # the static forces of the pseudo-coordinates
    pseudo_mass = force.T @ (0.5 * (r_2 + r_2.T)) @ force
    return psi, at_points, c ** 2 / s, pseudo_mass


def _solve(psi, mk, omega, n, stiffness, pseudo_mass=None):
    """(omega', v): the N new modes of the modified racket in the basis ``psi`` (module doc)."""
    n_res = psi.shape[1] - N_RIGID - n
    own = np.zeros((n_res, n_res)) if pseudo_mass is None else np.asarray(pseudo_mass, float)
    m_tilde = linalg.block_diag(np.eye(N_RIGID + n), own) + (psi.T * mk) @ psi
    k_tilde = np.diag(np.concatenate([np.zeros(N_RIGID), omega ** 2, np.asarray(stiffness, float)]))
    lam, vec = linalg.eigh(k_tilde, m_tilde)
    lam, vec = lam[N_RIGID:], vec[:, N_RIGID:]
    # the N modes descending from the identified ones (the others are the masses on the residual
    # flexibility alone, high above the identified band): the assignment on the flexible rows
    _, cols = optimize.linear_sum_assignment(-np.abs(vec[N_RIGID:N_RIGID + n, :]))
    cols = np.sort(cols)
    lam, vec = lam[cols], vec[:, cols]
    if np.any(lam <= 0):   # pragma: no cover - M~ is positive definite and K~ has rank N + r
        raise InputError("the modified modal model has a non-positive eigenvalue", place="group /modal")
    return np.sqrt(lam), vec


def shape_frequency_error(mass_kg, new_at_masses, flexible_vec, sigma) -> np.ndarray:
    """Estimated relative standard deviation of the new frequencies from the shapes at the masses [-].

    Notes
    -----
    An error e_ik of identified shape k at mass i changes M~ by m_i (psi_i e_i^T + e_i psi_i^T), so
    (Rayleigh) df_j / f_j = -sum_i m_i u_ij sum_k v_kj e_ik (u_ij = psi_i . v_j, the new shape at
    the mass; v_kj the flexible rows of the eigenvector).  With e_ik of standard deviation
    sigma_ik (:func:`impact.shape_error.field_sigma`), independent across the modes k and fully
    correlated across the masses (tape pieces close together err together):
    sd_j = sqrt(sum_k (sum_i m_i |u_ij| |v_kj| sigma_ik)^2).
    """
    m = np.asarray(mass_kg, float)[:, None, None]
    u = np.abs(np.asarray(new_at_masses, float))[:, None, :]          # (i, 1, j)
    v = np.abs(np.asarray(flexible_vec, float))[None, :, :]           # (1, k, j)
    s = np.asarray(sigma, float)[:, :, None]                          # (i, k, 1)
    return np.sqrt(((m * u * v * s).sum(axis=0) ** 2).sum(axis=0))
