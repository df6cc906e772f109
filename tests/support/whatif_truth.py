"""The sample rackets' FE truth for the what-if tests (sample_data/racket_truth.py).

``truth(folder, masses)`` solves a sample racket's truth with point masses
(``racket_truth.solve_truth(spec, point_masses=...)``); ``identified_model(folder)`` is
the racket model a hammer test would give: the properties, and the truth's flexible modes
in the campaign's fit band at the campaign's points (exact shapes, so the tests see the
structural modification alone).
"""
from __future__ import annotations

import functools
import sys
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


# --------------------------------------------------------------------------- rackets measured around the rim

#: the frame points of a campaign measured around the rim: every 30 degrees of the frame's centre line
RIM_POINTS = 12
#: the identified band of the wide-band models [Hz] (a hammer test to 2 kHz): the first five modes and
#: several above them, so that the truncation of the first five is small
WIDE_BAND_HZ = 2000.0

#: racket truths not in sample_data: the generator's parameters varied (name -> (folder, spec changes))
VARIANTS = {
    "is10 soft head": ("is10", dict(head_stiffness_log=0.2, shaft_stiffness_log=-0.6)),
    "tsl stiff handle": ("tsl", dict(handle_stiffness_log=1.1, throat_bump_width_m=0.05)),
    "eos120a high": ("eos120a", dict(frequencies_hz=(150.0, 340.0, 420.0, 640.0))),
    "wood stiff": ("wood", dict(head_stiffness_log=1.3, shaft_stiffness_log=0.3)),
}


def frame_geometry(folder):
    """(x_c, a_f, b_f, throat x, L): the frame's centre-line ellipse (racket_truth._frame_axes) [m]."""
    p = properties_dict(folder)
    xc, a, b, L = p["head_center_from_butt_m"], p["head_semi_axis_long_m"], p["head_semi_axis_cross_m"], p["length_m"]
    d = min(rt.FRAME_OFFSET_M, L - (xc + a) - 0.002)
    return xc, a + d, b + d, xc - a - d, L


def rim_layout(folder, n_rim=RIM_POINTS):
    """(ids, xy, region): the campaign's face points and shaft / handle / throat points, and frame points
    every 360 / n_rim degrees around the rim (12 o'clock, 3 and 9, 10 and 2, ... on the frame's centre line)."""
    _, xy, reg = gen.make_points(properties_dict(folder))
    face = xy[np.array(reg) == "face"]
    xc, af, bf, throat, _ = frame_geometry(folder)
    fr = xy[np.array(reg) == "frame"]
    shaft = fr[(fr[:, 1] == 0) & (fr[:, 0] < throat - 0.005)]
    t = np.arange(n_rim) * 2 * np.pi / n_rim
    rim = np.column_stack([xc + af * np.cos(t), bf * np.sin(t)])
    pts = np.vstack([face, shaft, rim]).round(4)
    reg = ["face"] * len(face) + ["frame"] * (len(shaft) + len(rim))
    return [str(i + 1) for i in range(len(pts))], pts, reg


def spec(folder, **changes):
    """The generator's spec of a sample racket, with parameters changed (a racket not in sample_data)."""
    import dataclasses
    return dataclasses.replace(gen.spec_of(folder, properties_dict(folder)), **changes)


def solve(spec_, masses=()):
    return rt.solve_truth(spec_, point_masses=tuple(masses))


def wide_model(folder, tr, layout="rim", band_hz=WIDE_BAND_HZ) -> RacketModel:
    """A hammer test's model of truth ``tr`` identified to ``band_hz``: exact shapes at the layout's points."""
    pd = properties_dict(folder)
    ids, xy, reg = rim_layout(folder) if layout == "rim" else gen.make_points(pd)
    sel = tr.frequency_hz < band_hz
    modal = ModalModel(tr.frequency_hz[sel], tr.damping_ratio[sel], ids, xy, reg,
                       tr.mode_shapes(xy[:, 0], xy[:, 1])[:, sel])
    return RacketModel(name=pd["name"], properties=properties_from_mapping(pd), modal=modal)


def lead_places(folder) -> dict:
    """Where labs put lead, as unit weights summing to 1: name -> [(weight, x, y), ...] (on the frame,
    2 mm inside its centre line, the tape's centre)."""
    xc, af, bf, throat, L = frame_geometry(folder)
    inset = 0.002

    def rim(deg):                                     # the angle from 12 o'clock, clockwise seen from the face
        t = np.radians(deg)
        return (xc + (af - inset) * np.cos(t), (bf - inset) * np.sin(t))
    return {
        "12 o'clock": [(1.0, *rim(0))],
        "3 and 9 o'clock": [(0.5, *rim(90)), (0.5, *rim(-90))],
        "3 and 9 o'clock, on the rim points": [(0.5, xc, bf), (0.5, xc, -bf)],
        "10 and 2 o'clock": [(0.5, *rim(60)), (0.5, *rim(-60))],
        "throat": [(1.0, throat, 0.0)],
        "handle": [(1.0, 0.06, 0.0)],
        "12 + 3 and 9": [(0.4, *rim(0)), (0.3, *rim(90)), (0.3, *rim(-90))],
        "12 + throat + handle": [(0.4, *rim(0)), (0.3, throat, 0.0), (0.3, 0.06, 0.0)],
    }


def paired_errors(new_modal, tr, n=5):
    """(n, 2): for the first n SDM modes, the relative frequency error and the MAC against the best-matching
    truth mode, the MAC over the model's points."""
    xy = new_modal.point_xy_m
    ts = tr.mode_shapes(xy[:, 0], xy[:, 1])
    out = []
    for k in range(n):
        macs = [mac(new_modal.mode_shape[:, k], ts[:, j]) for j in range(ts.shape[1])]
        j = int(np.argmax(macs))
        out.append((new_modal.natural_frequency_hz[k] / tr.frequency_hz[j] - 1, macs[j]))
    return np.array(out)


def accuracy_table(grams=(5.0, 10.0, 15.0), layout="rim", variants=None, band_hz=WIDE_BAND_HZ):
    """{(place, grams): (largest |error| of the first five modes [-], smallest MAC, largest error over its
    estimate)} over the variants (default :data:`VARIANTS`).  The estimate of mode k is the what-if's own:
    truncation + 2 x the shape's standard deviation + 0.02 % (the FE truth's discretisation)."""
    import warnings

    from impact.whatif import apply_edits
    from modalid.errors import PhysicsWarning
    out = {}
    for name, (folder, changes) in (VARIANTS if variants is None else variants).items():
        s = spec(folder, **changes)
        model = wide_model(folder, solve(s), layout, band_hz=band_hz)
        for place, pieces in lead_places(folder).items():
            for g in grams:
                masses = [(w * g * 1e-3, x, y) for w, x, y in pieces]
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", PhysicsWarning)
                    new, rep = apply_edits(model, masses)
                e = paired_errors(new.modal, solve(s, masses))
                est = rep.modification.truncation_error[:5] + 2 * rep.modification.shape_error[:5] + 2e-4
                err, m, over = out.get((place, g), (0.0, 1.0, 0.0))
                out[(place, g)] = (max(err, float(np.abs(e[:, 0]).max())), min(m, float(e[:, 1].min())),
                                   max(over, float(np.max(np.abs(e[:, 0]) / est))))
    return out


def shape_table(layout="sample"):
    """{place: (face spline, field)}: the largest error of the first five modes at the place, relative to each
    mode's largest measured amplitude, over the four sample rackets (docs/shapes.rst)."""
    from impact.shapes import FaceShapes, ShapeField, shape_field
    out = {}
    for folder in FOLDERS:
        tr = truth(folder)
        m = wide_model(folder, tr, layout).modal
        xc, af, bf, throat, _ = frame_geometry(folder)
        p = properties_dict(folder)
        a, b = p["head_semi_axis_long_m"], p["head_semi_axis_cross_m"]
        ten = (xc + 0.5 * (af - 0.002), -np.sqrt(0.75) * (bf - 0.002))     # lead_places' 10 o'clock piece
        places = {"12 o'clock": [(xc + a + 0.0064, 0.0)], "between the last face point and the tip": [(xc + a - 0.01, 0.0)],
                  "3 and 9 o'clock": [(xc, b + 0.008), (xc, -b - 0.008)], "handle": [(0.06, 0.0)],
                  "throat point": [(throat, 0.0)], "10 o'clock (a frame point at 2 only)": [ten],
                  "10 o'clock, without the mirror images": [ten],
                  "10 o'clock, without the images and the twist trend": [ten]}
        face = FaceShapes(m.point_xy_m[m.face_mask], m.mode_shape[m.face_mask])
        field = shape_field(m)
        plain = ShapeField(m.point_xy_m, m.mode_shape, m.face_mask, mirror=False)
        bare = ShapeField(m.point_xy_m, m.mode_shape, m.face_mask, mirror=False, twist_trend=False)
        scale = np.abs(m.mode_shape).max(axis=0)[:5]
        sel = tr.frequency_hz < WIDE_BAND_HZ
        for name, q in places.items():
            q = np.array(q)
            t = tr.mode_shapes(q[:, 0], q[:, 1])[:, sel][:, :5]
            e_face = float((np.abs(face(q)[:, :5] - t) / scale).max())
            f = bare if "trend" in name else plain if "without" in name else field
            e_field = float((np.abs(f(q)[:, :5] - t) / scale).max())
            lo_f, hi_f, lo, hi = out.get(name, (np.inf, 0.0, np.inf, 0.0))
            out[name] = (min(lo_f, e_face), max(hi_f, e_face), min(lo, e_field), max(hi, e_field))
    return out


def residual_truth(spec_, xy_m, band_hz=WIDE_BAND_HZ) -> np.ndarray:
    """The FE truth's residual flexibility between points (n, 2) [m]: the elastic flexibility of all its
    modes above ``band_hz``, sum_r phi_r phi_r^T / omega_r^2 [m/N] (n, n) (impact.whatif.residual)."""
    from scipy import linalg

    from sample_data import beam_fe
    edges, mu, j, ei, gj, _ = rt._tuned_distributions(spec_)
    Kb, Mb = rt._bending_matrices(edges, mu, ei)
    Kt, Mt = rt._torsion_matrices(edges, j, gj)
    lam, vec = linalg.eigh(linalg.block_diag(Kb, Kt), linalg.block_diag(Mb, Mt))
    lam, vec = lam[3:], vec[:, 3:]                      # the three rigid-body modes of the free racket
    keep = np.sqrt(lam) / (2 * np.pi) >= band_hz
    nb = Kb.shape[0]
    xy = np.asarray(xy_m, float).reshape(-1, 2)
    shape = (beam_fe.hermite_interp(edges, vec[:nb, keep], xy[:, 0])
             + xy[:, 1][:, None] * beam_fe.linear_interp(edges, vec[nb:, keep], xy[:, 0]))
    return (shape / lam[keep]) @ shape.T


if __name__ == "__main__":    # docs/whatif.rst: python -m tests.support.whatif_truth [rim|sample [BAND_HZ]];
    # docs/shapes.rst: ... shapes
    lay = sys.argv[1] if len(sys.argv) > 1 else "rim"
    band = float(sys.argv[2]) if len(sys.argv) > 2 else WIDE_BAND_HZ
    if lay == "shapes":               # the shapes' table of docs/shapes.rst
        for place, (a, b, c, d) in shape_table().items():
            print(f"{place:<42} face spline {a * 100:.1f}-{b * 100:.1f} %   field {c * 100:.1f}-{d * 100:.1f} %")
        sys.exit(0)
    for (place, g), (err, m, over) in accuracy_table(layout=lay, band_hz=band).items():
        print(f"{place:<24} {g:4.0f} g  {err * 100:.2f} %  MAC >= {m:.4f}  error / estimate <= {over:.2f}")
