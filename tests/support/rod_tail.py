"""A measurement toward issue 22: the twist tail from a rod fitted to the identified twist modes.

Not used by the toolkit (yet).  ``impact.whatif.residual`` estimates the flexibility of the modes
above the identified band from an asymptotic law; at 3 and 9 o'clock it is 0.63-1.57 times the FE
truth's with modes to 1-1.4 kHz, and that is what is left of the what-if's error there
(docs/whatif.rst).  Here a free rod with rotary inertia j(x) and torsional stiffness GJ(x) (both
log-linear between K knots along the racket) is fitted by least squares to the identified twist
modes -- their frequencies, their mass-normalised twist theta = phi / y at the head's stations --
and to I_GX = integral of j; its modes above the band then give the tail at the head's centre.

``python -m tests.support.rod_tail`` prints, for the four variant rackets and three bands, the
fitted rod's tail over the truth's (1.0 is exact) and the asymptotic law's beside it, and whether
the fit reproduced the identified frequencies within 1 % (where it did not, the estimate is not
to be used).  Measured on 2026-12-24: the fitted rod within 0.87-1.21 of the truth in the 8 of 12
cases where its frequencies fit within 1 % (all four at 1 kHz, three of four at 1.4 kHz, one of four
at 2 kHz, where 5-7 twist modes are more than 7 knots hold); the law 0.63-1.57 in the same cases.
``tests/impact/whatif/test_rod_tail.py``: a rod of the fit's own class is recovered (its tail to
0.04 %, from 3 modes at 8 stations; the uniform starting rod's is 1.79 times it).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from sample_data import beam_fe

#: knots of log j and log GJ along the racket
KNOTS = 7
#: weight of the second differences of the log-distributions (smoothness)
SMOOTHING = 1e-2
#: the fit is used only where every identified frequency is reproduced within this (relative)
FREQUENCY_FIT_TOL = 0.01


@dataclass(frozen=True)
class Rod:
    edges_m: np.ndarray          # element edges along x [m]
    omega: np.ndarray            # elastic angular frequencies [rad/s]
    theta: np.ndarray            # nodal twist of each mode, mass-normalised (n_nodes, n_modes) [1/sqrt(kg m^2)]
    inertia_per_m: np.ndarray    # j of each element [kg m]

    def twist(self, x_m, modes=slice(None)) -> np.ndarray:
        return beam_fe.linear_interp(self.edges_m, self.theta[:, modes], np.asarray(x_m, float))


def rod(params, length_m, knots=KNOTS, n_elements=80) -> Rod:
    """The free rod of log j, log GJ at ``knots`` knots (params: 2 knots values) and its elastic modes."""
    edges = np.linspace(0.0, length_m, n_elements + 1)
    mid = 0.5 * (edges[1:] + edges[:-1])
    at = np.linspace(0.0, length_m, knots)
    j, gj = np.exp(np.interp(mid, at, params[:knots])), np.exp(np.interp(mid, at, params[knots:]))
    k, m = beam_fe.torsion_matrices(edges, j, gj)
    w2, v = linalg.eigh(k, m)
    return Rod(edges, np.sqrt(np.clip(w2[1:], 0.0, None)), v[:, 1:], j)


def fit_rod(length_m, inertia_long_axis_kg_m2, omega_id, stations_m, theta_id, knots=KNOTS):
    """(Rod, relative frequency misfit of the identified modes): the rod fitted to the identified twist modes
    (omega_id (n,), theta_id (n_stations, n) at stations_m) and to I_GX (module doc)."""
    n = len(omega_id)
    length, inertia = float(length_m), float(inertia_long_axis_kg_m2)
    gj0 = inertia / length * (omega_id[0] * length / np.pi) ** 2      # a uniform rod with the first frequency
    p0 = np.concatenate([np.full(knots, np.log(inertia / length)), np.full(knots, np.log(gj0))])
    scale = np.abs(theta_id).max()

    def residuals(p):
        r = rod(p, length, knots)
        th = r.twist(stations_m, slice(0, n))
        sign = np.sign((th * theta_id).sum(axis=0))
        th = th * np.where(sign == 0, 1.0, sign)
        return np.concatenate([3.0 * np.log(r.omega[:n] / omega_id), ((th - theta_id) / scale).ravel(),
                               [5.0 * np.log(np.sum(r.inertia_per_m * np.diff(r.edges_m)) / inertia)],
                               SMOOTHING * np.diff(p[:knots], 2), SMOOTHING * np.diff(p[knots:], 2)])
    p = optimize.least_squares(residuals, p0, method="lm", max_nfev=4000).x
    r = rod(p, length, knots)
    return r, float(np.max(np.abs(r.omega[:n] / omega_id - 1)))


def tail_at(r: Rod, x_m, omega_band) -> float:
    """sum over the rod's modes above omega_band of theta(x)^2 / omega^2 [1/(N m) per m^2 of y]."""
    up = r.omega > omega_band
    return float((r.twist([x_m], up)[0] ** 2 / r.omega[up] ** 2).sum())


def main():          # pragma: no cover - a measurement, printed
    from scipy import linalg as la

    from impact.shapes import shape_field
    from impact.whatif.residual import family_tail, twist_family
    from sample_data import racket_truth as rt
    from tests.support import whatif_truth as wt
    for band in (1000.0, 1400.0, 2000.0):
        for name, (folder, changes) in wt.VARIANTS.items():
            spec = wt.spec(folder, **changes)
            tr = wt.solve(spec)
            model = wt.wide_model(folder, tr, "sample", band_hz=band)
            m, props = model.modal, model.properties
            tw = twist_family(shape_field(m), m.point_xy_m)
            xy = m.point_xy_m
            off = np.abs(xy[:, 1]) > 0.01
            key = np.round(xy[off, 0], 4)
            stations = np.unique(key)
            theta = np.array([(m.mode_shape[off][key == x] / xy[off][key == x][:, 1:2]).mean(axis=0)
                              for x in stations])[:, tw]
            omega_id = 2 * np.pi * m.natural_frequency_hz[tw]
            r, misfit = fit_rod(props.length_m, props.inertia_long_axis_kg_m2, omega_id, stations, theta)
            xc = props.head_center_from_butt_m
            edges, _, j, _, gj, _ = rt._tuned_distributions(spec)
            kt, mt = rt._torsion_matrices(edges, j, gj)
            lam, vec = la.eigh(kt, mt)
            lam, vec = lam[1:], vec[:, 1:]
            up = np.sqrt(lam) > 2 * np.pi * band
            true = float((beam_fe.linear_interp(edges, vec[:, up], np.array([xc]))[0] ** 2 / lam[up]).sum())
            amp = beam_fe.linear_interp(edges, vec[:, ~up], np.array([xc]))[0] ** 2
            law = float(family_tail(np.sqrt(lam[~up]), np.ones((~up).sum(), bool)) @ amp)   # the toolkit's law
            print(f"{band:6.0f} Hz  {name:18s} twist modes {int(tw.sum())}  frequencies fit within "
                  f"{misfit * 100:5.2f} %  rod tail / truth {tail_at(r, xc, 2 * np.pi * band) / true:5.2f}  "
                  f"law / truth {law / true:5.2f}")


if __name__ == "__main__":
    sys.exit(main())
