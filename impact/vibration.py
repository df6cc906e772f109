"""Frame vibration after impact: half-sine spectrum, modal amplitudes, E1, and
mode shapes at arbitrary face points (docs/equations.rst §5-7, seed eq. 3).

Mode shapes at an impact point
------------------------------
The identified shapes are known at the model's FACE points only; an impact
anywhere on the face needs phi_jk in between.  :class:`FaceShapes` interpolates
them with a **thin-plate-spline radial basis function** (scipy's
``RBFInterpolator``, kernel ``thin_plate_spline``, linear polynomial tail, no
smoothing).  Why this one:

* it is exact at the measured points (an interpolant, not a fit), so a
  prediction at a model point uses the identified shape itself;
* it is the minimum-bending-energy surface through the points, the natural
  model of a plate-like deflection shape, and is smooth (C^1) between them;
* it needs no grid (face points of a hammer test are scattered) and it
  reproduces linear fields exactly, so a shape that varies linearly (a
  rigid-like tilt of the head, a torsion mode's linear variation across the
  face) is carried out to the rim without overshoot;
* it is deterministic, parameter-free (no shape parameter to tune, unlike
  multiquadrics) and cheap: ~50 points give a 50 x 50 solve once, then
  one matrix product per batch of impact points.

Degenerate layouts: face points on one line (a centreline-only test) are
interpolated along that line with a natural cubic spline (the 1-D polyharmonic
spline) and taken as constant across it; a single face point gives its shape
everywhere.  No face point, or two face points at the same place, is refused.

References
----------
Y. Kawazoe (seed), eq. 3 and the text after it: the Fourier spectrum
S_j(2 pi f_k) of the impact force at point j and the residues r_ijk give the
amplitude of mode k at point i; Fig. 5.
J. Duchon (1977), "Splines minimizing rotation-invariant semi-norms in Sobolev
spaces": thin-plate splines.
"""
from __future__ import annotations

import numpy as np

from modalid.errors import InputError


# --------------------------------------------------------------------------- spectrum and amplitudes

def half_sine_spectrum(frequency_hz, peak_force_n, contact_time_s):
    """Fourier spectrum magnitude |S(f)| of the half-sine force pulse [N s].

    Parameters
    ----------
    frequency_hz : array_like
        f [Hz], >= 0.
    peak_force_n : array_like
        F_max [N].
    contact_time_s : array_like
        Tc [s].

    Returns
    -------
    ndarray
        |S(f)| [N s] (broadcast shape).

    Notes
    -----
    For F(t) = F_max sin(pi t / Tc) on [0, Tc] (seed eq. 3),

    .. math:: S(f) = \\frac{2 F_{max} T_c \\cos(\\pi f T_c)}{\\pi (1 - (2 f T_c)^2)}

    with the removable singularity S = F_max Tc / 2 at f = 1 / (2 Tc).  It is
    evaluated in the equivalent form, regular everywhere for f >= 0,

    .. math:: S(f) = F_{max} T_c \\, \\mathrm{sinc}((1 - u)/2) / (1 + u),
              \\quad u = 2 f T_c,

    (sinc(z) = sin(pi z)/(pi z)), since cos(pi u/2) = sin(pi (1 - u)/2).
    S(0) = 2 F_max Tc / pi = F_mean Tc, the impulse; S = 0 at f = 3 / (2 Tc).

    References
    ----------
    Kawazoe (seed), eq. 3 and the spectrum S_j(2 pi f_k) in the text.
    """
    f = np.asarray(frequency_hz, dtype=float)
    Tc = np.asarray(contact_time_s, dtype=float)
    u = 2.0 * f * Tc
    return np.abs(np.asarray(peak_force_n, dtype=float) * Tc * np.sinc(0.5 * (1.0 - u)) / (1.0 + u))


def modal_velocity_amplitude(shape_at_points, shape_at_impact, spectrum_n_s):
    """Velocity amplitude V_ik = phi_ik phi_jk |S(f_k)| of mode k at points i [m/s].

    Parameters
    ----------
    shape_at_points : array_like (n_points, n_modes)
        phi_ik at the model points [1/sqrt(kg)].
    shape_at_impact : array_like (n, n_modes)
        phi_jk at the n impact points [1/sqrt(kg)].
    spectrum_n_s : array_like (n, n_modes)
        |S(f_k)| of each impact [N s].

    Returns
    -------
    ndarray (n, n_points, n_modes)
        Signed amplitudes (the sign is the phase of mode k at point i) [m/s].

    Notes
    -----
    docs/equations.rst §6.  The free vibration of mode k after a force pulse F(t) ending at
    Tc has modal velocity amplitude phi_jk |S(f_k)| (undamped; the residue
    r_ijk = phi_ik phi_jk of the seed gives the point amplitude).

    References
    ----------
    Kawazoe (seed): "the amplitude X_ijk of k-th mode component at point i is
    obtained using the residue r_ijk of k-th mode between arbitrary point i and
    j"; Fig. 5.
    """
    pi = np.asarray(shape_at_points, dtype=float)
    pj = np.asarray(shape_at_impact, dtype=float) * np.asarray(spectrum_n_s, dtype=float)
    return pi[None, :, :] * pj[:, None, :]


def modal_displacement_amplitude(velocity_amplitude_m_per_s, frequency_hz):
    """Displacement amplitude X_ik = V_ik / (2 pi f_k) [m], from V_ik [m/s] and f_k [Hz].

    docs/equations.rst §6; the seed's amplitude X_ijk of mode k at point i (Kawazoe, seed,
    text after eq. 3; Fig. 5).
    """
    return np.asarray(velocity_amplitude_m_per_s, dtype=float) / (2.0 * np.pi * np.asarray(frequency_hz, dtype=float))


def vibration_energy(shape_at_impact, spectrum_n_s):
    """Energy E1 left in the frame's vibration after impact [J].

    Parameters
    ----------
    shape_at_impact : array_like (..., n_modes)
        phi_jk at the impact point [1/sqrt(kg)].
    spectrum_n_s : array_like (..., n_modes)
        |S(f_k)| [N s].

    Returns
    -------
    ndarray (...)
        E1 [J].

    Notes
    -----
    docs/equations.rst §7:

    .. math:: E_1 = \\tfrac12 \\sum_k \\phi_{jk}^2 S(f_k)^2

    the kinetic energy of the modal velocities phi_jk S(f_k).  It equals the
    seed's "amplitude distribution of the vibration velocity and the mass
    distribution along the racket frame", (1/2) sum_i m_i V_ik^2, for
    mass-normalised shapes (sum_i m_i phi_ik^2 = 1).  An impact on a node of
    every mode (phi_jk = 0) gives E1 = 0.

    References
    ----------
    Kawazoe (seed), "the energy loss E_1 due to racket vibrations".
    """
    a = np.asarray(shape_at_impact, dtype=float) * np.asarray(spectrum_n_s, dtype=float)
    return 0.5 * np.sum(a * a, axis=-1)


# --------------------------------------------------------------------------- shapes at face points

#: the most face points the shapes are interpolated from (a thin-plate spline is an n x n dense solve)
MAX_FACE_POINTS = 5000


class _Polyharmonic:
    """Interpolating polyharmonic spline with a linear tail (no smoothing), over points of 1 or 2 dimensions.

    The interpolant of :class:`scipy.interpolate.RBFInterpolator` with ``degree=1`` and
    ``smoothing=0`` (the same linear system, written here in NumPy so that a prediction
    does not import scipy.interpolate: a third of its start-up).

    Notes
    -----
    With kernel phi(r) = r^2 log r (``"thin_plate_spline"``) or r^3 (``"cubic"``),
    the interpolant s(x) = sum_i w_i phi(|x - x_i|) + c_0 + c^T x solves

    .. math:: \\begin{bmatrix} K & P \\\\ P^T & 0 \\end{bmatrix}
              \\begin{bmatrix} w \\\\ c \\end{bmatrix} = \\begin{bmatrix} f \\\\ 0 \\end{bmatrix},
              \\quad K_{ij} = \\phi(|x_i - x_j|),\\ P = [1, x]

    (Duchon 1977; Wahba, *Spline Models for Observational Data*, 1990, ch. 2).  The
    monomials are taken in coordinates shifted to the centre of the points and scaled
    by their half-range, as SciPy does, for the conditioning.
    """

    def __init__(self, x, values, kernel):
        self._x = np.asarray(x, dtype=float)
        self._kernel = kernel
        lo, hi = self._x.min(axis=0), self._x.max(axis=0)
        self._shift = (lo + hi) / 2
        scale = (hi - lo) / 2
        self._scale = np.where(scale > 0, scale, 1.0)
        n, p = len(self._x), self._x.shape[1] + 1
        a = np.zeros((n + p, n + p))
        a[:n, :n] = self._phi(self._x)
        a[:n, n:] = self._poly(self._x)
        a[n:, :n] = a[:n, n:].T
        f = np.asarray(values, dtype=float).reshape(n, -1)
        rhs = np.zeros((n + p, f.shape[1]))
        rhs[:n] = f
        coef = np.linalg.solve(a, rhs)
        self._w, self._c = coef[:n], coef[n:]

    def _poly(self, x):
        return np.column_stack([np.ones(len(x)), (x - self._shift) / self._scale])

    def _phi(self, x):
        r2 = np.zeros((len(x), len(self._x)))
        for k in range(x.shape[1]):
            d = np.subtract.outer(x[:, k], self._x[:, k])
            d *= d
            r2 += d
        if self._kernel == "cubic":
            return r2 * np.sqrt(r2)
        out = np.log(np.where(r2 > 0, r2, 1.0))       # r^2 log r = r^2 log(r^2) / 2, 0 at r = 0
        out *= r2
        out *= 0.5
        return out

    def __call__(self, x, chunk=20_000):
        x = np.asarray(x, dtype=float)
        out = np.empty((len(x), self._w.shape[1]))
        for i in range(0, len(x), chunk):      # the (chunk, n) kernel matrix bounds the memory
            xi = x[i:i + chunk]
            out[i:i + chunk] = self._phi(xi) @ self._w + self._poly(xi) @ self._c
        return out


class FaceShapes:
    """Mode shapes interpolated over the face from a modal model's face points.

    Parameters
    ----------
    point_xy_m : array_like (n_face, 2)
        Face point coordinates [m].
    mode_shape : array_like (n_face, n_modes)
        phi at those points [1/sqrt(kg)].

    Call it with points (n, 2) [m] to get phi (n, n_modes).  See the module
    docstring for the method and its degenerate cases.
    """

    def __init__(self, point_xy_m, mode_shape):
        xy = np.asarray(point_xy_m, dtype=float).reshape(-1, 2)
        if xy.shape[0] == 0:
            raise InputError("the modal model has no face points to interpolate the mode shapes from",
                             place="group /modal")
        phi = np.asarray(mode_shape, dtype=float).reshape(xy.shape[0], -1)
        if len(xy) > MAX_FACE_POINTS:      # work bounded before it starts: the spline is an n x n solve
            raise InputError(f"{len(xy)} face points: the thin-plate spline through them is a {len(xy)} x "
                             f"{len(xy)} solve, more than the {MAX_FACE_POINTS} points this toolkit interpolates "
                             f"(a roving-hammer test has tens to a few hundred): thin the points table",
                             place="group /modal")
        d = np.sqrt(((xy[:, None, :] - xy[None, :, :]) ** 2).sum(-1)) + np.eye(len(xy))
        if np.any(d < 1e-9):
            i, j = np.argwhere(d < 1e-9)[0]
            raise InputError(f"face points {i} and {j} have the same coordinates", place="group /modal")
        self.n_modes = phi.shape[1]
        self._xy, self._phi = xy, phi
        self._mode = "constant"
        if len(xy) >= 2:
            c = xy.mean(axis=0)
            _, sv, vt = np.linalg.svd(xy - c, full_matrices=False)
            self._centre = c
            self._dir = vt[0]
            if len(xy) >= 3 and sv[1] > 1e-6 * sv[0]:
                self._mode = "tps"
                self._rbf = _Polyharmonic(xy, phi, "thin_plate_spline")
            else:
                self._mode = "line"
                s = (xy - c) @ self._dir
                # 1-D polyharmonic r^3 + linear tail = natural cubic spline
                self._rbf = _Polyharmonic(s[:, None], phi, "cubic")

    @property
    def method(self) -> str:
        """"tps" (thin-plate spline), "line" (1-D natural cubic spline) or "constant"."""
        return self._mode

    def __call__(self, xy_m) -> np.ndarray:
        xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
        if self._mode == "constant" or len(xy) == 0:
            return np.broadcast_to(self._phi[0], (len(xy), self.n_modes)).copy()
        if self._mode == "tps":
            return self._rbf(xy)
        s = (xy - self._centre) @ self._dir
        return self._rbf(s[:, None])


def face_shapes(modal) -> FaceShapes:
    """The :class:`FaceShapes` interpolator of a :class:`modalid.data.ModalModel`."""
    mask = modal.face_mask
    return FaceShapes(modal.point_xy_m[mask], modal.mode_shape[mask])


def shapes_at(modal, props, xy_m) -> np.ndarray:
    """Mode shapes phi_jk at arbitrary face points (n, 2) [m] -> (n, n_modes) [1/sqrt(kg)].

    Parameters
    ----------
    modal : modalid.data.ModalModel or None
        None (a rigid frame) gives an (n, 0) array.
    props : modalid.data.Properties or None
        When given, points outside the head ellipse get NaN.
    xy_m : array_like (n, 2)
        Impact points [m].

    Notes
    -----
    Thin-plate-spline interpolation of the face points (see the module
    docstring); exact at the face points.
    """
    xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
    if modal is None:
        return np.zeros((len(xy), 0))
    phi = face_shapes(modal)(xy)
    if props is not None:
        phi[~props.on_face(xy[:, 0], xy[:, 1])] = np.nan
    return phi
