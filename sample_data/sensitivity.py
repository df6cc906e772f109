"""How the demo's headline ratios move with the wooden racket's chosen properties.

``python sample_data/sensitivity.py`` re-predicts, with the seed's approximate
method at its figure conditions (N_s = 56.9 N m, ball 10 m/s, default swing
model), IS-10's V_B against the wooden racket's at the head centre and at
x_c + 0.6 a, and the smallest margin of IS-10's e_r over TSL's along the long
axis, for the committed choices and for each choice of the wooden racket moved
(first frequency, I_GY, head stiffness, string bed) and for the string-bed law
fitted to the COR tests alone.

It skips the hammer test: the racket models take the truth's modes at the
measurement points (those of the fit band) and the string bed fitted by
``modalid.stringbed`` to the noise-free COR and static tests of the truth's law.
So its base line differs from the demo's (identified modes, noisy tests) by a
few tenths of a per cent.  About a minute.
"""
from __future__ import annotations

import contextlib
import dataclasses
import io
import sys
import tomllib
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
if not __package__:      # run as a script (python sample_data/x.py): the repository is the import root
    sys.path.insert(0, str(HERE.parent))

from sample_data import generate as gen  # noqa: E402
from sample_data import racket_truth as rt  # noqa: E402

SPEEDS_M_PER_S = np.linspace(16.0, 35.0, 12)


def stringbed(contact: rt.BallContact, law_source: str = "auto"):
    """The racket model's string bed fitted to the law's noise-free clamped and static tests."""
    from modalid.stringbed.fit import CorTests, StaticTests, identify_stringbed
    r = rt.clamped_tests(contact, SPEEDS_M_PER_S, dt_s=gen.CLAMPED_DT_S)
    n = SPEEDS_M_PER_S.size
    cor = CorTests(path="truth", line=np.arange(2, n + 2), inbound_speed_m_per_s=SPEEDS_M_PER_S,
                   rebound_speed_m_per_s=r.rebound_speed_m_per_s, contact_time_s=r.contact_time_s,
                   peak_force_n=r.peak_force_n)
    x1, x2 = np.linspace(0.002, 0.044, 15), np.linspace(0.002, 0.032, 12)
    f2 = gen.BALL_LAW["alpha_n"] * np.expm1(gen.BALL_LAW["beta_per_m"] * x2)
    static = StaticTests(path="truth", line=np.arange(2, 29), force_n=np.concatenate([contact.elastic_force(x1), f2]),
                         deflection_m=np.concatenate([x1, x2]),
                         specimen=tuple(["ball_on_strings"] * x1.size + ["ball"] * x2.size))
    return identify_stringbed(cor, static, ball_mass_kg=contact.ball_mass_kg, law_source=law_source).stringbed


def model(folder, props, truth, sb):
    from modalid.data import ModalModel, RacketModel
    from modalid.model.properties import properties_from_mapping
    ids, xy, region = gen.make_points(props)
    lo, hi = gen.RACKETS[folder]["band_hz"]
    keep = (truth.frequency_hz >= lo) & (truth.frequency_hz <= hi)
    modal = ModalModel(natural_frequency_hz=truth.frequency_hz[keep], damping_ratio=truth.damping_ratio[keep],
                       point_id=ids, point_xy_m=xy, point_region=region,
                       mode_shape=truth.mode_shapes(xy[:, 0], xy[:, 1])[:, keep])
    return RacketModel(name=props["name"], properties=properties_from_mapping(props), modal=modal, stringbed=sb)


def ratios(wood_props=None, wood_spec=None, wood_law=None, law_source="auto"):
    """(V_B ratio at the centre, at the top, smallest e_r margin of IS-10 over TSL)."""
    from impact.chain import predict
    from impact.analysis.compare import location_points
    from impact.points import centerline
    models = {}
    for folder in ("is10", "tsl", "wood"):
        props = tomllib.loads(gen.PROPERTIES[folder])
        spec_kw, law_kw = {}, {}
        if folder == "wood":
            props.update(wood_props or {})
            spec_kw, law_kw = wood_spec or {}, wood_law or {}
        spec = dataclasses.replace(gen.spec_of(folder, props), **spec_kw)
        contact = dataclasses.replace(gen.contact_of(folder), **law_kw)
        models[folder] = model(folder, props, rt.solve_truth(spec), stringbed(contact, law_source))
    vb = {}
    for k, m in models.items():
        loc = location_points(m.properties)
        vb[k] = predict(m, np.array([loc["centre"], loc["top"]]))["ball_exit_speed_m_per_s"]
    er = {k: predict(models[k], centerline(models[k].properties))["cor"] for k in ("is10", "tsl")}
    r = vb["is10"] / vb["wood"]
    return float(r[0]), float(r[1]), float(np.min(er["is10"] - er["tsl"]))


CASES = (
    ("committed choices", {}),
    ("wood 1st frequency 95 Hz", {"wood_spec": {"frequencies_hz": (95.0, 360.0)}}),
    ("wood 1st frequency 105 Hz", {"wood_spec": {"frequencies_hz": (105.0, 360.0)}}),
    ("wood 1st frequency 110 Hz", {"wood_spec": {"frequencies_hz": (110.0, 360.0)}}),
    ("wood I_GY 0.0170 kg m^2", {"wood_props": {"inertia_cg_kg_m2": 0.0170}}),
    ("wood I_GY 0.0180 kg m^2", {"wood_props": {"inertia_cg_kg_m2": 0.0180}}),
    ("wood head stiffness x e^0.3", {"wood_spec": {"head_stiffness_log": 1.3}}),
    ("wood head stiffness x e^-0.3", {"wood_spec": {"head_stiffness_log": 0.7}}),
    ("wood e_BG(25 m/s) 0.805", {"wood_law": {"damping_s_per_m": 0.0101140}}),
    ("wood softer bed (beta 64 1/m)", {"wood_law": {"beta_per_m": 64.0}}),
    ("string-bed law from the COR tests alone", {"law_source": "dynamic"}),
)


def main(argv=None) -> int:
    print(f"{'case':42s} {'centre':>7s} {'top':>7s} {'e_r margin':>11s}   (seed: 1.05, 1.14, > 0)")
    for label, kw in CASES:
        with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            c, t, m = ratios(**kw)
        print(f"{label:42s} {c:7.3f} {t:7.3f} {m:+11.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
