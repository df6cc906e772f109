"""The twist of a racket: a free rod fitted to its identified twist modes (above the band, between the points).

Lead tape at 3 and 9 o'clock loads a twisting frame, and what a modal model leaves out there is the
flexibility of its twist modes above the highest identified one (:mod:`impact.whatif.residual`).  An
asymptotic law read from 2-7 identified modes gets it within a factor 0.6-1.6 only, because a
racket's twist family interleaves head modes with shaft and handle modes.  A racket twists as a rod
(w = y theta(x), docs/whatif.rst), so this module fits one: a free rod of rotary inertia j(x) [kg m]
and torsional stiffness GJ(x) [N m^2] whose first modes are the identified twist modes, and takes
its own modes above them as the left-out ones.  Its twist of the identified modes, theta_k(x), is
also the trend the shape field rests on between and beyond the measured points (:class:`TwistTrend`,
:func:`impact.shapes.shape_field`, docs/shapes.rst).

Method
------
log j and log GJ are piecewise linear between :data:`KNOTS` knots evenly spaced along the racket,
the rod is :data:`N_ELEMENTS` linear finite elements (consistent mass), and the knot values are
found by least squares (:func:`levenberg_marquardt`, exact Jacobian from the eigen-derivatives, Notes) on

* the identified twist frequencies, :data:`FREQUENCY_WEIGHT` log(omega_k / omega_k,id);
* their mass-normalised shapes at the measured points off the long axis, y_p theta_k(x_p) - phi_pk,
  over the largest |phi|;
* the polar moment of inertia, :data:`INERTIA_WEIGHT` log(integral of j / I_GX);
* smoothness: :data:`SMOOTHING` times the second differences of the log knot values.

The modes are fitted one more at a time from a uniform rod with the first frequency (each fit
starts from the last), which keeps each identified mode on the rod's mode of the same order.  The
fit is used only when it reproduces every identified frequency within :data:`FREQUENCY_FIT_TOL`
and the shapes within :data:`SHAPE_FIT_TOL` (:attr:`RodFit.ok`); a twist mode that the identification
missed breaks the order, and the fit mostly fails (docs/whatif.rst: refused in 37 of 55 such cases).

On the finite-element racket truths of the tests (four variants not in sample_data, modes to 1,
1.4 and 2 kHz) the fitted rod's tail at the head's centre is within 0.88-1.25 of the truth's,
where the asymptotic law gives 0.63-1.57 (``python -m tests.support.rod_tail``).

Notes
-----
With K(p), M(p) the rod's matrices, K v_k = lambda_k M v_k, v^T M v = I, and an element value q
(its GJ_e or j_e, on which K or M depend linearly):

.. math::

    \\frac{\\partial \\lambda_k}{\\partial q} = v_k^T (K_q - \\lambda_k M_q) v_k, \\qquad
    \\frac{\\partial v_k}{\\partial q} = \\sum_{r \\ne k} v_r
        \\frac{v_r^T (K_q - \\lambda_k M_q) v_k}{\\lambda_k - \\lambda_r} - \\frac{1}{2} v_k v_k^T M_q v_k

(the modal expansion over all the rod's modes, exact for the discrete rod; R. B. Nelson, AIAA J.
14 (1976) 1201-1205, and R. L. Fox, M. P. Kapoor, AIAA J. 6 (1968) 2426-2429).

References
----------
L. Meirovitch, *Fundamentals of Vibrations*, McGraw-Hill (2001), ch. 8: the free-free rod.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np


#: knots of log j and log GJ, evenly spaced from the butt to the tip
KNOTS = 11
#: linear elements of the rod
N_ELEMENTS = 60
#: weight of the log frequency residuals
FREQUENCY_WEIGHT = 3.0
#: weight of the log polar inertia residual
INERTIA_WEIGHT = 5.0
#: weight of the second differences of the log knot values
SMOOTHING = 1e-2
#: the fit is used only if every identified frequency is reproduced within this (relative) ...
FREQUENCY_FIT_TOL = 0.01
#: ... and the shapes within this (RMS over the largest |phi|)
SHAPE_FIT_TOL = 0.1
#: evaluations of the residuals at most per mode added (a good fit takes 6-60 on the tests' rackets)
MAX_EVALUATIONS = 150
#: a fit whose frequencies are this far off after a mode is added is abandoned (not ok)
ABANDON_MISFIT = 0.05
#: fewer identified twist modes than this say too little of the rod
MIN_MODES = 2
#: measured points nearer the long axis than this say nothing of the twist [m]
TWIST_POINT_M = 0.01
#: model points within this of the long axis (|y|) say nothing about which family a mode is of [m]
AXIS_M = 0.005


@dataclass(frozen=True)
class Rod:
    """A free rod and its elastic modes.

    Attributes
    ----------
    edges_m : (N_ELEMENTS + 1,)            the element edges from the butt [m]
    inertia_kg_m : (N_ELEMENTS,)           rotary inertia j of each element [kg m]
    torsion_stiffness_n_m2 : (N_ELEMENTS,) GJ of each element [N m^2]
    omega_rad_s : (n_nodes - 1,)           the elastic angular frequencies, ascending [rad/s]
    theta : (n_nodes, n_nodes - 1)         their mass-normalised nodal twists [1/(sqrt(kg) m)]
    """

    edges_m: np.ndarray
    inertia_kg_m: np.ndarray
    torsion_stiffness_n_m2: np.ndarray
    omega_rad_s: np.ndarray
    theta: np.ndarray

    def twist(self, x_m, modes=slice(None)) -> np.ndarray:
        """theta of the modes at x (clipped to the rod), linear between the nodes, (n, n_selected)."""
        return _interpolation(self.edges_m, x_m) @ self.theta[:, modes]


@dataclass(frozen=True)
class RodFit:
    """A rod fitted to identified twist modes (module doc).

    Attributes
    ----------
    rod : Rod
    n_fitted : int                the identified twist modes it was fitted to (its first n_fitted)
    frequency_misfit : float      the largest relative error of their frequencies [-]
    shape_misfit : float          RMS error of their shapes at the points over the largest |phi| [-]
    """

    rod: Rod
    n_fitted: int
    frequency_misfit: float
    shape_misfit: float

    @property
    def ok(self) -> bool:
        """The fit reproduces the identified modes (:data:`FREQUENCY_FIT_TOL`, :data:`SHAPE_FIT_TOL`)."""
        return self.frequency_misfit <= FREQUENCY_FIT_TOL and self.shape_misfit <= SHAPE_FIT_TOL

    def tail(self, xy_a_m, xy_b_m, order=1) -> np.ndarray:
        """sum over the rod's modes above the fitted ones of w_r(a) w_r(b) / omega_r^(2 order), (n_a, n_b).

        w_r = y theta_r(x), the mode's deflection at (x, y).  order 1: the residual flexibility [m/N];
        order 2: its second-order (residual mass) term [m s^2 / N].
        """
        a, b = np.asarray(xy_a_m, float).reshape(-1, 2), np.asarray(xy_b_m, float).reshape(-1, 2)
        up = slice(self.n_fitted, None)
        wa = self.rod.twist(a[:, 0], up) * a[:, 1:2]
        wb = self.rod.twist(b[:, 0], up) * b[:, 1:2]
        return (wa / self.rod.omega_rad_s[up] ** (2 * order)) @ wb.T


def _interpolation(edges, x_m) -> np.ndarray:
    """The matrix (n, n_nodes) of linear interpolation between the nodes at x (clipped to the rod)."""
    x = np.clip(np.asarray(x_m, float).ravel(), edges[0], edges[-1])
    e = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
    s = (x - edges[e]) / (edges[e + 1] - edges[e])
    out = np.zeros((x.size, len(edges)))
    out[np.arange(x.size), e] = 1.0 - s
    out[np.arange(x.size), e + 1] = s
    return out


def rod_matrices(edges_m, inertia_kg_m, torsion_stiffness_n_m2):
    """Stiffness [N m] and consistent mass [kg m^2] matrices of a rod of linear elements, (n_nodes, n_nodes)."""
    le = np.diff(np.asarray(edges_m, float))
    k, m = np.asarray(torsion_stiffness_n_m2, float) / le, np.asarray(inertia_kg_m, float) * le
    n = le.size + 1
    K, M = np.zeros((n, n)), np.zeros((n, n))
    i = np.arange(n - 1)
    np.add.at(K, (i, i), k)
    np.add.at(K, (i + 1, i + 1), k)
    K[i, i + 1] = K[i + 1, i] = -k
    np.add.at(M, (i, i), m / 3.0)
    np.add.at(M, (i + 1, i + 1), m / 3.0)
    M[i, i + 1] = M[i + 1, i] = m / 6.0
    return K, M


def general_eigh(K, M):
    """(lambda ascending, V with V^T M V = I) of K v = lambda M v, K symmetric, M symmetric positive definite.

    By the Cholesky factor M = L L^T: L^-1 K L^-T y = lambda y, v = L^-T y (NumPy only: a prediction that
    needs the rod does not load scipy.linalg, a tenth of a second).
    """
    Li = np.linalg.inv(np.linalg.cholesky(M))
    A = Li @ K @ Li.T
    lam, y = np.linalg.eigh(0.5 * (A + A.T))
    return lam, Li.T @ y


def levenberg_marquardt(fun, jac, p0, max_evaluations, xtol=1e-6, ftol=1e-6):
    """The parameters p minimising |fun(p)|^2 from p0 (Levenberg-Marquardt, Marquardt's scaling diag(J^T J)).

    A step solves (J^T J + mu diag(J^T J)) dp = -J^T r (mu from 1e-4); a step that lowers the sum of squares
    is taken and mu divided by 10, one that does not is refused and mu multiplied by 4.  It stops when a taken
    step changes p by less than ``xtol`` (relative) or the sum by less than ``ftol`` (relative), or after
    ``max_evaluations`` evaluations of ``fun`` (NumPy only, as :func:`general_eigh`).  (K. Levenberg, Q. Appl. Math. 2 (1944) 164-168; D. W. Marquardt, J. SIAM 11
    (1963) 431-441.)
    """
    p = np.array(p0, float)
    r = fun(p)
    cost, mu, evaluations = float(r @ r), 1e-4, 1
    J = jac(p)
    while evaluations < max_evaluations:
        A, g = J.T @ J, J.T @ r
        d = np.diag(A).copy()
        d[d <= 0] = 1.0
        evaluations += 1
        try:
            step = np.linalg.solve(A + mu * np.diag(d), -g)
            trial = p + step
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                r_new = fun(trial)
            new_cost = float(r_new @ r_new) if np.all(np.isfinite(r_new)) else np.inf
        except np.linalg.LinAlgError:     # a step so long that the rod's mass matrix is no longer positive
            new_cost = np.inf
        if new_cost < cost:
            small = np.linalg.norm(step) <= xtol * (np.linalg.norm(p) + xtol)
            flat = cost - new_cost <= ftol * cost
            p, r, cost, mu = trial, r_new, new_cost, max(mu / 10.0, 1e-12)
            if small or flat:
                break
            J = jac(p)
        else:
            mu *= 4.0
            if mu > 1e12:
                break
    return p


def rod_of(edges_m, inertia_kg_m, torsion_stiffness_n_m2) -> Rod:
    """The free rod of these element values and its elastic modes."""
    K, M = rod_matrices(edges_m, inertia_kg_m, torsion_stiffness_n_m2)
    lam, vec = general_eigh(K, M)
    return Rod(np.asarray(edges_m, float), np.asarray(inertia_kg_m, float),
               np.asarray(torsion_stiffness_n_m2, float), np.sqrt(np.clip(lam[1:], 0.0, None)), vec[:, 1:])


class _Problem:
    """The least-squares problem of :func:`fit_rod`: residuals and their exact Jacobian (module Notes)."""

    def __init__(self, length_m, inertia, omega_id, xy, phi):
        self.edges = np.linspace(0.0, length_m, N_ELEMENTS + 1)
        self.le = np.diff(self.edges)
        mid = 0.5 * (self.edges[1:] + self.edges[:-1])
        at = np.linspace(0.0, length_m, KNOTS)
        self.A = np.column_stack([np.interp(mid, at, np.eye(KNOTS)[i]) for i in range(KNOTS)])   # (nel, KNOTS)
        self.inertia, self.omega_id, self.phi = inertia, omega_id, phi
        self.P = _interpolation(self.edges, xy[:, 0]) * xy[:, 1:2]       # nodal twist -> deflection at the points
        self.scale = float(np.abs(phi).max())
        self.d2 = np.diff(np.eye(KNOTS), 2, axis=0)
        self._at = None

    def _solve(self, p, m):
        if self._at is not None and self._at[0] == m and np.array_equal(self._at[1], p):
            return self._at[2]
        j, gj = np.exp(self.A @ p[:KNOTS]), np.exp(self.A @ p[KNOTS:])
        K, M = rod_matrices(self.edges, j, gj)
        lam, V = general_eigh(K, M)
        lam[0] = 0.0                                                     # the rigid rotation
        s = self.P @ V[:, 1:m + 1]
        sign = np.sign((s * self.phi[:, :m]).sum(axis=0))
        sign[sign == 0] = 1.0
        out = (j, gj, lam, V, s * sign, sign)
        self._at = (m, p.copy(), out)
        return out

    def residuals(self, p, m):
        j, gj, lam, V, s, _ = self._solve(p, m)
        w = np.sqrt(np.maximum(lam[1:m + 1], 1e-30))
        return np.concatenate([FREQUENCY_WEIGHT * np.log(w / self.omega_id[:m]),
                               ((s - self.phi[:, :m]) / self.scale).ravel(),
                               [INERTIA_WEIGHT * np.log(np.sum(j * self.le) / self.inertia)],
                               SMOOTHING * (self.d2 @ p[:KNOTS]), SMOOTHING * (self.d2 @ p[KNOTS:])])

    def jacobian(self, p, m):
        j, gj, lam, V, _, sign = self._solve(p, m)
        k = np.arange(1, m + 1)
        a, c = V[:-1], V[1:]                                             # (nel, n_nodes): the element's two nodes
        d = a - c
        # G[e, r, k] = v_r^T K_e v_k per unit GJ_e, H[e, r, k] = v_r^T M_e v_k per unit j_e
        G = d[:, :, None] * d[:, None, k] / self.le[:, None, None]
        H = (self.le[:, None, None] / 6.0) * (2 * a[:, :, None] * a[:, None, k] + a[:, :, None] * c[:, None, k]
                                              + c[:, :, None] * a[:, None, k] + 2 * c[:, :, None] * c[:, None, k])
        lk = lam[k]
        gap = lk[None, :] - lam[:, None]                                 # (n_nodes, m): lambda_k - lambda_r
        gap[k, np.arange(m)] = np.inf                                    # r = k left out of the sums
        ek = np.arange(m)
        dlam_g = G[:, k, ek]                                             # (nel, m)
        dlam_j = -lk * H[:, k, ek]
        PV = self.P @ V                                                  # (n_pts, n_nodes)
        ds_g = np.einsum("pr,erk->pke", PV, G / gap[None])
        ds_j = (np.einsum("pr,erk->pke", PV, -lk * H / gap[None])
                - 0.5 * PV[:, k][:, :, None] * H[:, k, ek].T[None])
        ds_g *= sign[None, :, None]
        ds_j *= sign[None, :, None]
        # element values -> log knot values: d q_e / d p_i = q_e A[e, i]
        to_g, to_j = gj[:, None] * self.A, j[:, None] * self.A
        rows_f = FREQUENCY_WEIGHT * 0.5 / lk[:, None] * np.hstack([dlam_j.T @ to_j, dlam_g.T @ to_g])
        n_pts = self.P.shape[0]
        rows_s = np.hstack([(ds_j.reshape(n_pts * m, -1) @ to_j), (ds_g.reshape(n_pts * m, -1) @ to_g)]) / self.scale
        row_i = INERTIA_WEIGHT * np.concatenate([(self.le / np.sum(j * self.le)) @ to_j, np.zeros(KNOTS)])
        z = np.zeros_like(self.d2)
        smooth = SMOOTHING * np.block([[self.d2, z], [z, self.d2]])
        return np.vstack([rows_f, rows_s, row_i[None], smooth])


def fit_rod(length_m, inertia_long_axis_kg_m2, omega_id, xy_m, phi) -> RodFit:
    """The free rod fitted to identified twist modes (module doc).

    Parameters
    ----------
    length_m : float                    the racket's length [m]
    inertia_long_axis_kg_m2 : float     I_GX [kg m^2]
    omega_id : (n,)                     the identified twist modes' angular frequencies, ascending [rad/s]
    xy_m : (n_points, 2)                measured points off the long axis [m]
    phi : (n_points, n)                 the modes' mass-normalised shapes there [1/sqrt(kg)]

    Returns
    -------
    RodFit
    """
    omega_id = np.asarray(omega_id, float).reshape(-1)
    xy = np.asarray(xy_m, float).reshape(-1, 2)
    phi = np.asarray(phi, float).reshape(len(xy), -1)
    n, length, inertia = omega_id.size, float(length_m), float(inertia_long_axis_kg_m2)
    if n == 0 or phi.shape[1] != n:
        raise ValueError(f"fit_rod: {n} frequencies and {phi.shape[1]} shapes: give one shape a mode, and a mode")
    if not (np.all(np.diff(omega_id) > 0) and omega_id[0] > 0):
        raise ValueError("fit_rod: the identified frequencies must be positive and ascending")
    if not (length > 0 and inertia > 0 and np.all(np.isfinite(phi)) and np.abs(phi).max() > 0):
        raise ValueError("fit_rod: a positive length and I_GX and finite shapes, not all zero, are needed")
    prob = _Problem(length, inertia, omega_id, xy, phi)
    gj0 = inertia / length * (omega_id[0] * length / np.pi) ** 2         # the uniform rod of the first frequency
    p = np.concatenate([np.full(KNOTS, np.log(inertia / length)), np.full(KNOTS, np.log(gj0))])
    from threadpoolctl import threadpool_limits     # 61 x 61 eigenproblems: a threaded BLAS only waits on its
    with threadpool_limits(limits=1, user_api="blas"):                                           # threads
        for m in range(1, n + 1):
            p = levenberg_marquardt(lambda q: prob.residuals(q, m), lambda q: prob.jacobian(q, m), p,
                                    MAX_EVALUATIONS)
            _, _, lam, _, _, _ = prob._solve(p, m)
            if np.max(np.abs(np.sqrt(np.maximum(lam[1:m + 1], 0.0)) / omega_id[:m] - 1)) > ABANDON_MISFIT:
                break                   # the rod cannot follow these modes: no use fitting more of them
        j, gj, _, _, _, _ = prob._solve(p, n)
        rod = rod_of(prob.edges, j, gj)
    s = prob.P @ rod.theta[:, :n]
    s = s * np.where((s * phi).sum(axis=0) < 0, -1.0, 1.0)
    misfit = float(np.max(np.abs(rod.omega_rad_s[:n] / omega_id - 1)))
    shape = float(np.sqrt(np.mean((s - phi) ** 2)) / prob.scale)
    return RodFit(rod, n, misfit, shape)


def twist_family(field, point_xy_m) -> np.ndarray:
    """True for each mode whose shape is mostly odd across the long axis (a twist), (n_modes,) bool.

    The field (:class:`impact.shapes.ShapeField`) at the model points off the axis, phi(x, y), and
    at their mirror images, phi(x, -y): odd part phi(x, y) - phi(x, -y), even part the sum; a mode
    is a twist when the odd part's energy is the larger.  Without points off the axis no mode is.
    """
    xy = np.asarray(point_xy_m, float).reshape(-1, 2)
    off = xy[np.abs(xy[:, 1]) > AXIS_M]
    if not len(off):
        return np.zeros(field(xy[:1]).shape[1], bool)
    a, b = field(off), field(off * np.array([1.0, -1.0]))
    return ((a - b) ** 2).sum(axis=0) > ((a + b) ** 2).sum(axis=0)


def twist_rod(modal, props, twist) -> RodFit | None:
    """The rod fitted to a modal model's twist modes (:func:`fit_rod`), or None (the law) with
    fewer than :data:`MIN_MODES` of them, fewer than two measured points off the long axis,
    non-finite or nil shapes there, or two twist modes at one frequency.  Cached by the model's
    content (a what-if builds its modification three times)."""
    xy = np.asarray(modal.point_xy_m, float)
    off = np.abs(xy[:, 1]) > TWIST_POINT_M
    tw = np.asarray(twist, bool)
    length, inertia = float(props.length_m), float(props.inertia_long_axis_kg_m2)
    if tw.sum() < MIN_MODES or off.sum() < 2 or not (length > 0 and inertia > 0):
        return None
    omega = 2 * np.pi * np.asarray(modal.natural_frequency_hz, float)[tw]
    phi = np.asarray(modal.mode_shape, float)[off][:, tw]
    order = np.argsort(omega, kind="stable")
    if not (np.all(np.isfinite(omega)) and np.all(omega > 0) and np.all(np.isfinite(phi)) and np.abs(phi).max() > 0):
        return None
    if np.any(np.diff(np.sort(omega)) <= 0):       # two twist modes at one frequency: no rod has them
        return None
    key = (length, inertia, omega[order].tobytes(), xy[off].tobytes(), phi[:, order].tobytes())
    return _cached_rod(key, length, inertia, omega[order], xy[off], phi[:, order])


_ROD_CACHE: dict = {}


def _cached_rod(key, length, inertia, omega, xy, phi):
    if key not in _ROD_CACHE:
        if len(_ROD_CACHE) > 16:
            _ROD_CACHE.clear()
        _ROD_CACHE[key] = fit_rod(length, inertia, omega, xy, phi)
    return _ROD_CACHE[key]


@dataclass(frozen=True, eq=False)
class TwistTrend:
    """The fitted rod's twist of a modal model's twist modes, as a trend of the shape field
    (:class:`impact.shapes.ShapeField`): w = y theta_k(x) for each twist mode k (the rod's mode of the same
    order, its sign the measured shape's), nil for the other modes.  Called with x (n,) [m] it gives
    theta (n, n_modes * repeat) [1/(sqrt(kg) m)], linear between the rod's nodes; ``repeat`` for a stack
    of replicas of the modes.

    Attributes
    ----------
    nodes_m : ndarray (n_nodes,)             the rod's nodes along x [m]
    theta : ndarray (n_nodes, n_modes)       each mode's twist at them (zero columns: not twist)
    repeat : int
    """

    nodes_m: np.ndarray
    theta: np.ndarray
    repeat: int = 1

    def __call__(self, x_m) -> np.ndarray:
        out = _interpolation(self.nodes_m, x_m) @ self.theta
        return np.tile(out, (1, self.repeat)) if self.repeat > 1 else out

    def tiled(self, repeat) -> "TwistTrend":
        """The same trend for ``repeat`` stacked copies of the modes."""
        return dataclasses.replace(self, repeat=int(repeat))

    def table(self) -> np.ndarray:
        """(n_nodes, 1 + n_modes): the nodes, then theta -- the form a replica's /modal extra carries
        (:data:`impact.shapes.TWIST_EXTRA`)."""
        return np.column_stack([self.nodes_m, self.theta])

    @classmethod
    def from_table(cls, table) -> "TwistTrend | None":
        """The trend of :meth:`table`; None for an empty table (the nominal field has no rod)."""
        t = np.asarray(table, float)
        return None if t.size == 0 else cls(t[:, 0].copy(), t[:, 1:].copy())


def twist_trend(modal, props, field) -> TwistTrend | None:
    """The fitted rod's twist (:func:`twist_rod`) of a modal model as the shape field's trend, or None where no rod
    fits.  ``field``: the model's field without it (for the sort into families, :func:`twist_family`)."""
    tw = twist_family(field, modal.point_xy_m)
    fit = twist_rod(modal, props, tw)
    if fit is None or not fit.ok:
        return None
    f = np.asarray(modal.natural_frequency_hz, float)
    cols = np.flatnonzero(tw)[np.argsort(f[tw], kind="stable")]
    xy = np.asarray(modal.point_xy_m, float)
    off = np.abs(xy[:, 1]) > TWIST_POINT_M
    w = fit.rod.twist(xy[off, 0], slice(0, cols.size)) * xy[off, 1:2]
    signs = np.where((w * np.asarray(modal.mode_shape, float)[off][:, cols]).sum(axis=0) < 0, -1.0, 1.0)
    theta = np.zeros((fit.rod.edges_m.size, int(modal.n_modes)))
    theta[:, cols] = fit.rod.theta[:, :cols.size] * signs
    return TwistTrend(fit.rod.edges_m.copy(), theta)
