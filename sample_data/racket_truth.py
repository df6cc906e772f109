"""The physical truth behind the sample lab campaigns: a racket as a free-free beam.

Each sample racket is modelled as a slender body along x (butt at x = 0) whose
cross-sections move rigidly out of the string plane: a point (x, y) of the frame
or of the string face moves along z by

    w(x, y, t) = v(x, t) + y theta(x, t)

with v the bending deflection (Euler-Bernoulli beam, bending in z) and theta the
twist about the long axis.  The string bed moves with the frame: a face point
takes the motion of the cross-section at its x, interpolated linearly across the
head by the y theta term.  Bending and twist decouple because the mass is
symmetric about y = 0.

Mass.  The line mass mu(x) [kg/m] is a combination of three shapes -- uniform
over the length, a handle (grip and butt cap, 0-0.18 m) and the head rim (the
arc length of the frame's centre-line ellipse per unit x) -- whose three
coefficients solve the linear equations

    int mu dx = M,   int mu x dx = M x_G,   int mu (x - x_G)^2 dx = I_GY

exactly (Table 1).  The polar inertia per length is j(x) = mu(x) r0^2 + s
mu_rim(x) y_rim(x)^2 (r0 = 12 mm, the shaft's radius of gyration; y_rim the
half width of the rim ellipse), with s solved so that int j dx = I_GX: the rim
carries most of I_GX.  The fitted s is reported (s near 1 means the rim mass sits
on the rim line; for the seed's three frames s = 0.95-1.11).  Table 1 fixes the
mass distribution almost entirely: adding a fourth shape (a bumper, mass at 3
and 9 o'clock, a throat bridge) and asking for I_GX with s = 1 gives it a few
grams at most, so the mode shapes below are set by the stiffness.

Stiffness: mode shapes of real rackets.  Measured free rackets have the node of
the fundamental bending mode near the centre of the strings and a second node in
the handle, and behave in this like a uniform beam (R. Cross, "The sweet spots
of a tennis racquet", Sports Engineering, 1999, doi:10.1046/j.1460-2687.1999.00011.x;
H. Brody, R. Cross, C. Lindsey, "The Physics and Technology of Tennis", Racquet
Tech Publishing 2002); R. Cross's one-dimensional non-uniform beam reproduces
measured rackets, with weights added too ("Flexible beam analysis of the effects
of string tension and frame stiffness on racket performance", Sports Engineering
3 (2000) 111-122; "Customising a tennis racket by adding weights", Sports
Engineering).  The frame is stiffest in the head, where its two sides
bend side by side, and softest in the shaft below the throat.  So

    ln EI(x) = ln EI_0 + p_head H_head(x) + p_shaft H_shaft(x) + p_handle H_handle(x) + p_bump g(x)

with smooth steps H (15 mm wide) for the head (throat to tip), the shaft (0.18 m
to the throat) and the handle (butt to 0.18 m) at the fixed levels of the spec
(``head_stiffness_log``, ...), and a Gaussian g at the throat (width
``throat_bump_width_m``) whose height p_bump is solved, with EI_0, so that the
1st and 2nd bending modes have the two bending frequencies of Table 2; the
throat is where the 1st mode bends most, so p_bump raises it more than the 2nd
(the seed: IS-10's piezo fibres sit at the antinode of its 1st mode and raise
that frequency).  The levels are chosen so that the head is stiffer than the
shaft (``coefficients["head_to_shaft_bending_stiffness"]`` > 1) and the node
lies as near the string centre as Table 2 allows: a 2nd-to-1st bending ratio of
2.6-2.9 (IS-10, TSL, EOS120A) needs the throat stiffened, which pulls the node
of mode 1 toward the tip -- 57, 48 and 51 mm above the head centre for IS-10, TSL
and EOS120A (the uniform beam with their masses: 57, 41 and 56 mm; the old
mid-shaft bump: 79, 50 and 64 mm); the wooden racket, tuned on its 1st
frequency only, has its node at the centre.  GJ(x) = G0 exp(q h_t(x)) with
(G0, q) so that the first two torsion frequencies are Table 2's, h_t a smooth
step at the throat (the head's torsional stiffness relative to the shaft's).

Which Table-2 frequency is which mode is chosen per racket
(``RacketSpec.kinds``); the 1st is the 1st bending always.  For TSL and EOS120A
the 2nd is the 1st torsion, the 3rd the 2nd bending and the 4th the 2nd torsion
(``MODE_KINDS``).  For IS-10 the 2nd and 3rd are the two torsion modes and the
4th the 2nd bending (532/205 = 2.60; 493/205 = 2.40 is beyond what a throat
bump reaches over its mass distribution).  The assignment is ours, not the
paper's (its Fig. 8 is not available to us); a hammer test normal to the face
sees the out-of-plane bending and torsion modes and the string-bed modes (G.
Banwell, S. Mohr, S. Rothberg, J. Roberts, "Using experimental modal analysis
to validate a finite element model of a tennis racket", Procedia Engineering 34
(2012) 688-693), and a beam has only the first two kinds.

FE.  56 two-node elements; bending Hermite-cubic (consistent mass), torsion
linear.  Rigid-body modes of the free racket, mass normalised:
1/sqrt(M) (translation), (x - x_G)/sqrt(I_GY) (pitch), y/sqrt(I_GX) (roll);
the flexible modes are mass-normalised (phi^T M phi = 1), so shapes are in
1/sqrt(kg).

Point masses.  ``solve_truth(spec, point_masses=[(kg, x_m, y_m), ...])`` adds
masses to the tuned racket (lead tape, a sensor): each adds its exact kinetic
energy m (v(x) + y theta(x))'^2 / 2 through the element's shape functions, so it
loads bending at x, twist by m y^2, and couples the two by m y (a mass off the
long axis makes the modes mixed; ``kind`` is then the part with the larger
kinetic energy).  The stiffness stays the bare racket's; the rigid body
(``Truth.rigid_mass_matrix``, ``Truth.rigid_body``) and every mode change.

Ball and strings.  The same module holds the ONE law with hysteresis of ball +
strings (:class:`BallContact`) and its integration against the head-clamped bed
(:func:`clamped_tests`: the COR tests, with contact times and peak forces) and
against the free racket (:func:`rebound_speeds`: the rebound tests): an
exponential restoring force (Kawazoe's form, the seed's eq. 2) with
Hunt-Crossley damping whose exponent on the elastic force makes e_BG fall gently
with speed, as measured on head-clamped rackets (S. J. Haake, M. J. Carre, S. R.
Goodwill, "The dynamic impact characteristics of tennis balls with tennis
rackets", J. Sports Sciences 21 (2003) 839-850; K. H. Hunt, F. R. E. Crossley,
"Coefficient of restitution interpreted as damping in vibroimpact", J. Applied
Mechanics 42 (1975) 440-445).  The truth is independent of modalid's fitting
code: nothing here imports modalid.  docs/sample_data.rst gives every choice and
its source.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg, optimize

from sample_data.beam_fe import bending_matrices as _bending_matrices  # noqa: E402,F401
from sample_data.beam_fe import eig as _eig  # noqa: F401
from sample_data.beam_fe import hermite_interp as _hermite_interp
from sample_data.beam_fe import linear_interp as _linear_interp
from sample_data.beam_fe import point_mass_matrices as _point_mass_matrices
from sample_data.beam_fe import torsion_matrices as _torsion_matrices
from sample_data.contact_truth import FORCE_REF_N, BallContact, Impact, clamped_tests, integrate_impacts  # noqa: F401

N_ELEMENTS = 56
R0_M = 0.012               # radius of gyration of the shaft section about x [m]
HANDLE_END_M = 0.18        # handle shape extends from the butt to here [m]
FRAME_OFFSET_M = 0.010     # frame centre line outside the string-face ellipse [m]
MAX_TRUTH_HZ = 2500.0      # flexible modes kept in the truth
STEP_WIDTH_M = 0.015       # width of the stiffness steps at the handle end and the throat [m]

# 2nd..4th Table-2 frequency -> kind (see module doc).
MODE_KINDS = ("bending", "torsion", "bending", "torsion")


@dataclass(frozen=True)
class RacketSpec:
    """What a truth model is built from: Table 1 geometry + Table 2 frequencies.

    Attributes
    ----------
    name, folder : str
    length_m, mass_kg, cg_from_butt_m, inertia_cg_kg_m2, inertia_long_axis_kg_m2 : float
    head_center_from_butt_m, head_semi_axis_long_m, head_semi_axis_cross_m : float
    frequencies_hz : tuple of 4 floats (Table 2 order) [Hz]
    kinds : tuple of 4 str, "bending" / "torsion" of each
    damping_ratio : tuple of 4 floats
    fit_shape : bool   False: only the lowest bending and torsion frequency are
                       tuned (p = q = 0); the others come out of the model
    head_stiffness_log, handle_stiffness_log, shaft_stiffness_log : float
        ln of the bending stiffness of the head (throat to tip), the handle
        (butt to 0.18 m) and the shaft (0.18 m to the throat) against the
        stiffness scale EI_0 [-]; EI_0 and the throat bump are tuned (module doc)
    throat_bump_width_m : float   standard deviation of the throat bump [m]
    """

    name: str
    folder: str
    length_m: float
    mass_kg: float
    cg_from_butt_m: float
    inertia_cg_kg_m2: float
    inertia_long_axis_kg_m2: float
    head_center_from_butt_m: float
    head_semi_axis_long_m: float
    head_semi_axis_cross_m: float
    frequencies_hz: tuple
    kinds: tuple = MODE_KINDS
    damping_ratio: tuple = (0.008, 0.010, 0.012, 0.011)
    fit_shape: bool = True
    head_stiffness_log: float = 0.0
    handle_stiffness_log: float = 0.0
    shaft_stiffness_log: float = 0.0
    throat_bump_width_m: float = 0.04


@dataclass(frozen=True)
class Truth:
    """A solved truth model.

    Attributes
    ----------
    spec : RacketSpec
    node_x_m : ndarray (n_nodes,)
    line_mass_kg_per_m, polar_inertia_kg_m, bending_stiffness_n_m2,
    torsion_stiffness_n_m2 : ndarray (n_elements,)  element values (the bare racket's)
    frequency_hz : ndarray (n_modes,)  flexible modes below MAX_TRUTH_HZ, ascending
    kind : tuple of str (n_modes,)     "bending" or "torsion" (the larger share of the
                                       mode's kinetic energy when a point mass couples them)
    damping_ratio : ndarray (n_modes,)
    table2_index : ndarray (4,)        index into the modes of Table 2's 1st..4th
    coefficients : dict                fitted mass/stiffness parameters
    point_masses : tuple of (mass [kg], x [m], y [m])   added to the bare racket
    rigid_mass_matrix : ndarray (3, 3) [kg, kg m, kg m^2]
        Mass matrix of the rigid motions w = w0 + (x - x_G) a + y b of the bare
        racket's CG frame (x_G of the spec), point masses included; diagonal
        (M, I_GY, I_GX) without point masses.
    """

    spec: RacketSpec
    node_x_m: np.ndarray
    line_mass_kg_per_m: np.ndarray
    polar_inertia_kg_m: np.ndarray
    bending_stiffness_n_m2: np.ndarray
    torsion_stiffness_n_m2: np.ndarray
    frequency_hz: np.ndarray
    kind: tuple
    damping_ratio: np.ndarray
    table2_index: np.ndarray
    coefficients: dict
    point_masses: tuple = ()
    rigid_mass_matrix: np.ndarray = None
    _bend_vec: np.ndarray = field(default=None, repr=False)   # (n_nodes*2, n_modes) bending part
    _tors_vec: np.ndarray = field(default=None, repr=False)   # (n_nodes, n_modes) torsion part

    # ------------------------------------------------------------ shapes
    def mode_shapes(self, x_m, y_m) -> np.ndarray:
        """Mass-normalised flexible mode shapes at points (x, y) [1/sqrt(kg)], (n_points, n_modes).

        w = v(x) + y theta(x) of each mode (module doc).
        """
        x = np.atleast_1d(np.asarray(x_m, float))
        y = np.broadcast_to(np.atleast_1d(np.asarray(y_m, float)), x.shape)
        wb = _hermite_interp(self.node_x_m, self._bend_vec, x)    # (n, n_modes)
        th = _linear_interp(self.node_x_m, self._tors_vec, x)     # (n, n_modes)
        return wb + y[:, None] * th

    def rigid_shapes(self, x_m, y_m) -> np.ndarray:
        """Mass-normalised rigid-body shapes [1/sqrt(kg)], (n_points, 3).

        Without point masses: translation 1/sqrt(M), pitch (x - x_G)/sqrt(I_GY),
        roll y/sqrt(I_GX).  With them: the basis (1, x - x_G, y) made
        orthonormal in the rigid mass matrix (Cholesky, M3 = L L^T, shapes
        B L^-T), which spans the same motions.
        """
        s = self.spec
        x = np.atleast_1d(np.asarray(x_m, float))
        y = np.broadcast_to(np.atleast_1d(np.asarray(y_m, float)), x.shape)
        basis = np.column_stack([np.ones(x.size), x - s.cg_from_butt_m, y])
        L = np.linalg.cholesky(self.rigid_mass_matrix)
        return linalg.solve_triangular(L, basis.T, lower=True).T

    def reduced_mass_kg(self, x_m, y_m) -> np.ndarray:
        """Free-racket reduced mass [kg]: 1/M_r = sum of the rigid shapes squared.

        Without point masses 1/M_r = 1/M + (x-x_G)^2/I_GY + y^2/I_GX.
        """
        r = self.rigid_shapes(x_m, y_m)
        return 1.0 / np.sum(r ** 2, axis=1)

    def bending_nodes_m(self, mode: int = 0, n_points: int = 7001) -> np.ndarray:
        """Nodes x [m] on the long axis of the ``mode``-th bending mode (0: the 1st), butt first."""
        b = [k for k, kind in enumerate(self.kind) if kind == "bending"][mode]
        x = np.linspace(0.0, self.spec.length_m, n_points)
        w = self.mode_shapes(x, np.zeros_like(x))[:, b]
        i = np.flatnonzero(np.sign(w[:-1]) * np.sign(w[1:]) < 0)
        return x[i] - w[i] * (x[i + 1] - x[i]) / (w[i + 1] - w[i])

    @property
    def rigid_body(self) -> dict:
        """Mass [kg], CG (x, y) [m], I_GY and I_GX about axes through the CG [kg m^2], with point masses."""
        return rigid_properties(self.rigid_mass_matrix, self.spec.cg_from_butt_m)


def rigid_properties(m3, x_ref_m) -> dict:
    """Mass properties from a rigid mass matrix in the basis (1, x - x_ref, y).

    Returns mass_kg, cg_from_butt_m, cg_y_m, inertia_cg_kg_m2 (about the y axis
    through the CG), inertia_long_axis_kg_m2 (about the x axis through the CG)
    and product_of_inertia_kg_m2 (sum m (x - x_G)(y - y_G)).
    """
    M = m3[0, 0]
    dx, dy = m3[0, 1] / M, m3[0, 2] / M
    return {"mass_kg": float(M), "cg_from_butt_m": float(x_ref_m + dx), "cg_y_m": float(dy),
            "inertia_cg_kg_m2": float(m3[1, 1] - M * dx * dx),
            "inertia_long_axis_kg_m2": float(m3[2, 2] - M * dy * dy),
            "product_of_inertia_kg_m2": float(m3[1, 2] - M * dx * dy)}


# ---------------------------------------------------------------------- geometry

def _frame_axes(spec: RacketSpec):
    """Semi-axes (a_f, b_f) of the frame's centre-line ellipse [m]."""
    gap = spec.length_m - (spec.head_center_from_butt_m + spec.head_semi_axis_long_m)
    d = min(FRAME_OFFSET_M, gap - 0.002)
    if d <= 0:
        raise ValueError(f"{spec.name}: head ellipse reaches the tip; no room for the frame")
    return spec.head_semi_axis_long_m + d, spec.head_semi_axis_cross_m + d


def _rim_per_element(spec: RacketSpec, edges: np.ndarray):
    """Rim arc length per unit x and its mean y^2, per element (both halves of the ellipse)."""
    a_f, b_f = _frame_axes(spec)
    t = np.linspace(0.0, np.pi, 20001)
    xs = spec.head_center_from_butt_m + a_f * np.cos(t)
    ys = b_f * np.sin(t)
    ds = np.hypot(np.diff(xs), np.diff(ys))
    xm = 0.5 * (xs[1:] + xs[:-1])
    ym2 = (0.5 * (ys[1:] + ys[:-1])) ** 2
    idx = np.clip(np.searchsorted(edges, xm) - 1, 0, len(edges) - 2)
    le = np.diff(edges)
    arc = 2.0 * np.bincount(idx, weights=ds, minlength=len(le))
    y2 = np.bincount(idx, weights=ds * ym2, minlength=len(le)) * 2.0
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_y2 = np.where(arc > 0, y2 / np.where(arc > 0, arc, 1.0), 0.0)
    return arc / le, mean_y2


def _mass_distribution(spec: RacketSpec, edges):
    """Line mass mu and polar inertia j per element meeting M, x_G, I_GY and I_GX exactly (module doc)."""
    le = np.diff(edges)
    xc = 0.5 * (edges[1:] + edges[:-1])
    handle = np.clip((HANDLE_END_M - edges[:-1]) / le, 0.0, 1.0)   # fraction of element in the handle
    rim, rim_y2 = _rim_per_element(spec, edges)
    basis = np.column_stack([np.ones_like(xc), handle, rim])
    xg = spec.cg_from_butt_m
    # exact moments of piecewise-constant mu
    m0 = le
    m1 = le * xc
    m2 = le * (xc - xg) ** 2 + le ** 3 / 12.0
    A = np.vstack([basis.T @ m0, basis.T @ m1 - xg * (basis.T @ m0), basis.T @ m2])
    b = np.array([spec.mass_kg, 0.0, spec.inertia_cg_kg_m2])
    c = np.linalg.solve(A, b)
    mu = basis @ c
    if np.any(mu <= 0):
        raise ValueError(f"{spec.name}: fitted line mass is not positive ({mu.min():.4g} kg/m); "
                         "Table 1 cannot be met with this mass basis")
    mu_rim = c[2] * rim
    j_base = mu * R0_M ** 2
    j_rim = mu_rim * rim_y2
    s = (spec.inertia_long_axis_kg_m2 - np.sum(j_base * le)) / np.sum(j_rim * le)
    if s <= 0:
        raise ValueError(f"{spec.name}: I_GX is below the shaft's own polar inertia")
    j = j_base + s * j_rim
    return mu, j, {"mass_uniform_kg_per_m": c[0], "mass_handle_kg_per_m": c[1],
                   "mass_rim_kg_per_m_arc": c[2], "rim_polar_scale": s,
                   "rim_mass_kg": float(np.sum(mu_rim * le)),
                   "handle_mass_kg": float(np.sum(mu * le * (xc < HANDLE_END_M)))}


# ---------------------------------------------------------------------- FE

def _tune(make, targets_hz, fit_shape, n_rigid):
    """(log scale, shape exponent p) so the first two eigenfrequencies meet the targets.

    The stiffness is exp(log scale + base + p h) with ``make.base`` (default 0)
    fixed and ``make.h`` the tuned shape.  Frequencies scale with the square root of a uniform stiffness factor, so p
    is found from the frequency ratio alone (a bracketed root, monotone in p)
    and the scale then follows in closed form.
    """
    h, base = make.h, getattr(make, "base", 0.0)

    def freqs(p):
        K, M = make(np.exp(base + p * h))
        w2 = linalg.eigh(K, M, eigvals_only=True, subset_by_index=[n_rigid, n_rigid + 1])
        return np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi)

    p = 0.0
    if fit_shape:
        target = targets_hz[1] / targets_hz[0]

        def g(p):
            f = freqs(p)
            return math.log(f[1] / f[0] / target)

        # the ratio is not monotone in p (modes swap identity beyond its minimum):
        # take the sign change closest to p = 0, the mildest distribution
        grid = sorted(np.arange(-6.0, 6.01, 0.25), key=abs)
        vals = {q: g(q) for q in grid}
        lo = hi = None
        for q in grid:
            step = math.copysign(0.25, q) if q else 0.25
            for a_, b_ in ((q, q + step), (q - step, q)) if q == 0 else ((q, q + step),):
                if a_ in vals or b_ in vals:
                    ga = vals.get(a_, None)
                    gb = vals.get(b_, None)
                    ga = g(a_) if ga is None else ga
                    gb = g(b_) if gb is None else gb
                    if ga * gb <= 0:
                        lo, hi = min(a_, b_), max(a_, b_)
                        break
            if lo is not None:
                break
        if lo is None:
            raise ValueError(f"stiffness tuning cannot reach the frequency ratio {target:.3f} "
                             f"(targets {targets_hz[:2]} Hz) with |p| <= 6")
        p = optimize.brentq(g, lo, hi, xtol=1e-13)
    log_scale = 2.0 * math.log(targets_hz[0] / freqs(p)[0])
    return log_scale, p


def _step(x, x0):
    return 0.5 * (1.0 + np.tanh((x - x0) / STEP_WIDTH_M))


def _stiffness_shapes(spec: RacketSpec, x):
    """Shapes of log EI and log GJ along x (see module doc): (fixed log EI, tuned bump, tuned log GJ step).

    Bending: the handle, shaft and head levels of the spec (smooth steps at
    0.18 m and at the throat) and a Gaussian bump at the throat whose height is
    tuned.  Torsion: a smooth step at the throat (the head's torsional
    stiffness relative to the shaft's).
    """
    a_f, _ = _frame_axes(spec)
    throat = spec.head_center_from_butt_m - a_f
    head = _step(x, throat)
    handle = 1.0 - _step(x, HANDLE_END_M)
    shaft = _step(x, HANDLE_END_M) * (1.0 - head)
    base = (spec.head_stiffness_log * head + spec.handle_stiffness_log * handle
            + spec.shaft_stiffness_log * shaft)
    bump = np.exp(-0.5 * ((x - throat) / spec.throat_bump_width_m) ** 2)
    ht = 0.5 * (1 + np.tanh((x - throat) / 0.02))
    return base, bump, ht


def _check_point_masses(spec, point_masses):
    out = []
    for i, pm in enumerate(point_masses):
        try:
            m, x, y = (float(v) for v in pm)
        except (TypeError, ValueError):
            raise ValueError(f"point mass {i}: expected (mass_kg, x_m, y_m), got {pm!r}") from None
        if not (math.isfinite(m) and m > 0):
            raise ValueError(f"point mass {i}: mass {m!r} kg must be positive")
        if not (math.isfinite(x) and 0.0 <= x <= spec.length_m):
            raise ValueError(f"point mass {i}: x = {x!r} m is outside the racket (0 to {spec.length_m} m)")
        if not math.isfinite(y):
            raise ValueError(f"point mass {i}: y = {y!r} m is not finite")
        out.append((m, x, y))
    return tuple(out)


def _tuned_distributions(spec: RacketSpec):
    """The bare racket: element mass, polar inertia, EI, GJ meeting Tables 1-2 (module doc).

    Cached by spec (a frozen dataclass); the arrays returned are copies.
    """
    edges, mu, j, ei, gj, coef = _tuned_cached(spec)
    return edges.copy(), mu.copy(), j.copy(), ei.copy(), gj.copy(), dict(coef)


@functools.lru_cache(maxsize=32)
def _tuned_cached(spec: RacketSpec):
    edges = np.linspace(0.0, spec.length_m, N_ELEMENTS + 1)
    xc = 0.5 * (edges[1:] + edges[:-1])
    base_b, hb, ht = _stiffness_shapes(spec, xc)
    mu, j, coef = _mass_distribution(spec, edges)
    f = np.asarray(spec.frequencies_hz, float)
    kinds = tuple(spec.kinds)
    fb = f[[i for i, k in enumerate(kinds) if k == "bending"]]
    ft = f[[i for i, k in enumerate(kinds) if k == "torsion"]]

    def make_b(ei):
        return _bending_matrices(edges, mu, ei)
    make_b.h = hb
    make_b.base = base_b

    def make_t(gj):
        return _torsion_matrices(edges, j, gj)
    make_t.h = ht

    le_b, pb = _tune(make_b, fb, spec.fit_shape and len(fb) >= 2, 2)
    le_t, pt = _tune(make_t, ft, spec.fit_shape and len(ft) >= 2, 1)
    ei = np.exp(le_b + base_b + pb * hb)
    gj = np.exp(le_t + pt * ht)
    a_f, _ = _frame_axes(spec)
    throat = spec.head_center_from_butt_m - a_f
    head, shaft = xc > throat, (xc > HANDLE_END_M) & (xc < throat)
    coef["head_to_shaft_bending_stiffness"] = float(np.mean(ei[head]) / np.mean(ei[shaft]))
    coef.update({"bending_log_scale": float(le_b), "throat_bump_log": float(pb),
                 "torsion_log_scale": float(le_t), "torsion_shape_exponent": float(pt)})
    return edges, mu, j, ei, gj, coef


def solve_truth(spec: RacketSpec, point_masses=()) -> Truth:
    """Fit the mass and stiffness distributions of ``spec`` and solve its free-free modes.

    Parameters
    ----------
    spec : RacketSpec
        Tables 1-2 of the racket: the bare racket is tuned to them.
    point_masses : sequence of (mass [kg], x [m], y [m]), optional
        Masses added to the tuned racket (lead tape, a sensor, a dampener): each
        adds its exact kinetic energy at (x, y) (:func:`_point_mass_matrices`),
        so a mass off the long axis couples bending and twist.  The stiffness
        stays the bare racket's; the rigid body and every mode change.

    Returns
    -------
    Truth
    """
    pms = _check_point_masses(spec, point_masses)
    edges, mu, j, ei, gj, coef = _tuned_distributions(spec)
    Kb, Mb = _bending_matrices(edges, mu, ei)
    Kt, Mt = _torsion_matrices(edges, j, gj)
    nb, nt = Kb.shape[0], Kt.shape[0]
    if pms:
        dMb, dMt, C = _point_mass_matrices(edges, pms)
        Mb, Mt = Mb + dMb, Mt + dMt
    else:
        C = np.zeros((nb, nt))
    if np.any(C):
        K = linalg.block_diag(Kb, Kt)
        M = linalg.block_diag(Mb, Mt)
        M[:nb, nb:] = C
        M[nb:, :nb] = C.T
        f_all, v_all = _eig(K, M, 3)
        vb, vt = v_all[:nb], v_all[nb:]
        # kinetic-energy share of each part decides the kind
        eb = np.einsum("im,ij,jm->m", vb, Mb, vb)
        et = np.einsum("im,ij,jm->m", vt, Mt, vt)
        kinds_all = np.where(eb >= et, "bending", "torsion")
    else:
        f_b, v_b = _eig(Kb, Mb, 2)
        f_t, v_t = _eig(Kt, Mt, 1)
        f_all = np.concatenate([f_b, f_t])
        vb = np.hstack([v_b, np.zeros((nb, v_t.shape[1]))])
        vt = np.hstack([np.zeros((nt, v_b.shape[1])), v_t])
        kinds_all = np.array(["bending"] * v_b.shape[1] + ["torsion"] * v_t.shape[1])
    keep = f_all < MAX_TRUTH_HZ
    order = np.argsort(f_all[keep], kind="stable")
    freq = f_all[keep][order]
    vb, vt = vb[:, keep][:, order], vt[:, keep][:, order]
    kind = tuple(str(k) for k in kinds_all[keep][order])
    # sign convention: the mode's own part (bending deflection / twist) positive at the tip
    sign = np.where(np.array(kind) == "bending", np.sign(vb[-2, :]), np.sign(vt[-1, :]))
    sign[sign == 0] = 1.0
    vb, vt = vb * sign, vt * sign
    # Table-2 modes: the n-th bending / n-th torsion
    t2 = []
    count = {"bending": 0, "torsion": 0}
    for k in spec.kinds:
        t2.append([i for i, kk in enumerate(kind) if kk == k][count[k]])
        count[k] += 1
    t2 = np.array(t2)
    damping = np.empty(len(freq))
    # Table-2 modes get the stated damping; higher modes 1.5 % (upper end of 0.5-1.5 %)
    damping[:] = 0.015
    damping[t2] = spec.damping_ratio
    m3 = np.diag([spec.mass_kg, spec.inertia_cg_kg_m2, spec.inertia_long_axis_kg_m2])
    for m, x, y in pms:
        r = np.array([1.0, x - spec.cg_from_butt_m, y])
        m3 = m3 + m * np.outer(r, r)
    return Truth(spec=spec, node_x_m=edges, line_mass_kg_per_m=mu, polar_inertia_kg_m=j,
                 bending_stiffness_n_m2=ei, torsion_stiffness_n_m2=gj, frequency_hz=freq, kind=kind,
                 damping_ratio=damping, table2_index=t2, coefficients=coef, point_masses=pms,
                 rigid_mass_matrix=m3, _bend_vec=vb, _tors_vec=vt)


# ---------------------------------------------------------------------- rebound tests (time domain)

def rebound_speeds(truth: Truth, x_m, y_m, inbound_m_per_s, contact: BallContact, n_modes: int | None = None,
                   dt_s: float = 1e-6) -> Impact:
    """Balls hitting the free racket at rest at points (x, y), by time integration.

    The racket is its three rigid-body modes plus the flexible truth modes (all
    below MAX_TRUTH_HZ unless ``n_modes``) with their modal damping; the ball
    meets it through the one law of :class:`BallContact`
    (:func:`integrate_impacts`).  This is the independent reference the sample
    rebound tests come from.
    """
    x = np.atleast_1d(np.asarray(x_m, float))
    y = np.broadcast_to(np.atleast_1d(np.asarray(y_m, float)), x.shape)
    v = np.broadcast_to(np.atleast_1d(np.asarray(inbound_m_per_s, float)), x.shape)
    phi = np.hstack([truth.rigid_shapes(x, y), truth.mode_shapes(x, y)])
    w = np.concatenate([np.zeros(3), 2 * np.pi * truth.frequency_hz])
    z = np.concatenate([np.zeros(3), truth.damping_ratio])
    if n_modes is not None:
        phi, w, z = phi[:, :3 + n_modes], w[:3 + n_modes], z[:3 + n_modes]
    return integrate_impacts(contact, v, phi, w, z, dt_s=dt_s)


def rebound_speed(truth: Truth, x_m: float, y_m: float, inbound_m_per_s: float, contact: BallContact,
                  n_modes: int | None = None, dt_s: float = 1e-6) -> float:
    """Ball rebound speed [m/s] from the free racket at rest hit at (x, y) [m] (:func:`rebound_speeds`)."""
    r = rebound_speeds(truth, [x_m], [y_m], [inbound_m_per_s], contact, n_modes=n_modes, dt_s=dt_s)
    return float(r.rebound_speed_m_per_s[0])
