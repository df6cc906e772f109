"""Racket models for the impact-engine tests (no /work/shared needed).

IS-10: the seed's Table 1 (as in sample_data/is10/properties.toml); the
default string bed: Kawazoe's alpha = 98 N, beta = 57.7 1/m, e_BG = 0.83,
tested 20-30 m/s (docs/equations.rst, docs/defaults.rst).
"""
from __future__ import annotations

import numpy as np

from modalid.data import ModalModel, Properties, RacketModel, StringBed


def is10_properties(**over) -> Properties:
    kw = dict(name="IS-10", length_m=0.700, face_area_m2=0.0740, mass_kg=0.241, cg_from_butt_m=0.382,
              inertia_cg_kg_m2=0.0112, inertia_grip_kg_m2=0.0367, inertia_long_axis_kg_m2=0.00151,
              string_tension_n=244.65, head_center_from_butt_m=0.5089, head_semi_axis_long_m=0.175,
              head_semi_axis_cross_m=0.1346, grip_axis_from_butt_m=0.070)
    kw.update(over)
    return Properties(**kw)


def default_stringbed(**over) -> StringBed:
    kw = dict(law="exponential", params={"alpha_n": 98.0, "beta_per_m": 57.7}, e_bg_model="constant",
              e_bg_intercept=0.83, e_bg_slope_s_per_m=0.0, speed_min_m_per_s=20.0, speed_max_m_per_s=30.0,
              ball_mass_kg=0.057, source="default")
    kw.update(over)
    return StringBed(**kw)


def face_points(props, n_rings=3, n_per_ring=8):
    """Scattered face points: the centre and rings of the head ellipse (n, 2) [m]."""
    pts = [(props.head_center_from_butt_m, 0.0)]
    for r in np.linspace(0.3, 0.9, n_rings):
        for t in np.linspace(0, 2 * np.pi, n_per_ring, endpoint=False) + r:
            pts.append((props.head_center_from_butt_m + r * props.head_semi_axis_long_m * np.cos(t),
                        r * props.head_semi_axis_cross_m * np.sin(t)))
    return np.array(pts)


def modal_from_fields(props, frequency_hz, fields, damping=0.005, frame_points=((0.1, 0.0), (0.25, 0.0))):
    """A ModalModel whose mode k has shape fields[k](x, y) at scattered face points + frame points."""
    xy = np.vstack([face_points(props), np.array(frame_points, dtype=float).reshape(-1, 2)])
    n_face = len(xy) - len(frame_points)
    shape = np.column_stack([f(xy[:, 0], xy[:, 1]) for f in fields])
    return ModalModel(natural_frequency_hz=np.atleast_1d(frequency_hz).astype(float),
                      damping_ratio=np.full(len(fields), damping), point_id=[f"p{i}" for i in range(len(xy))],
                      point_xy_m=xy, point_region=["face"] * n_face + ["frame"] * len(frame_points),
                      mode_shape=shape)


def is10(modal=None, stringbed=None, **over) -> RacketModel:
    props = is10_properties(**over)
    return RacketModel(name=props.name, properties=props, modal=modal,
                       stringbed=default_stringbed() if stringbed is None else stringbed)
