"""Model objects used by several foundation tests."""
from __future__ import annotations

import dataclasses

import numpy as np

from modalid.data import Ball, DynamicLaw, ModalModel, Properties, Provenance, RacketModel, Source, StringBed


def is10_properties(**over) -> Properties:
    kw = dict(name="IS-10", length_m=0.700, face_area_m2=0.0740, mass_kg=0.241, cg_from_butt_m=0.382,
              inertia_cg_kg_m2=0.0112, inertia_grip_kg_m2=0.0367, inertia_long_axis_kg_m2=0.00151,
              string_tension_n=244.65, head_center_from_butt_m=0.5089, head_semi_axis_long_m=0.175,
              head_semi_axis_cross_m=0.1346)
    kw.update(over)
    return Properties(**kw)


def full_model() -> RacketModel:
    rng = np.random.default_rng(1)
    n_points, n_modes = 5, 2
    modal = ModalModel(
        natural_frequency_hz=[205.0, 400.0], damping_ratio=[0.008, 0.011],
        point_id=[f"p{i}" for i in range(n_points)],
        point_xy_m=np.column_stack([np.linspace(0.36, 0.66, n_points), np.zeros(n_points)]),
        point_region=["face"] * 4 + ["frame"], mode_shape=rng.normal(size=(n_points, n_modes)),
        extras={"mpc": (np.array([0.99, 0.97]), "1"),
                "residues": (rng.normal(size=(n_points, n_modes)) + 1j * rng.normal(size=(n_points, n_modes)),
                             "1/kg")})
    sb = StringBed(law="exponential", params={"alpha_n": 98.0, "beta_per_m": 57.7}, e_bg_model="linear",
                   e_bg_intercept=0.86, e_bg_slope_s_per_m=-0.001, speed_min_m_per_s=15.0, speed_max_m_per_s=35.0,
                   ball_mass_kg=0.057, standard_errors={"alpha_n": 3.0, "beta_per_m": 0.9, "e_bg_intercept": 0.01},
                   covariance=np.array([[9.0, -1.2], [-1.2, 0.81]]), covariance_names=("alpha_n", "beta_per_m"),
                   ball_law="power", ball_params={"k_n_per_m_p": 2.0e6, "exponent": 1.5},
                   tests={"inbound_speed_m_per_s": np.array([20.0, 25.0, 30.0]),
                          "rebound_speed_m_per_s": np.array([16.6, 20.5, 24.3])})
    prov = Provenance(sources=(Source("properties", "is10.toml", "ab" * 32),), settings={"band_hz": [50, 800]},
                      package_version="0.1.0", fit_quality={"rms": 0.01})
    return RacketModel(name="IS-10", properties=is10_properties(), modal=modal, stringbed=sb,
                       ball=Ball(0.058, 0.066), provenance=prov, created_utc="2026-12-13T00:00:00+00:00",
                       created_by="test")


def dynamic_law() -> DynamicLaw:
    """A dynamic string-bed law (schema version 2) with its uncertainty."""
    return DynamicLaw(elastic_law="exponential", elastic_params={"alpha_n": 250.0, "beta_per_m": 50.0},
                      damping_law="hunt_crossley", damping_params={"damping_s_per_m": 0.01}, ball_mass_kg=0.057,
                      standard_errors={"alpha_n": 12.0, "beta_per_m": 1.5, "damping_s_per_m": 2e-4},
                      covariance=np.diag([144.0, 2.25, 4e-8]),
                      covariance_names=("alpha_n", "beta_per_m", "damping_s_per_m"),
                      source="fit of 12 COR tests", quality={"n_tests": 12.0, "e_bg_rms": 0.002,
                                                             "contact_time_rms_relative": 0.004})


def full_model_v2() -> RacketModel:
    """:func:`full_model` with a dynamic string-bed law (schema version 2)."""
    m = full_model()
    return dataclasses.replace(m, stringbed=dataclasses.replace(m.stringbed, dynamic=dynamic_law()))
