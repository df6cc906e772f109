"""An independent scalar implementation of docs/equations.rst §1-11 compared with impact.predict.

The reference below is written only from docs/equations.rst and docs/formats.rst, the seed
paper (Kawazoe, eqs. 1-5 and the text after eq. 5) and docs/worked_example.rst: one
Python loop iteration per impact point, ``math`` only, nothing imported from
``impact``.  It is first checked against the worked example to six digits, then
compared column by column with :func:`impact.predict` on random rackets
(random Properties within physical ranges, several modes, face points at which
the shapes are evaluated exactly), both string-bed laws, constant and linear
e_BG, free and hand-held grips, racket speed given and from the swing model,
points outside the face, speeds outside the tested range, clamped e_r and a
rigid frame; and with the ``impact predict`` CLI's CSV on a model file.

Tolerances: relative 1e-9 where both sides are closed form (exponential law);
relative 1e-8 for the power law, whose contact stiffness the engine finds by a
root solve (the reference uses the closed form sqrt(K)^((p+1)/(p-1)) =
C (p k)^(p/(p-1)) / k, derived from seed eqs. 1-2); relative 1e-6 at a mode
exactly on the removable singularity f = 1/(2 Tc) of the half-sine spectrum;
relative 1e-8 for the CLI's CSV, which holds 9 significant digits.
"""
from __future__ import annotations

import csv
import math
import random

import numpy as np
import pytest

from modalid.data import Ball, ModalModel, Properties, RacketModel, StringBed

# float results through BLAS/LAPACK: .ci/run runs them again under a second OpenBLAS core type
pytestmark = pytest.mark.numerics

NUMERIC = (
    "x_m", "y_m", "ball_speed_m_per_s", "racket_speed_m_per_s", "approach_speed_m_per_s",
    "reduced_mass_kg", "e_bg", "stiffness_n_per_m", "contact_time_s", "mean_force_n", "peak_force_n",
    "impulse_n_s", "deformation_m", "ball_deformation_m", "string_deformation_m", "vibration_energy_j",
    "string_bed_energy_j", "cor", "rebound_power", "ball_exit_speed_m_per_s", "twist_angle_rad",
)
PREDICTION_COLUMNS = NUMERIC + ("flags",)   # docs/formats.rst, predictions, in this order
NAN = float("nan")


# =========================================================================== the reference (math only)

def ref_law_deflection(law, p, force):
    """x(F) of a restoring-force law [m] (docs/identification.rst §6)."""
    if law == "exponential":
        return math.log1p(force / p["alpha_n"]) / p["beta_per_m"]
    return (force / p["k_n_per_m_p"]) ** (1.0 / p["exponent"])


def ref_sqrt_stiffness(law, p, c):
    """sqrt(K) solving C sqrt(K) = f(K) (seed eqs. 1-2) in closed form."""
    if law == "exponential":
        a, b = p["alpha_n"], p["beta_per_m"]
        return 0.5 * b * (c + math.sqrt(c * c + 4.0 * a / b))
    # power law F = k x^p: K = p k x^(p-1), f(K) = k (K / (p k))^(p/(p-1)).
    # C s = k (p k)^-q s^(2q) with s = sqrt(K), q = p/(p-1): s^(2q-1) = C (p k)^q / k.
    k, n = p["k_n_per_m_p"], p["exponent"]
    q = n / (n - 1.0)
    return (c * (n * k) ** q / k) ** ((n - 1.0) / (n + 1.0))


def ref_spectrum(f, fmax, tc):
    """|S(f)| of the half-sine pulse [N s] (docs/equations.rst §5)."""
    u = 2.0 * f * tc
    if abs(1.0 - u * u) < 1e-12:
        return fmax * tc / 2.0
    return abs(2.0 * fmax * tc * math.cos(math.pi * f * tc) / (math.pi * (1.0 - u * u)))


def ref_rigid_body(props, grip, hand_mass):
    """(M, x_G, I_GY, I_GX) of the rigid body; the hand joins it at the grip axis (docs/equations.rst §1)."""
    m, xg, igy, igx = props["M"], props["xG"], props["IGY"], props["IGX"]
    if grip == "hand":
        xh = props["xgrip"]
        mt = m + hand_mass
        xgt = (m * xg + hand_mass * xh) / mt
        igy = igy + m * (xg - xgt) ** 2 + hand_mass * (xh - xgt) ** 2
        m, xg = mt, xgt          # a point mass on the long axis leaves I_GX unchanged
    return m, xg, igy, igx


def ref_reduced_mass(props, x, y, grip="free", hand_mass=1.0):
    m, xg, igy, igx = ref_rigid_body(props, grip, hand_mass)
    return 1.0 / (1.0 / m + (x - xg) ** 2 / igy + y * y / igx)


def ref_swing_speed(props, x, torque, arm_inertia, shoulder_to_grip, grip_axis=None):
    """V_R = L_X sqrt(pi N_s / I_s) (docs/equations.rst §9, seed text after eq. 5); the racket alone in I_s."""
    xgrip = props["xgrip"] if grip_axis is None else grip_axis
    i_s = arm_inertia + props["IGY"] + props["M"] * (shoulder_to_grip + props["xG"] - xgrip) ** 2
    return (shoulder_to_grip + x - xgrip) * math.sqrt(math.pi * torque / i_s)


def ref_point(rk, x, y, v, vr, phis, grip="free", hand_mass=1.0):
    """Every predictions column at one impact point, and the set of flags.

    rk: plain dict of the racket; phis: phi_jk at the impact point (None = rigid frame).
    """
    p = rk["props"]
    flags = set()
    if phis is None:
        flags.add("rigid")
    row = dict.fromkeys(NUMERIC, NAN)
    # outside the face: no values at the impact; the point and the (run-wide) ball speed are kept
    row.update(x_m=x, y_m=y, ball_speed_m_per_s=v)
    on_face = ((x - p["xc"]) / p["a"]) ** 2 + (y / p["b"]) ** 2 <= 1.0 + 1e-12   # inside or on the ellipse
    if not on_face:
        flags.add("outside_face")
        return row, flags
    mb = rk["mB"]
    mr = ref_reduced_mass(p, x, y, grip, hand_mass)
    u = v + vr
    ebg = rk["e0"] + rk["e1"] * u
    if not (rk["smin"] * (1 - 1e-9) <= u <= rk["smax"] * (1 + 1e-9)):
        flags.add("speed_outside_tested_range")
    ratio = mb / mr
    c = u * (1.0 + ebg) * math.sqrt(mb) / (math.pi * math.sqrt(1.0 + ratio))
    sk = ref_sqrt_stiffness(rk["law"], rk["params"], c)
    k = sk * sk
    fmean = c * sk
    tc = math.pi * math.sqrt(mb / (k * (1.0 + ratio)))
    fmax = math.pi * fmean / 2.0
    impulse = fmean * tc
    defl = ref_law_deflection(rk["law"], rk["params"], fmax)
    if rk["ball_law"] is not None:
        ball_defl = ref_law_deflection(rk["ball_law"], rk["ball_params"], fmax)
        string_defl = defl - ball_defl
    else:
        ball_defl = string_defl = NAN
    mu = mb * mr / (mb + mr)
    e0 = 0.5 * mu * u * u
    e2 = e0 * (1.0 - ebg * ebg)
    e1 = 0.0
    for phi, f in zip(phis or (), rk["freqs"]):
        s = ref_spectrum(f, fmax, tc)
        e1 += 0.5 * phi * phi * s * s
    er2 = ebg * ebg - e1 / e0
    if er2 < 0.0:
        er = 0.0
        flags.add("cor_clamped")
        e1 = e0 - e2            # the clamped outcome's energy balance: E1 + E2 = E0, never more
    else:
        er = math.sqrt(er2)
    e = (er - ratio) / (1.0 + ratio)
    vb = e * v + (1.0 + e) * vr
    twist = y * impulse * tc / (2.0 * p["IGX"])
    row.update(ball_speed_m_per_s=v, racket_speed_m_per_s=vr, approach_speed_m_per_s=u, reduced_mass_kg=mr,
               e_bg=ebg, stiffness_n_per_m=k, contact_time_s=tc, mean_force_n=fmean, peak_force_n=fmax,
               impulse_n_s=impulse, deformation_m=defl, ball_deformation_m=ball_defl,
               string_deformation_m=string_defl, vibration_energy_j=e1, string_bed_energy_j=e2, cor=er,
               rebound_power=e, ball_exit_speed_m_per_s=vb, twist_angle_rad=twist)
    return row, flags


# =========================================================================== the reference vs docs/worked_example.rst

WE_RACKET = dict(
    props=dict(M=0.241, xG=0.382, IGY=0.0112, IGX=0.00151, xgrip=0.07, xc=0.5089, a=0.175, b=0.1346),
    mB=0.057, law="exponential", params={"alpha_n": 98.0, "beta_per_m": 57.7}, e0=0.83, e1=0.0,
    smin=20.0, smax=30.0, ball_law=None, ball_params=None, freqs=(205.0,))

WE_CENTRE = dict(reduced_mass_kg=0.178908, stiffness_n_per_m=54674.3, contact_time_s=0.00279344,
                 mean_force_n=849.562, peak_force_n=1334.49, impulse_n_s=2.37320, deformation_m=0.0464853,
                 vibration_energy_j=0.0, string_bed_energy_j=6.05166, cor=0.83, rebound_power=0.387836,
                 ball_exit_speed_m_per_s=31.6351, twist_angle_rad=0.0)
WE_OFF = dict(reduced_mass_kg=0.105796, stiffness_n_per_m=48308.7, contact_time_s=0.00275098,
              mean_force_n=739.239, peak_force_n=1161.19, impulse_n_s=2.03363, deformation_m=0.0442506,
              vibration_energy_j=1.60089, string_bed_energy_j=5.18576, cor=0.769974, rebound_power=0.150249,
              ball_exit_speed_m_per_s=24.5075, twist_angle_rad=0.0740990)


@pytest.mark.parametrize("x, y, phis, expected", [(0.509, 0.0, None, WE_CENTRE), (0.600, 0.040, (1.2,), WE_OFF)])
def test_reference_reproduces_worked_example(x, y, phis, expected):
    row, flags = ref_point(WE_RACKET, x, y, 10.0, 20.0, phis)
    for name, want in expected.items():
        assert row[name] == pytest.approx(want, rel=6e-6, abs=1e-12), name
    assert flags == ({"rigid"} if phis is None else set())


def test_reference_worked_example_spectrum_swing_and_hand():
    # S(205 Hz) [N s] of both worked-example impacts
    for x, y, phis, s_want in [(0.509, 0.0, None, 1.72261), (0.600, 0.040, (1.2,), 1.49113)]:
        row, _ = ref_point(WE_RACKET, x, y, 10.0, 20.0, phis)
        assert ref_spectrum(205.0, row["peak_force_n"], row["contact_time_s"]) == pytest.approx(s_want, rel=6e-6)
    p = WE_RACKET["props"]
    assert ref_swing_speed(p, 0.509, 56.9, 0.3, 0.6) == pytest.approx(19.4205, rel=6e-6)
    assert ref_reduced_mass(p, 0.45, 0.0, "hand", 1.0) == pytest.approx(0.238390, rel=6e-6)
    assert ref_reduced_mass(p, 0.45, 0.0) == pytest.approx(0.219191, rel=6e-6)


def test_reference_power_law_closed_form_solves_eqs_1_2():
    # the closed form for the power law satisfies C sqrt(K) = f(K) (checked by the law's own F(K))
    prm = {"k_n_per_m_p": 3.0e6, "exponent": 1.8}
    for c in (0.5, 3.0, 7.0):
        sk = ref_sqrt_stiffness("power", prm, c)
        k, n = prm["k_n_per_m_p"], prm["exponent"]
        f_of_k = k * (sk * sk / (n * k)) ** (n / (n - 1.0))
        assert c * sk == pytest.approx(f_of_k, rel=1e-12)


# =========================================================================== random rackets

def random_racket(rng: random.Random, law="exponential", e_bg="constant", modal=True, ball_law=False,
                  n_face=None):
    """A random RacketModel within physical ranges, and the same data as a plain dict for the reference."""
    length = rng.uniform(0.66, 0.74)
    a = rng.uniform(0.15, 0.19)
    b = rng.uniform(0.11, 0.14)
    xc = rng.uniform(length - a - 0.03, length - a - 0.005)
    mass = rng.uniform(0.20, 0.40)
    xg = rng.uniform(0.30, 0.40)
    xgrip = rng.uniform(0.05, 0.09)
    props = Properties(name=f"rand-{rng.randrange(10**6)}", length_m=length, face_area_m2=math.pi * a * b,
                       mass_kg=mass, cg_from_butt_m=xg, inertia_cg_kg_m2=rng.uniform(0.008, 0.018),
                       inertia_long_axis_kg_m2=rng.uniform(0.0008, 0.0025), head_center_from_butt_m=xc,
                       head_semi_axis_long_m=a, head_semi_axis_cross_m=b, grip_axis_from_butt_m=xgrip)
    if law == "exponential":
        params = {"alpha_n": rng.uniform(50.0, 200.0), "beta_per_m": rng.uniform(40.0, 80.0)}
    else:
        n = rng.uniform(1.3, 2.5)
        x_ref = rng.uniform(0.03, 0.05)          # about 1 kN at 3-5 cm
        params = {"k_n_per_m_p": 1000.0 / x_ref ** n, "exponent": n}
    smin = rng.uniform(12.0, 22.0)
    smax = smin + rng.uniform(8.0, 15.0)
    if e_bg == "constant":
        e0, e1 = rng.uniform(0.70, 0.90), 0.0
    else:
        e1 = rng.uniform(-0.004, 0.002)
        e0 = rng.uniform(0.72, 0.88) - e1 * 0.5 * (smin + smax)
    bl, bp = None, {}
    if ball_law:
        if law == "exponential":       # stiffer than ball + strings in series
            bl, bp = "exponential", {"alpha_n": params["alpha_n"], "beta_per_m": params["beta_per_m"] * rng.uniform(1.5, 3.0)}
        else:
            bl, bp = "power", {"k_n_per_m_p": params["k_n_per_m_p"] * rng.uniform(2.0, 5.0), "exponent": params["exponent"]}
    mb = rng.uniform(0.056, 0.0594)
    sb = StringBed(law=law, params=params, e_bg_model=e_bg, e_bg_intercept=e0, e_bg_slope_s_per_m=e1,
                   speed_min_m_per_s=smin, speed_max_m_per_s=smax, ball_mass_kg=mb, ball_law=bl, ball_params=bp)
    face = []
    n_face = n_face or rng.randint(12, 30)
    while len(face) < n_face:
        r, t = math.sqrt(rng.uniform(0.0, 0.95)), rng.uniform(0.0, 2 * math.pi)
        face.append((xc + r * a * math.cos(t), r * b * math.sin(t)))
    face.append((xc, 0.0))
    frame = [(rng.uniform(0.05, xc - a), 0.0) for _ in range(3)]
    n_modes = rng.randint(2, 5)
    freqs = sorted(rng.uniform(100.0, 700.0) for _ in range(n_modes))
    # smooth random shape fields evaluated at the model points themselves (1/sqrt(kg))
    coef = [[rng.gauss(0.0, 1.0) for _ in range(6)] for _ in range(n_modes)]

    def shape(k, x, y):
        c = coef[k]
        s, t = (x - xc) / a, y / b
        return c[0] + c[1] * s + c[2] * t + c[3] * s * s + c[4] * s * t + c[5] * t * t * s

    pts = face + frame
    values = [[shape(k, x, y) for k in range(n_modes)] for x, y in pts]
    # a racket's point has an effective modal mass 1/phi^2 of at least M/50 (modalid.model.checks): fields that
    # move more are scaled down to 80 % of that bound, so every random racket is a possible one
    peak = max(abs(v) for row in values for v in row)
    bound = 0.8 / math.sqrt(mass / 50.0)
    if peak > bound:
        values = [[v * bound / peak for v in row] for row in values]
    mm = ModalModel(natural_frequency_hz=freqs, damping_ratio=[rng.uniform(0.002, 0.02) for _ in freqs],
                    point_id=[f"p{i}" for i in range(len(pts))], point_xy_m=pts,
                    point_region=["face"] * len(face) + ["frame"] * len(frame),
                    mode_shape=values)
    model = RacketModel(name=props.name, properties=props, modal=mm if modal else None, stringbed=sb,
                        ball=Ball(mass_kg=mb))
    ref = dict(props=dict(M=mass, xG=xg, IGY=props.inertia_cg_kg_m2, IGX=props.inertia_long_axis_kg_m2,
                          xgrip=xgrip, xc=xc, a=a, b=b),
               mB=mb, law=law, params=params, e0=e0, e1=e1, smin=smin, smax=smax, ball_law=bl,
               ball_params=bp, freqs=tuple(freqs),
               shapes={(x, y): tuple(float(v) for v in row) for (x, y), row in zip(pts, mm.mode_shape)},
               face=face)
    return model, ref


def predict_engine(model, points, **cond):
    import impact
    return impact.predict(model, np.asarray(points, dtype=float), impact.Conditions(**cond))


def compare(pred, rows, rtol, where):
    """Assert every predictions column of ``pred`` equals the reference rows (NaN where the reference is NaN)."""
    df = pred.to_dataframe()
    assert tuple(df.columns) == PREDICTION_COLUMNS
    assert len(df) == len(rows)
    for i, (row, flags) in enumerate(rows):
        for name in NUMERIC:
            got, want = float(df[name].iloc[i]), row[name]
            if math.isnan(want):
                assert math.isnan(got), f"{where}: point {i} ({row['x_m']}, {row['y_m']}) {name}: {got} != NaN"
            else:
                assert math.isclose(got, want, rel_tol=rtol, abs_tol=1e-13), \
                    f"{where}: point {i} ({row['x_m']}, {row['y_m']}) {name}: engine {got!r}, reference {want!r}"
        words = set(w for w in df["flags"].iloc[i].split(";") if w)
        assert words == flags, f"{where}: point {i} flags engine {sorted(words)}, reference {sorted(flags)}"


def case_rows(ref, points, v, vr, grip="free", hand_mass=1.0, swing=None, modal=True):
    rows = []
    for x, y in points:
        if vr is None:
            speed = ref_swing_speed(ref["props"], x, *swing)
        else:
            speed = vr
        phis = ref["shapes"][(x, y)] if modal else None
        rows.append(ref_point(ref, x, y, v, speed, phis, grip, hand_mass))
    return rows


CASES = [  # (law, e_bg, grip, racket speed given?, ball law?, modal?)
    ("exponential", "constant", "free", True, False, True),
    ("exponential", "linear", "hand", True, True, True),
    ("exponential", "constant", "hand", False, False, True),
    ("exponential", "linear", "free", False, True, False),
    ("power", "constant", "free", True, True, True),
    ("power", "linear", "hand", False, False, True),
    ("power", "constant", "hand", True, False, False),
    ("power", "linear", "free", False, True, True),
]


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("law, e_bg, grip, given, ball_law, modal", CASES)
def test_engine_matches_reference_on_random_rackets(seed, law, e_bg, grip, given, ball_law, modal):
    rng = random.Random(1000 * seed + CASES.index((law, e_bg, grip, given, ball_law, modal)))
    model, ref = random_racket(rng, law, e_bg, modal, ball_law)
    p = ref["props"]
    v = rng.uniform(5.0, 20.0)
    points = list(ref["face"])
    # points outside the face: beyond the tip, beside the head, in the throat
    points += [(p["xc"] + 1.02 * p["a"], 0.0), (p["xc"], 1.05 * p["b"]), (p["xc"] - p["a"] - 0.02, 0.0)]
    for pt in points[-3:]:
        ref["shapes"][pt] = tuple(0.0 for _ in ref["freqs"])
    hand_mass = rng.uniform(0.5, 1.5)
    kw = dict(ball_speed_m_per_s=v, grip=grip, hand_mass_kg=hand_mass)
    if given:
        vr = rng.uniform(0.0, 30.0)
        kw["racket_speed_m_per_s"] = vr
        swing = None
    else:
        import impact
        vr = None
        swing = (rng.uniform(30.0, 80.0), rng.uniform(0.1, 0.5), rng.uniform(0.5, 0.8))
        kw["swing"] = impact.Swing(torque_n_m=swing[0], arm_inertia_kg_m2=swing[1], shoulder_to_grip_m=swing[2])
    pred = predict_engine(model, points, **kw)
    rows = case_rows(ref, points, v, vr, grip, hand_mass, swing, modal)
    rtol = 1e-9 if law == "exponential" else 1e-8
    compare(pred, rows, rtol, f"{law}/{e_bg}/{grip}/{'given' if given else 'swing'}/seed{seed}")
    # the cases above must exercise what they claim
    flags = [f for _, f in rows]
    assert sum("outside_face" in f for f in flags) == 3
    assert all(("rigid" in f) == (not modal) for f in flags)


def test_swing_grip_axis_override():
    """Swing.grip_axis_m replaces the racket's grip axis in L_X and I_s (docs/equations.rst §9)."""
    import impact
    rng = random.Random(77)
    model, ref = random_racket(rng)
    pts = ref["face"][:6]
    swing = (56.9, 0.3, 0.6, 0.11)
    pred = predict_engine(model, pts, ball_speed_m_per_s=10.0,
                          swing=impact.Swing(torque_n_m=56.9, arm_inertia_kg_m2=0.3, shoulder_to_grip_m=0.6,
                                             grip_axis_m=0.11))
    compare(pred, case_rows(ref, pts, 10.0, None, swing=swing), 1e-9, "grip-axis override")


def test_flags_speed_range_and_clamped_cor():
    """Approach speeds below, inside and above the tested range; modes strong enough to clamp e_r at 0."""
    rng = random.Random(5)
    model, ref = random_racket(rng, "exponential", "linear", ball_law=True)
    # scale the shapes up to 98 % of what a racket's point may move (an effective modal mass of M/50) and take
    # slow modes (110-180 Hz, well below 1/Tc), so that some points lose more than e_BG^2 E0 to vibration
    mm = model.modal
    scale = 0.98 / math.sqrt(model.properties.mass_kg / 50.0) / float(np.abs(mm.mode_shape).max())
    slow = tuple(float(f) for f in np.linspace(110.0, 180.0, mm.n_modes))
    ref["freqs"] = slow
    big = ModalModel(natural_frequency_hz=slow, damping_ratio=mm.damping_ratio,
                     point_id=mm.point_id, point_xy_m=mm.point_xy_m, point_region=mm.point_region,
                     mode_shape=np.asarray(mm.mode_shape) * scale)
    model = model.replace(modal=big)
    ref["shapes"] = {k: tuple(scale * s for s in v) for k, v in ref["shapes"].items()}
    pts = ref["face"]
    seen = set()
    for u in (0.5 * ref["smin"], ref["smin"], 0.5 * (ref["smin"] + ref["smax"]), ref["smax"], 1.4 * ref["smax"]):
        v, vr = 0.4 * u, 0.6 * u
        pred = predict_engine(model, pts, ball_speed_m_per_s=v, racket_speed_m_per_s=vr)
        rows = case_rows(ref, pts, v, vr)
        compare(pred, rows, 1e-9, f"U={u}")
        for _, f in rows:
            seen |= f
        inside = ref["smin"] <= u <= ref["smax"]
        assert all(("speed_outside_tested_range" in f) != inside for _, f in rows)
    assert "cor_clamped" in seen
    clamped = pred.has_flag("cor_clamped")
    assert np.all(pred["cor"][clamped] == 0.0)
    # energy is never created: where the spectral E1 exceeds E0 e_BG^2, E1 + E2 = E0 is reported
    e0 = pred.intermediate["e0_j"][clamped]
    np.testing.assert_allclose(pred["vibration_energy_j"][clamped] + pred["string_bed_energy_j"][clamped], e0,
                               rtol=1e-12)
    assert np.all(pred.intermediate["vibration_energy_spectral_j"][clamped] > pred["vibration_energy_j"][clamped])


def test_mode_on_the_spectrum_singularity():
    """A mode at exactly f = 1/(2 Tc) of the impact: S = F_max Tc / 2 (removable singularity, docs/equations.rst §5)."""
    rng = random.Random(11)
    model, ref = random_racket(rng, modal=True)
    x, y = ref["face"][0]
    row, _ = ref_point(ref, x, y, 10.0, 15.0, None)           # Tc does not depend on the modes
    f_sing = 1.0 / (2.0 * row["contact_time_s"])
    mm = model.modal
    freqs = np.array(mm.natural_frequency_hz, dtype=float)
    freqs[0] = f_sing
    model = model.replace(modal=ModalModel(natural_frequency_hz=freqs, damping_ratio=mm.damping_ratio,
                                           point_id=mm.point_id, point_xy_m=mm.point_xy_m,
                                           point_region=mm.point_region, mode_shape=mm.mode_shape))
    ref["freqs"] = tuple(float(f) for f in freqs)
    pred = predict_engine(model, [(x, y)], ball_speed_m_per_s=10.0, racket_speed_m_per_s=15.0)
    compare(pred, case_rows(ref, [(x, y)], 10.0, 15.0), 1e-6, "f = 1/(2 Tc)")


def test_ball_mass_is_the_balls_not_the_string_bed_fits():
    """m_B is the /ball group's mass (the ball that hits), not the string-bed fit's ball_mass_kg."""
    rng = random.Random(9)
    model, ref = random_racket(rng)
    model = model.replace(ball=Ball(mass_kg=0.0585))
    assert abs(model.stringbed.ball_mass_kg - 0.0585) > 5e-4
    ref["mB"] = 0.0585
    pts = ref["face"][:8]
    pred = predict_engine(model, pts, ball_speed_m_per_s=10.0, racket_speed_m_per_s=15.0)
    compare(pred, case_rows(ref, pts, 10.0, 15.0), 1e-9, "ball mass from /ball")


@pytest.mark.filterwarnings("ignore:.*mode shapes are extrapolated:modalid.errors.PhysicsWarning")  # sparse rim
def test_points_between_face_points_are_finite():
    """Between the face points the interpolated shapes give finite values and 0 <= e_r <= e_BG."""
    rng = random.Random(3)
    model, ref = random_racket(rng, "power", "linear", ball_law=True)
    p = ref["props"]
    pts = []
    for i in range(60):
        r, t = math.sqrt(rng.uniform(0.0, 0.999)), rng.uniform(0.0, 2 * math.pi)
        pts.append((p["xc"] + r * p["a"] * math.cos(t), r * p["b"] * math.sin(t)))
    pts += [(p["xc"] + p["a"], 0.0), (p["xc"], -p["b"]), (p["xc"] - p["a"], 0.0)]     # on the rim: on the face
    pred = predict_engine(model, pts, ball_speed_m_per_s=12.0, racket_speed_m_per_s=10.0)
    df = pred.to_dataframe()
    for name in NUMERIC:
        assert np.all(np.isfinite(df[name].to_numpy(float))), name
    assert np.all(df["cor"] >= 0) and np.all(df["cor"] <= df["e_bg"] + 1e-15)
    assert not any("outside_face" in f for f in df["flags"])
    # columns that do not depend on the modes still match the reference exactly
    rows = case_rows(ref, pts, 12.0, 10.0, modal=False)
    for i, (row, _) in enumerate(rows):
        for name in ("reduced_mass_kg", "stiffness_n_per_m", "contact_time_s", "impulse_n_s", "deformation_m",
                     "ball_deformation_m", "string_bed_energy_j", "twist_angle_rad"):
            assert math.isclose(df[name].iloc[i], row[name], rel_tol=1e-7, abs_tol=1e-13), (i, name)


# =========================================================================== the CLI's CSV

def test_cli_predictions_csv_matches_reference(tmp_path):
    from impact.cli import main
    from modalid.model.file import write_model

    rng = random.Random(2024)
    model, ref = random_racket(rng, "exponential", "linear", ball_law=True)
    path = write_model(tmp_path / "r.h5", model)
    p = ref["props"]
    pts = list(ref["face"]) + [(p["xc"] + 1.1 * p["a"], 0.0)]
    with open(tmp_path / "pts.csv", "w") as fh:
        fh.write("x_m,y_m\n" + "".join(f"{x!r},{y!r}\n" for x, y in pts))
    out = tmp_path / "pred.csv"
    rc = main(["predict", str(path), "--points", str(tmp_path / "pts.csv"), "--ball-speed-m-per-s", "11",
               "--torque-n-m", "60", "--arm-inertia-kg-m2", "0.3", "--shoulder-to-grip-m", "0.62",
               "--grip", "hand", "--hand-mass-kg", "0.9", "-o", str(out)])
    assert rc == 0
    with open(out, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        table = list(reader)
    assert tuple(header) == PREDICTION_COLUMNS
    ref["shapes"][pts[-1]] = tuple(0.0 for _ in ref["freqs"])
    rows = case_rows(ref, pts, 11.0, None, "hand", 0.9, (60.0, 0.3, 0.62))
    assert len(table) == len(rows)
    for i, (cells, (row, flags)) in enumerate(zip(table, rows)):
        for name, cell in zip(header, cells):
            if name == "flags":
                assert set(w for w in cell.split(";") if w) == flags, i
            elif math.isnan(row[name]):
                assert cell == "" or math.isnan(float(cell)), (i, name, cell)
            else:
                # the CSV holds 9 significant digits: half a unit of the 9th digit is <= 5e-9 relative
                assert math.isclose(float(cell), row[name], rel_tol=1e-8, abs_tol=1e-13), (i, name, cell, row[name])
    assert "outside_face" in table[-1][-1]
