"""The sample rackets' FE truth for the what-if tests (sample_data/racket_truth.py).

``truth(folder, masses)`` solves a sample racket's truth with point masses
(``racket_truth.solve_truth(spec, point_masses=...)``); ``identified_model(folder)`` is
the racket model a hammer test would give: the properties, and the truth's flexible modes
in the campaign's fit band at the campaign's points (exact shapes, so the tests see the
structural modification alone).
"""
from __future__ import annotations

import functools
import tomllib

import numpy as np



from sample_data import generate as gen  # noqa: E402
from sample_data import racket_truth as rt  # noqa: E402

from modalid.data import ModalModel, RacketModel  # noqa: E402
from modalid.model.properties import properties_from_mapping  # noqa: E402

FOLDERS = ("is10", "tsl", "eos120a", "wood")

# the bare racket's tuning (a root search over eigen-solves) depends on the spec alone: tune each
# racket once per test session, however many point masses are tried on it
if not hasattr(rt._tuned_distributions, "cache_info"):
    rt._tuned_distributions = functools.lru_cache(maxsize=None)(rt._tuned_distributions)


def properties_dict(folder) -> dict:
    return tomllib.loads(gen.PROPERTIES[folder])


def truth(folder, masses=()):
    """The solved truth of a sample racket, with point masses [(kg, x, y), ...]."""
    return rt.solve_truth(gen.spec_of(folder, properties_dict(folder)), point_masses=tuple(masses))


def identified_model(folder, tr=None) -> RacketModel:
    """Properties + the truth's modes in the campaign's fit band at the campaign's points."""
    pd = properties_dict(folder)
    tr = truth(folder) if tr is None else tr
    ids, xy, reg = gen.make_points(pd)
    lo, hi = gen.RACKETS[folder]["band_hz"]
    sel = (tr.frequency_hz > lo) & (tr.frequency_hz < hi)
    modal = ModalModel(tr.frequency_hz[sel], tr.damping_ratio[sel], ids, xy, reg,
                       tr.mode_shapes(xy[:, 0], xy[:, 1])[:, sel])
    return RacketModel(name=pd["name"], properties=properties_from_mapping(pd), modal=modal)


def placements(folder) -> dict:
    """Lead tape and handle weights as technicians place them: name -> [(kg, x, y), ...]."""
    p = properties_dict(folder)
    xc, a, b, L = p["head_center_from_butt_m"], p["head_semi_axis_long_m"], p["head_semi_axis_cross_m"], p["length_m"]
    rim = 0.008                                   # tape on the frame, outside the strings
    return {
        "12 o'clock, 10 g": [(0.010, min(xc + a + rim, L - 0.003), 0.0)],
        "3 and 9 o'clock, 2 x 5 g": [(0.005, xc, b + rim), (0.005, xc, -b - rim)],
        "2 and 10 o'clock, 2 x 4 g": [(0.004, xc + 0.6 * a, 0.8 * (b + rim)), (0.004, xc + 0.6 * a, -0.8 * (b + rim))],
        "handle, 20 g": [(0.020, 0.03, 0.0)],
        "one piece at 10 o'clock, 6 g": [(0.006, xc + 0.6 * a, 0.8 * (b + rim))],
    }


def fe_rigid_properties(folder, masses, grip_axis_m):
    """M, x_G, I_GY, I_GX (about y = 0), I_GR integrated through the FE mass matrix with the masses.

    Independent of the closed forms: the rigid motions (w = 1; w = x, w' = 1; theta = 1) of
    the nodal degrees of freedom through the consistent mass matrices (exact for them) plus
    the point masses' (racket_truth._point_mass_matrices).
    """
    spec = gen.spec_of(folder, properties_dict(folder))
    edges, mu, j, ei, gj, _ = rt._tuned_distributions(spec)
    _, Mb = rt._bending_matrices(edges, mu, ei)
    _, Mt = rt._torsion_matrices(edges, j, gj)
    n = len(edges)
    if masses:
        dMb, dMt, C = rt._point_mass_matrices(edges, masses)
        Mb, Mt = Mb + dMb, Mt + dMt
    else:
        C = np.zeros((2 * n, n))
    M = np.block([[Mb, C], [C.T, Mt]])
    trans, pitch, roll = np.zeros(3 * n), np.zeros(3 * n), np.zeros(3 * n)
    trans[0:2 * n:2] = 1.0
    pitch[0:2 * n:2], pitch[1:2 * n:2] = edges, 1.0
    roll[2 * n:] = 1.0
    m = trans @ M @ trans
    s1, s2 = trans @ M @ pitch, pitch @ M @ pitch
    xg = s1 / m
    return dict(mass_kg=m, cg_from_butt_m=xg, inertia_cg_kg_m2=s2 - m * xg ** 2,
                inertia_long_axis_kg_m2=roll @ M @ roll,
                inertia_grip_kg_m2=s2 - 2 * grip_axis_m * s1 + m * grip_axis_m ** 2)


def mac(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float((a @ b) ** 2 / ((a @ a) * (b @ b)))
