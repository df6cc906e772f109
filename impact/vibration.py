"""Frame vibration after impact: half-sine spectrum, modal amplitudes, E1, and
mode shapes at arbitrary face points (docs/equations.rst §5-7, seed eq. 3).

Mode shapes at an impact point
------------------------------
The identified shapes are known at the model's FACE points only; an impact
anywhere on the face needs phi_jk in between.  :class:`impact.shapes.FaceShapes` interpolates
them with a **thin-plate-spline radial basis function** (the interpolant of scipy's
``RBFInterpolator``, kernel ``thin_plate_spline``, linear polynomial tail, no
smoothing, solved in NumPy: :class:`impact.shapes._Polyharmonic`).  Why this one:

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

The predictions call it through :func:`face_shapes`, the one shape field of
:mod:`impact.shapes`: this spline inside the face points, blended towards the
rim into the same spline through every measured point, face and frame.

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

# the face spline (FaceShapes) lives with the shape field in impact.shapes; re-exported here
from impact.shapes import MAX_FACE_POINTS, FaceShapes, shape_field  # noqa: E402,F401


def face_shapes(modal, props=None):
    """The shapes at impact points of a :class:`modalid.data.ModalModel`: its one shape field (with the racket's
    properties ``props``, resting on the fitted rod's twist: :func:`impact.shapes.shape_field`).

    :class:`impact.shapes.ShapeField` through every point of the model, face and frame: the
    :class:`impact.shapes.FaceShapes` spline through the face points inside them (unchanged there), the
    frame points towards the rim.  Called with points (n, 2) [m] like :class:`impact.shapes.FaceShapes`.
    """
    return shape_field(modal, props)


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
    The one shape field (:func:`face_shapes`, :mod:`impact.shapes`): the
    thin-plate spline through the face points inside them, every measured
    point towards the rim; exact at every model point.
    """
    xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
    if modal is None:
        return np.zeros((len(xy), 0))
    phi = face_shapes(modal, props)(xy)
    if props is not None:
        phi[~props.on_face(xy[:, 0], xy[:, 1])] = np.nan
    return phi
