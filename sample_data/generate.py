"""Write the sample lab campaigns (``make sample-data``): one folder a racket.

For IS-10, TSL and EOS120A (the seed's Tables 1 and 2) and a 375 g wooden
racket (the seed's reference), each folder gets a complete lab campaign
synthesised from the physical truth of :mod:`racket_truth` (the frame: a
free-free beam whose mode shapes are those of real rackets) and
:mod:`contact_truth` (ball + strings: one law with hysteresis):

``properties.toml``   Table-1 data (the wooden racket's chosen from the literature, cited)
``points.csv``        ``point,x_m,y_m,region``: a grid over the string face + frame points
``hammer_test.uff``   roving-hammer test, UFF 58b time records, fixed accelerometer,
                      3 hits a point, with injected bad hits (double hits, a clipped
                      accelerometer record) -- which ones is in ``truth.json``
``cor_tests.csv``     ball on the head-clamped string bed, 16-35 m/s: the law integrated,
                      with contact times and peak forces
``static_tests.csv``  static load-deflection tests of the ball and the ball on the strings
``rebound_tests.csv`` free racket hit at about 30 m/s at a dozen locations: the same law
                      integrated against the racket's rigid-body and flexible modes
``campaign.toml``     names the files and the settings of ``modalid campaign``
``truth.json``        the truth: modes, shapes at the points, nodes of mode 1, rigid body,
                      string-bed law and its clamped behaviour, injected faults, how the
                      rebound tests were made

Every choice and its source: the module docs of racket_truth and contact_truth,
the comments in ``PROPERTIES`` and ``RACKETS`` below, and docs/sample_data.rst.
Everything is seeded and written with fixed formatting, and the truth is rounded
before it is sampled; regenerating reproduces the files within the tolerances of
sample_data/compare.py (decoded values: the tuned eigen-solution moves by
~1e-9 relative with the CPU's BLAS kernels), and a committed file so reproduced is
kept as it is.  Hammer records are quantised as by a 24-bit converter.

Run ``python sample_data/generate.py [--out DIR] [--only NAME ...]``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
if not __package__:      # run as a script (python sample_data/x.py): the repository is the import root
    sys.path.insert(0, str(HERE.parent))

from sample_data import racket_truth as rt  # noqa: E402

BALL_MASS_KG = 0.057
SAMPLE_RATE_HZ = 4096.0
N_SAMPLES = 2048               # 0.5 s records, 2 Hz resolution
OVERSAMPLING = 8               # the continuous signals are sampled at 8 x the rate, then
ANTI_ALIAS_HZ = 0.8 * SAMPLE_RATE_HZ / 2    # low-passed (8th-order Butterworth here, both channels)
ANTI_ALIAS_ORDER = 8           # and decimated: a DAQ's anti-alias filter
CLIP_FRACTION = 0.4            # the clipped record saturates at this fraction of its ringing amplitude
HITS_PER_POINT = 3
PULSE_WIDTH_S = 0.9e-3         # half-sine blow of a medium hammer tip (flat to -4 dB at 700 Hz)
PULSE_AMPLITUDE_N = 150.0
FORCE_NOISE_N = 0.05
RESPONSE_NOISE_M_PER_S2 = 0.2
ADC_BITS = 24
SHAPE_DIGITS = 10              # significant digits the truth is rounded to before sampling

# --------------------------------------------------------------------------- racket specs

_SEED_HEADER = """# Physical properties of the {name} racket, SI units.
# Source: Y. Kawazoe, "Computer aided performance prediction and estimation system for a
# tennis racket in terms of power and stability", Table 1 (length, face area, mass, CG,
# I_GY, I_GR about the grip 70 mm from the grip end, I_GX, string tension, 1st frequency).
# head_center_from_butt_m is not in the paper: it is chosen so that the free-racket reduced
# mass at the centre, 1/M_r = 1/M + (x_c - x_G)^2 / I_GY, reproduces Table 1's centre
# reduced mass of {mr} g.  The head semi-axes are chosen so that pi a b equals the face area
# and the ellipse ends inside the racket's length.
"""

PROPERTIES = {
    "is10": _SEED_HEADER.format(name="IS-10", mr=179) + """name = "IS-10"
length_m = 0.700
face_area_m2 = 0.0740
mass_kg = 0.241
cg_from_butt_m = 0.382
inertia_cg_kg_m2 = 0.0112
inertia_grip_kg_m2 = 0.0367
grip_axis_from_butt_m = 0.070
inertia_long_axis_kg_m2 = 0.00151
string_tension_n = 244.65   # 55 lb
head_center_from_butt_m = 0.5089
head_semi_axis_long_m = 0.175
head_semi_axis_cross_m = 0.1346
""",
    "tsl": _SEED_HEADER.format(name="TSL", mr=152) + """name = "TSL"
length_m = 0.710
face_area_m2 = 0.0742
mass_kg = 0.224
cg_from_butt_m = 0.379
inertia_cg_kg_m2 = 0.0110
inertia_grip_kg_m2 = 0.0324
grip_axis_from_butt_m = 0.070
inertia_long_axis_kg_m2 = 0.00121
string_tension_n = 244.65   # 55 lb
head_center_from_butt_m = 0.5315
head_semi_axis_long_m = 0.170
head_semi_axis_cross_m = 0.1389
""",
    "eos120a": _SEED_HEADER.format(name="EOS120A", mr=206) + """name = "EOS120A"
length_m = 0.690
face_area_m2 = 0.0760
mass_kg = 0.292
cg_from_butt_m = 0.363
inertia_cg_kg_m2 = 0.0140
inertia_grip_kg_m2 = 0.0390
grip_axis_from_butt_m = 0.070
inertia_long_axis_kg_m2 = 0.00178
string_tension_n = 351.41   # 79 lb
head_center_from_butt_m = 0.5045
head_semi_axis_long_m = 0.175
head_semi_axis_cross_m = 0.1382
""",
    "wood": """# Physical properties of a 375 g wooden racket (the seed's reference racket), SI units.
# The seed gives only its mass; every other value is chosen within what the literature gives
# for wooden frames (sources and reasons in docs/sample_data.rst and sample_data/generate.py):
# - mass 375 g: Y. Kawazoe, "Computer aided performance prediction and estimation system for
#   a tennis racket in terms of power and stability", Fig. 11 ("a wooden racket (375 g)").
# - length 27 in = 0.686 m, head about 65-70 sq in: the standard wooden frame; L. Taraborrelli
#   et al., "Materials have driven the historical development of the tennis racket", Applied
#   Sciences 9 (2019) 4352: rackets predating 1970 were mainly wooden, with head areas below
#   0.05 m^2, masses over 350 g and natural frequencies below 120 Hz.  Face 68 sq in here:
#   string-face ellipse 270 mm x 206 mm (a = 0.135 m, b = 0.103 m).
# - balance 0.330 m (13 mm head-light of the middle): ESTIMATED, a head-light frame.
# - I_GY = 0.0175 kg m^2: ESTIMATED from the radius of gyration about the CG of the three
#   frames of the seed's Table 1, k = sqrt(I_GY/M) = 0.308-0.317 L: k = 0.315 L gives
#   0.375 (0.315 x 0.686)^2 = 0.0175 kg m^2 (swingweight 0.0175 + 0.375 (0.330 - 0.10)^2 =
#   0.0373 kg m^2 = 373 kg cm^2).  H. Brody measured 0.0164 and 0.0175 kg m^2 about the two
#   in-plane axes through the CG of a Wilson T-2000 of the same era (quoted by Ashbaugh,
#   Chicone and Cushman, J. Dynamics and Differential Equations 3 (1991) 67).  Mass, length
#   and balance determine a racket's moment of inertia closely (Taraborrelli et al., Sports
#   Engineering 22 (2019) 1-9).  I_GR follows from the parallel-axis rule.
# - I_GX = 0.0010 kg m^2 (twistweight 10 kg cm^2): ESTIMATED; Brody's T-2000 has 0.00121
#   kg m^2 about its long axis; the narrow 9 in head gives less than the 740-760 cm^2 heads of
#   Table 1 despite the larger mass.
# - head centre 0.536 m: the string face ends 15 mm short of the tip (ESTIMATED geometry).
# - string tension 55 lb (gut; ESTIMATED).
name = "wood"
length_m = 0.686
face_area_m2 = 0.04387   # 68 sq in
mass_kg = 0.375
cg_from_butt_m = 0.330
inertia_cg_kg_m2 = 0.0175
inertia_grip_kg_m2 = 0.04285
grip_axis_from_butt_m = 0.070
inertia_long_axis_kg_m2 = 0.00100
string_tension_n = 244.65   # 55 lb
head_center_from_butt_m = 0.536
head_semi_axis_long_m = 0.135
head_semi_axis_cross_m = 0.103
""",
}

# Table 2 frequencies [Hz], the kind assigned to each (see racket_truth), damping ratios,
# the frame's shape parameters (racket_truth.RacketSpec, sources in docs/sample_data.rst),
# the string bed's truth (racket_truth.BallContact: exponential spring, damping exponent,
# damping chosen so the clamped e_BG at 25 m/s is e_bg_25), the fit band and a seed.
RACKETS = {
    "is10": dict(frequencies_hz=(205.0, 400.0, 493.0, 532.0), kinds=("bending", "torsion", "torsion", "bending"),
                 damping_ratio=(0.008, 0.011, 0.012, 0.009),
                 shape=dict(head_stiffness_log=0.7, handle_stiffness_log=0.0, shaft_stiffness_log=-0.35,
                            throat_bump_width_m=0.04),
                 alpha_n=98.0, beta_per_m=57.7, e_bg_25=0.84, damping_s_per_m=0.007616521336004762,
                 band_hz=(150.0, 700.0), seed=10, bootstrap=40),
    "tsl": dict(frequencies_hz=(200.0, 474.0, 557.0, 581.0), kinds=rt.MODE_KINDS,
                damping_ratio=(0.009, 0.012, 0.010, 0.013),
                shape=dict(head_stiffness_log=0.0, handle_stiffness_log=0.69, shaft_stiffness_log=-0.35,
                           throat_bump_width_m=0.08),
                alpha_n=98.0, beta_per_m=57.7, e_bg_25=0.825, damping_s_per_m=0.00843368683648206,
                band_hz=(150.0, 700.0), seed=20),
    "eos120a": dict(frequencies_hz=(137.0, 322.0, 391.0, 605.0), kinds=rt.MODE_KINDS,
                    damping_ratio=(0.010, 0.012, 0.011, 0.014),
                    shape=dict(head_stiffness_log=0.7, handle_stiffness_log=0.0, shaft_stiffness_log=-0.35,
                               throat_bump_width_m=0.04),
                    alpha_n=98.0, beta_per_m=64.0, e_bg_25=0.815, damping_s_per_m=0.009266870191851375,
                    band_hz=(100.0, 650.0), seed=30),
    # the wooden racket: only the 1st bending and 1st torsion are tuned; the 2nd bending and
    # 2nd torsion come out of the model (fit_shape=False)
    "wood": dict(frequencies_hz=(100.0, 360.0), kinds=("bending", "torsion"), fit_shape=False,
                 damping_ratio=(0.012, 0.014),
                 shape=dict(head_stiffness_log=1.0, handle_stiffness_log=0.69, shaft_stiffness_log=0.0),
                 alpha_n=98.0, beta_per_m=70.0, e_bg_25=0.80, damping_s_per_m=0.010417296538524013,
                 band_hz=(60.0, 500.0), seed=40),
}
DAMPING_EXPONENT = 0.6

# the tests (docs/sample_data.rst): COR tests on the head-clamped bed, rebound tests on the free racket
N_COR_TESTS = 12
COR_SPEEDS_M_PER_S = (16.0, 35.0)   # spans the approach speeds of the seed's forehand (about 30-34 m/s)
CLAMPED_DT_S = 2e-6
COR_E_SCATTER = 0.006               # ball-to-ball scatter of e_BG
SPEED_NOISE = 0.003                 # light gates
CONTACT_TIME_NOISE = 0.01           # force-sensor / high-speed-video timing
PEAK_FORCE_NOISE = 0.03
STATIC_FORCE_NOISE_N = 3.0          # load cell
REBOUND_SPEED_M_PER_S = 30.0        # the seed's free-racket tests, "about 30 m/s"
REBOUND_NOISE = 0.01
REBOUND_DT_S = 2e-6
REBOUND_LOCATIONS = ((-0.6, 0), (-0.35, 0), (-0.15, 0), (0, 0), (0.15, 0), (0.3, 0), (0.45, 0), (0.6, 0), (0.75, 0),
                     (0, 0.45), (0, -0.45), (0.35, 0.4))   # (u, v): x = x_c + u a, y = v b

# the ball's own law (static tests, specimen = ball): ITF forward deformation 0.56-0.74 cm
# under 80.1 N; F(6.5 mm) = 80 N with beta 70 1/m
BALL_LAW = {"alpha_n": 139.0, "beta_per_m": 70.0}


def spec_of(folder: str, props: dict) -> rt.RacketSpec:
    r = RACKETS[folder]
    return rt.RacketSpec(
        name=props["name"], folder=folder, length_m=props["length_m"], mass_kg=props["mass_kg"],
        cg_from_butt_m=props["cg_from_butt_m"], inertia_cg_kg_m2=props["inertia_cg_kg_m2"],
        inertia_long_axis_kg_m2=props["inertia_long_axis_kg_m2"],
        head_center_from_butt_m=props["head_center_from_butt_m"],
        head_semi_axis_long_m=props["head_semi_axis_long_m"], head_semi_axis_cross_m=props["head_semi_axis_cross_m"],
        frequencies_hz=tuple(r["frequencies_hz"]), kinds=tuple(r["kinds"]), damping_ratio=tuple(r["damping_ratio"]),
        fit_shape=r.get("fit_shape", True), **r["shape"])


def contact_of(folder: str) -> rt.BallContact:
    """The racket's string-bed truth (:class:`racket_truth.BallContact`).

    lambda was solved once (brentq on :func:`racket_truth.clamped_tests` at 25 m/s,
    dt 2 us) so that the clamped e_BG at 25 m/s is ``e_bg_25``; the value is stored
    here so that the files do not depend on a root solve (tests check the relation).
    """
    r = RACKETS[folder]
    return rt.BallContact(alpha_n=r["alpha_n"], beta_per_m=r["beta_per_m"], damping_s_per_m=r["damping_s_per_m"],
                          damping_exponent=DAMPING_EXPONENT, ball_mass_kg=BALL_MASS_KG)


# --------------------------------------------------------------------------- points

def make_points(props: dict):
    """Face grid (inside 0.92 of the string-face ellipse) + frame points; ids 1, 2, ..."""
    xc, a, b = props["head_center_from_butt_m"], props["head_semi_axis_long_m"], props["head_semi_axis_cross_m"]
    rows = []
    for u in (-0.8, -0.45, -0.1, 0.0, 0.25, 0.55, 0.8):
        for v in (-0.55, 0.0, 0.55):
            if u == 0.0 and v != 0.0:
                continue
            if u == -0.1:
                continue
            if u ** 2 + v ** 2 <= 0.92 ** 2:
                rows.append((xc + u * a, v * b, "face"))
    # the centre row across the face, for twist
    for v in (-0.8, -0.4, 0.4, 0.8):
        rows.append((xc, v * b, "face"))
    d = min(rt.FRAME_OFFSET_M, props["length_m"] - (xc + a) - 0.002)
    af, bf = a + d, b + d
    frame = [(0.03, 0.0), (0.12, 0.0), (0.25, 0.0), (xc - af, 0.0), (xc + 0.4 * a, bf * math.sqrt(1 - 0.16)),
             (xc - 0.5 * a, bf * math.sqrt(1 - 0.25)), (xc + 0.75 * a, bf * math.sqrt(1 - 0.5625)),
             (xc, bf), (xc, -bf), (xc + af, 0.0)]
    rows += [(x, y, "frame") for x, y in frame]
    rows.sort(key=lambda r: (r[2] != "face", round(r[0], 6), round(r[1], 6)))
    ids = [str(i + 1) for i in range(len(rows))]
    xy = np.array([[round(r[0], 4), round(r[1], 4)] for r in rows])
    return ids, xy, [r[2] for r in rows]


# --------------------------------------------------------------------------- writers

def _fmt(v, digits=7):
    return f"{float(v):.{digits}g}"


def write_csv(path: Path, header, rows):
    lines = [",".join(header)] + [",".join(r) for r in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _round_sig(a, digits=SHAPE_DIGITS):
    a = np.asarray(a, float)
    return np.array([float(f"{v:.{digits}g}") for v in a.ravel()]).reshape(a.shape)


def _quantise(x, bits=ADC_BITS):
    """A converter's quantisation: full scale = 1.25 x the record's peak, 2^bits levels."""
    fs = 1.25 * float(np.max(np.abs(x))) if np.any(x) else 1.0
    lsb = 2 * fs / 2 ** bits
    return np.round(x / lsb) * lsb


def _acquire(hit, rng, clip=False):
    """What the DAQ records of the continuous signals: anti-alias filter, decimation, noise, ADC.

    Both channels pass the same causal filter, so the FRF (their ratio) is
    unchanged in the pass band; the response of a clipped hit saturates at
    CLIP_FRACTION of its ringing amplitude (99th percentile of |response|): a
    sensor overloaded for a good part of the record.
    """
    from scipy import signal

    from modalid.io.records import Hit
    sos = signal.butter(ANTI_ALIAS_ORDER, ANTI_ALIAS_HZ, fs=hit.sample_rate_hz, output="sos")
    f = signal.sosfilt(sos, hit.force_n)[::OVERSAMPLING]
    x = signal.sosfilt(sos, hit.response, axis=0)[::OVERSAMPLING]
    f = f + FORCE_NOISE_N * rng.standard_normal(f.shape)
    x = x + RESPONSE_NOISE_M_PER_S2 * rng.standard_normal(x.shape)
    if clip:
        lim = CLIP_FRACTION * float(np.percentile(np.abs(x), 99))
        x = np.clip(x, -lim, lim)
    return Hit(input_point_id=hit.input_point_id, hit=hit.hit, sample_rate_hz=hit.sample_rate_hz / OVERSAMPLING,
               force_n=_quantise(f), response=_quantise(x), output_point_id=hit.output_point_id,
               response_kind=hit.response_kind, source=hit.source, label=hit.label or ("clipping" if clip else ""))


# --------------------------------------------------------------------------- one racket

def generate_racket(folder: str, out: Path, quiet=False) -> dict:
    from modalid.data import ModalModel
    from modalid.io.uff import write_uff_time_records
    from modalid.simulate import Fault, RigidBody, simulate_campaign

    r = RACKETS[folder]
    d = out / folder
    d.mkdir(parents=True, exist_ok=True)
    text = PROPERTIES[folder]
    (d / "properties.toml").write_text(text, encoding="utf-8")
    props = tomllib.loads(text)
    spec = spec_of(folder, props)
    truth = rt.solve_truth(spec)
    seed = r["seed"]

    # points and shapes (rounded: the committed truth is exactly what was sampled)
    ids, xy, region = make_points(props)
    write_csv(d / "points.csv", ["point", "x_m", "y_m", "region"],
              [[p, _fmt(x, 6), _fmt(y, 6), g] for p, (x, y), g in zip(ids, xy, region)])
    shapes = _round_sig(truth.mode_shapes(xy[:, 0], xy[:, 1]))
    freq = _round_sig(truth.frequency_hz)
    zeta = _round_sig(truth.damping_ratio)
    sim = np.ones(freq.size, bool)     # every truth mode; the anti-alias filter removes the high ones
    modal = ModalModel(natural_frequency_hz=freq[sim], damping_ratio=zeta[sim], point_id=ids, point_xy_m=xy,
                       point_region=region, mode_shape=shapes[:, sim])
    rigid = RigidBody(spec.mass_kg, spec.cg_from_butt_m, spec.inertia_cg_kg_m2, spec.inertia_long_axis_kg_m2)

    # hammer test: accelerometer on the rim beside the head centre (sees bending and twist);
    # every point hit HITS_PER_POINT times; bad hits replace good ones
    t2 = truth.table2_index
    cand = [i for i, g in enumerate(region) if g == "frame" and xy[i, 1] > 0]
    rel = np.abs(shapes[:, t2]) / np.max(np.abs(shapes[:, t2]), axis=0)
    sensor = ids[max(cand, key=lambda i: (float(np.min(rel[i])), -i))]     # sees every Table-2 mode best
    rng = np.random.default_rng(seed)
    # the overload happens on a blow where the 1st mode responds most (largest |phi_1| on the
    # face), so the clipped stretch is long; the double
    # hits anywhere else
    tip = ids[int(np.argmax(np.abs(shapes[:, t2[0]]) * (np.array(region) == "face")))]
    bad_points = list(rng.choice([p for p in ids if p not in (sensor, tip)], size=2, replace=False)) + [tip]
    faults = {(str(bad_points[0]), 2): Fault(double_hit_delay_s=0.004, double_hit_ratio=0.45),
              (str(bad_points[1]), 1): Fault(double_hit_delay_s=0.0025, double_hit_ratio=0.3)}
    clipped = (str(bad_points[2]), 3)       # accelerometer overload: clipped after the DAQ, below
    hits = simulate_campaign(modal, rigid, ids, [sensor], hits_per_point=HITS_PER_POINT, faults=faults, seed=seed,
                             sample_rate_hz=SAMPLE_RATE_HZ * OVERSAMPLING, n_samples=N_SAMPLES * OVERSAMPLING,
                             pulse_width_s=PULSE_WIDTH_S, pulse_amplitude_n=PULSE_AMPLITUDE_N, pretrigger_s=0.01,
                             response_kind="acceleration")
    hits = [_acquire(h, rng, clip=(h.input_point_id, h.hit) == clipped) for h in hits]
    write_uff_time_records(d / "hammer_test.uff", hits, binary=True, point_id=ids, point_xy_m=xy)
    injected = [{"input_point_id": p, "hit": h, "fault": f.name,
                 **({"double_hit_delay_s": f.double_hit_delay_s, "double_hit_ratio": f.double_hit_ratio}
                    if f.double_hit_delay_s is not None else {}),
                 **({"clip_fraction": f.clip_fraction, "clip_channel": f.clip_channel}
                    if f.clip_fraction is not None else {})}
                for (p, h), f in sorted(faults.items(), key=lambda kv: (int(kv[0][0]), kv[0][1]))]
    injected.append({"input_point_id": clipped[0], "hit": clipped[1], "fault": "clipping",
                     "clip_fraction": CLIP_FRACTION, "clip_channel": "response"})
    injected.sort(key=lambda d: (int(d["input_point_id"]), d["hit"]))

    # string bed: COR tests on the head-clamped bed and static tests, from the one law of the truth
    contact = contact_of(folder)
    speeds = np.round(np.linspace(COR_SPEEDS_M_PER_S[0], COR_SPEEDS_M_PER_S[1], N_COR_TESTS)
                      + rng.uniform(-0.4, 0.4, N_COR_TESTS), 2)
    clamped = rt.clamped_tests(contact, speeds, dt_s=CLAMPED_DT_S)
    e_true = clamped.rebound_speed_m_per_s / speeds
    # ball-to-ball scatter of e_BG, then the instruments (light gates, force sensor)
    e_test = e_true + COR_E_SCATTER * rng.standard_normal(speeds.size)
    cor = {"inbound_speed_m_per_s": speeds * (1 + SPEED_NOISE * rng.standard_normal(speeds.size)),
           "rebound_speed_m_per_s": e_test * speeds * (1 + SPEED_NOISE * rng.standard_normal(speeds.size)),
           "contact_time_s": clamped.contact_time_s * (1 + CONTACT_TIME_NOISE * rng.standard_normal(speeds.size)),
           "peak_force_n": clamped.peak_force_n * (1 + PEAK_FORCE_NOISE * rng.standard_normal(speeds.size))}
    write_csv(d / "cor_tests.csv", list(cor), [[_fmt(cor[c][i], 6) for c in cor] for i in range(len(speeds))])
    x_bs = np.linspace(0.002, 0.044, 15)
    x_b = np.linspace(0.002, 0.032, 12)
    f_bs = contact.elastic_force(x_bs) + STATIC_FORCE_NOISE_N * rng.standard_normal(x_bs.size)
    f_b = BALL_LAW["alpha_n"] * np.expm1(BALL_LAW["beta_per_m"] * x_b) + STATIC_FORCE_NOISE_N * rng.standard_normal(x_b.size)
    rows = ([[_fmt(f, 6), _fmt(x, 6), "ball_on_strings"] for f, x in zip(f_bs, x_bs)]
            + [[_fmt(f, 6), _fmt(x, 6), "ball"] for f, x in zip(f_b, x_b)])
    write_csv(d / "static_tests.csv", ["force_n", "deflection_m", "specimen"], rows)

    # rebound tests on the free racket, about 30 m/s, a dozen locations, integrated with the same law
    xc, a, b = props["head_center_from_butt_m"], props["head_semi_axis_long_m"], props["head_semi_axis_cross_m"]
    locs = np.array([(xc + u * a, v * b) for u, v in REBOUND_LOCATIONS])
    v_in = REBOUND_SPEED_M_PER_S + 0.4 * rng.standard_normal(len(locs))
    reb = rt.rebound_speeds(truth, locs[:, 0], locs[:, 1], v_in, contact, dt_s=REBOUND_DT_S)
    v_out = reb.rebound_speed_m_per_s
    meas_in = v_in * (1 + SPEED_NOISE * rng.standard_normal(len(locs)))
    meas_out = v_out * (1 + REBOUND_NOISE * rng.standard_normal(len(locs)))
    rows = [[_fmt(x, 5), _fmt(y, 5), _fmt(vi, 5), _fmt(vo, 5)] for (x, y), vi, vo in zip(locs, meas_in, meas_out)]
    rebound_truth = [{"x_m": round(float(x), 6), "y_m": round(float(y), 6), "inbound_speed_m_per_s": round(float(vi), 6),
                      "rebound_speed_m_per_s": round(float(vo), 6), "rebound_power": round(float(vo / vi), 6),
                      "contact_time_s": round(float(tc), 9)}
                     for (x, y), vi, vo, tc in zip(locs, v_in, v_out, reb.contact_time_s)]
    write_csv(d / "rebound_tests.csv", ["x_m", "y_m", "inbound_speed_m_per_s", "rebound_speed_m_per_s"], rows)

    # campaign.toml
    band = r["band_hz"]
    n_t2 = len(spec.frequencies_hz)
    in_band = [float(f) for f in freq if band[0] <= f <= band[1]]
    (d / "campaign.toml").write_text(f"""# The lab campaign of the {props['name']} racket (synthesised: see truth.json and generate.py).
# `modalid campaign {folder}` runs frf -> fit -> stringbed -> build from these files.
name = "{props['name']}"
properties = "properties.toml"
points = "points.csv"
rebound_tests = "rebound_tests.csv"

[frf]
records = "hammer_test.uff"
estimator = "H1"
# the accelerometer is at point {sensor} (the driving point gives the mass normalisation)

[fit]
band_hz = [{band[0]:.1f}, {band[1]:.1f}]
max_order = 40
method = "plscf"
modes = "auto"
# {len(in_band)} modes lie in the band

[stringbed]
cor_tests = "cor_tests.csv"
static_tests = "static_tests.csv"
ball_mass_kg = {BALL_MASS_KG}
law = "exponential"
e_bg_model = "constant"
""" + ("" if "bootstrap" not in r else f"""
[bootstrap]
# confidence intervals (docs/uncertainty.rst): replicas of the modes (resampled hits) and of the string bed
replicas = {r['bootstrap']}
"""), encoding="utf-8")

    # the truth
    all_shapes = {p: [float(v) for v in shapes[i]] for i, p in enumerate(ids)}
    doc = {
        "racket": props["name"],
        "model": ("free-free Euler-Bernoulli beam (bending in z) + torsion about x, FE with "
                  f"{rt.N_ELEMENTS} elements; see sample_data/racket_truth.py"),
        "modes": {
            "natural_frequency_hz": [float(f) for f in freq], "damping_ratio": [float(z) for z in zeta],
            "kind": list(truth.kind),
            "table2_mode_index": [int(i) for i in truth.table2_index],
            "table2_frequency_hz": [float(f) for f in spec.frequencies_hz],
            "in_fit_band": [bool(band[0] <= f <= band[1]) for f in freq],
            "simulated_in_hammer_test": [bool(s) for s in sim],
            "mode_shape_at_points": all_shapes,
            "units": {"mode_shape": "1/sqrt(kg)"},
        },
        "rigid_body": {"mass_kg": spec.mass_kg, "cg_from_butt_m": spec.cg_from_butt_m,
                       "inertia_cg_kg_m2": spec.inertia_cg_kg_m2,
                       "inertia_long_axis_kg_m2": spec.inertia_long_axis_kg_m2,
                       "centre_reduced_mass_kg": round(float(truth.reduced_mass_kg([xc], [0.0])[0]), 9)},
        "distributions": {k: round(float(v), 9) for k, v in truth.coefficients.items()},
        "hammer_test": {"file": "hammer_test.uff", "sensor_point_id": sensor, "response": "acceleration",
                        "sample_rate_hz": SAMPLE_RATE_HZ, "n_samples": N_SAMPLES, "hits_per_point": HITS_PER_POINT,
                        "pulse_width_s": PULSE_WIDTH_S, "pulse_amplitude_n": PULSE_AMPLITUDE_N,
                        "force_noise_n": FORCE_NOISE_N, "response_noise_m_per_s2": RESPONSE_NOISE_M_PER_S2,
                        "adc_bits": ADC_BITS, "anti_alias": f"Butterworth order {ANTI_ALIAS_ORDER} at {ANTI_ALIAS_HZ:g} Hz, "
                                      f"sampled at {OVERSAMPLING} x then decimated",
                        "rigid_body_motion": "free-free mass line 1/M + (x_i-x_G)(x_j-x_G)/I_GY + y_i y_j/I_GX",
                        "injected_bad_hits": injected},
        "frame": {"mode1_nodes_m": [round(float(v), 6) for v in truth.bending_nodes_m()],
                  "mode1_node_above_head_centre_m": round(float(truth.bending_nodes_m()[-1] - xc), 6),
                  "head_to_shaft_bending_stiffness": round(truth.coefficients["head_to_shaft_bending_stiffness"], 6),
                  "shape_parameters": dict(r["shape"])},
        "stringbed": {"law": "racket_truth.BallContact: F = max(0, F_el(d) + lambda F_ref (F_el/F_ref)^q d'), "
                             "F_el = alpha (exp(beta d) - 1), F_ref = 1000 N",
                      "alpha_n": contact.alpha_n, "beta_per_m": contact.beta_per_m,
                      "damping_s_per_m": contact.damping_s_per_m, "damping_exponent": contact.damping_exponent,
                      "ball_mass_kg": BALL_MASS_KG, "ball_law": "exponential", "ball_params": BALL_LAW,
                      "clamped_truth": {"inbound_speed_m_per_s": [float(v) for v in speeds],
                                        "e_bg": [round(float(v), 6) for v in e_true],
                                        "contact_time_s": [round(float(v), 9) for v in clamped.contact_time_s],
                                        "peak_force_n": [round(float(v), 3) for v in clamped.peak_force_n]},
                      "cor_tests": (f"the law integrated on the head-clamped bed (RK4, dt {CLAMPED_DT_S:g} s); e_BG "
                                    f"scatter {COR_E_SCATTER:g} (ball to ball), speeds {100 * SPEED_NOISE:g} %, "
                                    f"contact time {100 * CONTACT_TIME_NOISE:g} %, peak force {100 * PEAK_FORCE_NOISE:g} %"),
                      "static_tests": f"F_el of the law (ball_on_strings) and the ball's own law; load cell {STATIC_FORCE_NOISE_N:g} N"},
        "rebound_tests": {
            "method": ("the same law (racket_truth.BallContact) between the ball (a point mass) and the free racket: "
                       "3 rigid-body modes + every flexible truth mode below 2500 Hz with modal damping, RK4 "
                       f"dt {REBOUND_DT_S:g} s (racket_truth.rebound_speeds); none of the approximations of the "
                       "impact method"),
            "noise": (f"inbound speed 0.4 m/s scatter (measured {100 * SPEED_NOISE:g} %), rebound speed measured "
                      f"with {100 * REBOUND_NOISE:g} % noise"),
            "true": rebound_truth},
        "n_table2_modes": n_t2,
    }
    (d / "truth.json").write_text(json.dumps(doc, indent=1, sort_keys=False) + "\n", encoding="utf-8")
    if not quiet:
        print(f"{folder}: {len(ids)} points, {len(hits)} hits ({len(injected)} bad), modes "
              + ", ".join(f"{f:.1f}" for f in freq[freq < band[1] + 100]) + " Hz", flush=True)
    return doc


def _keep_or_replace(made: Path, folder: Path) -> list[str]:
    """Move the regenerated files of ``made`` into ``folder``, keeping each existing file that the new one
    reproduces within the numerics' tolerances (:mod:`sample_data.compare`: the tree stays clean); the
    names of the files replaced.  The replacements are one output set (:class:`modalid.outputs.OutputSet`:
    unnamed files linked into place at the end, all or none, nothing left if killed)."""
    import shutil

    from modalid.outputs import OutputSet
    from sample_data.compare import difference
    replaced = []
    with OutputSet() as outs:
        for new in sorted(made.iterdir()):
            old = folder / new.name
            if old.is_file() and difference(new, old) is None:
                continue
            shutil.copyfile(new, outs.add(old, named=True))
            replaced.append(new.name)
    return replaced


def main(argv=None) -> int:
    import tempfile
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE, help="folder to write the racket folders into")
    ap.add_argument("--only", nargs="*", choices=sorted(RACKETS), help="only these rackets")
    args = ap.parse_args(argv)
    for folder in args.only or RACKETS:
        with tempfile.TemporaryDirectory(prefix="sample-data-") as tmp:
            generate_racket(folder, Path(tmp))
            replaced = _keep_or_replace(Path(tmp) / folder, args.out / folder)
        print(f"{folder}: " + (f"wrote {', '.join(replaced)}" if replaced else "unchanged")
              + " (files reproduced within the tolerances of sample_data/compare.py are kept)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
