"""Benchmark and repeated-coverage study of the bootstrap (docs/uncertainty.rst quotes its output).

Three parts (``--part timing coverage hidden``, all by default):

``timing``
    The IS-10 sample campaign (26 points x 3 hits, 75 accepted, 1 accelerometer):
    ``bootstrap_modes`` with N = 40 replicas (local refit) and the string-bed
    bootstrap (N = 40, 12 COR + 27 static tests), timed against one
    ``identify()`` of the same FRF set in the same run (the baseline: a full
    refit costs one identify a replica), with the full refit's cost extrapolated
    from ``--full`` replicas.  Default settings, no thread pinning.

``coverage``
    ``--trials`` (default 200) synthetic campaigns of a known 2-mode truth
    (3 points x ``--hits`` hits, seeded noise, 12 COR tests): the share of
    campaigns whose 95 % percentile interval holds the true frequency, for the
    nominal of ``modalid fit --bootstrap`` (pLSCF selection, then the local
    refit), and the true e at three face points (modes and string bed jointly;
    the string bed refitted by identify_stringbed, law and e_BG).

``hidden``
    The done-when check: racket campaigns synthesised by sample_data/generate.py
    for rackets that are not in sample_data/ (TSL's properties; frequencies,
    damping, string bed and noise seed of their own; in a temporary folder, not
    committed), each run through ``run_campaign(..., bootstrap=N)``; for every
    racket the share of face-grid points (10 mm) whose 95 % interval of e holds
    the true e (the approximate method with the true in-band modes and the true
    string bed) and the median width.

Usage::

    .venv/bin/python benchmarks/bench_bootstrap.py [--part timing coverage hidden] [--trials 200]
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
SAMPLE = REPO / "sample_data"


def timing(n_full: int) -> None:
    from modalid.frf.estimate import frf_set_from_hits
    from modalid.io.lab import read_hammer_test
    from modalid.identify.bootstrap import bootstrap_modes
    from modalid.identify.pipeline import identify
    from modalid.settings import FitSettings
    from modalid.stringbed.bootstrap import bootstrap_stringbed
    from modalid.io.stringbed_tests import read_cor_tests, read_static_tests
    from modalid.stringbed.fit import identify_stringbed

    d = SAMPLE / "is10"
    rec, pts = read_hammer_test(d / "hammer_test.uff", d / "points.csv", progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = frf_set_from_hits(rec.hits, pts, progress=False).frf_set
    t = time.perf_counter()
    ident = identify(s, FitSettings(band_hz=(150.0, 700.0), max_order=40), progress=False)
    t_ident = time.perf_counter() - t
    t = time.perf_counter()
    b = bootstrap_modes(ident, 40, progress=False)
    t_boot = time.perf_counter() - t
    cor, st = read_cor_tests(d / "cor_tests.csv"), read_static_tests(d / "static_tests.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = identify_stringbed(cor, st)
    t = time.perf_counter()
    bootstrap_stringbed(fit.stringbed, cor, st, n_replicas=40, settings=fit.settings, progress=False)
    t_sb = time.perf_counter() - t
    t = time.perf_counter()
    bootstrap_modes(ident, n_full, refit="full", progress=False)      # reruns identify with ident's settings
    t_full = (time.perf_counter() - t) / n_full
    print(f"IS-10 sample campaign: {s.spectra.n_used} accepted hits at {len(s.input_point_id)} points, "
          f"{ident.n_modes} modes")
    print(f"  one identify() (pLSCF, max order 40, selection, LSFD): {t_ident:.2f} s  (baseline)")
    print(f"  bootstrap_modes N=40, local refit:                     {t_boot:.2f} s  "
          f"({t_boot / t_ident:.2f} x one identify; {int(b.replicas.missed.sum())} missed modes)")
    print(f"  bootstrap_stringbed N=40 (identify_stringbed per replica): {t_sb:.2f} s")
    print(f"  full refit: {t_full:.2f} s a replica -> N=40 about {40 * t_full:.0f} s "
          f"({40 * t_full / t_boot:.0f} x the local refit)")


def coverage(trials: int, hits: int, replicas: int) -> None:
    sys.path.insert(0, str(REPO))          # a script: the repository is the import root of tests/ and sample_data/
    from tests.support.bootstrap_truth import BAND, FREQ_HZ, SB_TRUTH, TRUTH, XY, campaign, racket

    from impact.chain import predict
    from impact.conditions import Conditions
    from impact.analysis.uncertainty import predict_replicas
    from modalid.identify.bootstrap import bootstrap_modes
    from modalid.identify.pipeline import identify
    from modalid.settings import FitSettings
    from modalid.data.replicas import percentile_interval
    from modalid.stringbed.bootstrap import bootstrap_stringbed
    from modalid.stringbed.core import synthesize_cor_tests
    from modalid.data.stringbed_tests import CorTests
    from modalid.stringbed.fit import identify_stringbed

    cond = Conditions(racket_speed_m_per_s=0.0, ball_speed_m_per_s=25.0)
    e_true = predict(racket(TRUTH, SB_TRUTH), XY, cond)["rebound_power"]
    speeds = np.linspace(20.0, 30.0, 12)
    f_hit, e_hit, f_w, e_w, skipped = [], [], [], [], 0
    t0 = time.perf_counter()
    for k in range(trials):
        s = campaign(9000 + k, hits=hits)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ident = identify(s, FitSettings(band_hz=BAND, max_order=20), progress=False)
        if ident.n_modes != 2:
            skipped += 1
            continue
        mb = bootstrap_modes(ident, replicas, seed=k, progress=False)
        lo, hi = percentile_interval(mb.replicas.natural_frequency_hz)
        f_hit.append((lo <= FREQ_HZ) & (FREQ_HZ <= hi))
        f_w.append(hi - lo)
        c = synthesize_cor_tests("exponential", SB_TRUTH.params, 0.83, speeds, e_bg_noise=0.01,
                                 contact_time_noise_s=4e-5, peak_force_noise=0.0, seed=k)
        cor = CorTests("cor", np.arange(12), c["inbound_speed_m_per_s"], c["rebound_speed_m_per_s"],
                       c["contact_time_s"], c["peak_force_n"])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sbf = identify_stringbed(cor, None, timedomain_law=False)   # the approximate method's law only
        sbb = bootstrap_stringbed(sbf.stringbed, cor, None, n_replicas=replicas, seed=k, settings=sbf.settings)
        model = racket(mb.modal, sbf.stringbed, modal_replicas=mb.replicas, stringbed_replicas=sbb.replicas)
        elo, ehi = predict_replicas(model, XY, cond).interval("rebound_power")
        e_hit.append((elo <= e_true) & (e_true <= ehi))
        e_w.append(ehi - elo)
    n = len(f_hit)
    f_cov, e_cov = np.mean(f_hit, axis=0), np.mean(e_hit, axis=0)
    se = np.sqrt(0.95 * 0.05 / n)
    print(f"coverage of 95 % intervals over {n} synthetic campaigns (3 points x {hits} hits, {replicas} replicas, "
          f"12 COR tests; {skipped} campaign(s) where pLSCF selected another number of modes left out), "
          f"{time.perf_counter() - t0:.0f} s:")
    print(f"  natural frequencies {FREQ_HZ[0]:g} / {FREQ_HZ[1]:g} Hz: {100 * f_cov[0]:.1f} % / {100 * f_cov[1]:.1f} % "
          f"(binomial standard error at 95 %: {100 * se:.1f} %); median widths "
          f"{np.median(np.array(f_w)[:, 0]):.4f} / {np.median(np.array(f_w)[:, 1]):.4f} Hz")
    print(f"  rebound power e at the 3 face points: " + " / ".join(f"{100 * c:.1f} %" for c in e_cov)
          + f"; median width {np.median(e_w):.4f}")


def _damping_for(rt, gen, alpha, beta, e_bg_25):
    """The truth law's damping that makes its clamped e_BG at 25 m/s ``e_bg_25`` (as generate.py's values were)."""
    from scipy import optimize

    def g(lam):
        c = rt.BallContact(alpha_n=alpha, beta_per_m=beta, damping_s_per_m=lam, damping_exponent=gen.DAMPING_EXPONENT,
                           ball_mass_kg=gen.BALL_MASS_KG)
        r = rt.clamped_tests(c, np.array([25.0]), dt_s=gen.CLAMPED_DT_S)
        return float(r.rebound_speed_m_per_s[0] / 25.0) - e_bg_25
    return float(optimize.brentq(g, 1e-4, 0.05, xtol=1e-10))


def _seed_way_string_bed_tests(gen, folder, alpha, beta, e_bg, seed):
    """Replace the campaign's COR and static tests by tests made the seed's way (the exponential law through
    K = pi^2 m_B / Tc^2 and a constant e_BG), so that the approximate method has a true string bed to cover:
    the sample campaigns' one law with hysteresis has none (docs/sample_data.rst)."""
    from modalid.stringbed.core import synthesize_cor_tests, synthesize_static_tests
    law = {"alpha_n": alpha, "beta_per_m": beta}
    rng = np.random.default_rng(seed + 1000)
    speeds = np.round(np.linspace(18.0, 32.0, 12) + rng.uniform(-0.4, 0.4, 12), 2)
    cor = synthesize_cor_tests("exponential", law, e_bg, speeds, gen.BALL_MASS_KG, e_bg_noise=0.01,
                               contact_time_noise_s=4e-5, speed_noise=0.003, peak_force_noise=0.03, seed=seed + 1)
    gen.write_csv(folder / "cor_tests.csv", list(cor),
                  [[gen._fmt(cor[c][i], 6) for c in cor] for i in range(len(speeds))])
    st1 = synthesize_static_tests("exponential", law, np.linspace(0.002, 0.044, 15), "ball_on_strings",
                                  force_noise_n=3.0, seed=seed + 2)
    st2 = synthesize_static_tests("exponential", gen.BALL_LAW, np.linspace(0.002, 0.032, 12), "ball",
                                  force_noise_n=3.0, seed=seed + 3)
    gen.write_csv(folder / "static_tests.csv", ["force_n", "deflection_m", "specimen"],
                  [[gen._fmt(st["force_n"][i], 6), gen._fmt(st["deflection_m"][i], 6), st["specimen"][i]]
                   for st in (st1, st2) for i in range(len(st["force_n"]))])


def hidden(seeds, replicas) -> None:
    sys.path.insert(0, str(REPO))
    import tomllib

    from sample_data import generate as gen
    from sample_data import racket_truth as rt

    from impact.chain import predict
    from impact.conditions import Conditions
    from impact.points import face_grid
    from impact.analysis.uncertainty import predict_replicas
    from modalid.data import ModalModel, StringBed
    from modalid.pipeline.campaign import run_campaign

    gen.PROPERTIES["hidden"] = gen.PROPERTIES["tsl"].replace('name = "TSL"', 'name = "HIDDEN"')
    props = tomllib.loads(gen.PROPERTIES["hidden"])
    conds = (("seed figures (swing N_s 56.9 N m, ball 10 m/s)", Conditions()),
             ("free racket at rest, ball 30 m/s", Conditions(ball_speed_m_per_s=30.0, racket_speed_m_per_s=0.0)))
    met = {(c, k): 0 for c, _ in conds for k in ("grid", "points")}
    print(f"hidden rackets (TSL's properties, their own modes, string bed and seed; {replicas} replicas):")
    for seed in seeds:
        rng = np.random.default_rng(seed)
        f1 = float(rng.uniform(170, 200))
        alpha, beta = float(rng.uniform(90, 105)), float(rng.uniform(56, 62))
        e25 = float(rng.uniform(0.80, 0.85))
        gen.RACKETS["hidden"] = dict(frequencies_hz=(f1, f1 + rng.uniform(230, 260), f1 + rng.uniform(320, 340),
                                                     f1 + rng.uniform(400, 430)),
                                     kinds=rt.MODE_KINDS, damping_ratio=tuple(rng.uniform(0.008, 0.014, 4)),
                                     shape=dict(gen.RACKETS["tsl"]["shape"]), alpha_n=alpha, beta_per_m=beta,
                                     e_bg_25=e25, damping_s_per_m=_damping_for(rt, gen, alpha, beta, e25),
                                     band_hz=(140.0, 700.0), seed=int(seed))
        r = gen.RACKETS["hidden"]
        with tempfile.TemporaryDirectory() as tmp:
            gen.generate_racket("hidden", Path(tmp), quiet=True)
            _seed_way_string_bed_tests(gen, Path(tmp) / "hidden", alpha, beta, e25, seed)
            t = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = run_campaign(Path(tmp) / "hidden", progress=False, bootstrap=replicas)
            t_camp = time.perf_counter() - t
        truth = rt.solve_truth(gen.spec_of("hidden", props))
        model = res.model
        grid = face_grid(model.properties, 0.01)
        inband = (truth.frequency_hz > r["band_hz"][0]) & (truth.frequency_hz < r["band_hz"][1])
        tm = ModalModel(truth.frequency_hz[inband], truth.damping_ratio[inband], [f"g{i}" for i in range(len(grid))],
                        grid, ["face"] * len(grid), truth.mode_shapes(grid[:, 0], grid[:, 1])[:, inband])
        mp = model.modal               # the truth at the measured points, interpolated as the model is
        tp = dataclasses.replace(mp, natural_frequency_hz=truth.frequency_hz[inband], extras={},
                                 damping_ratio=truth.damping_ratio[inband],
                                 mode_shape=truth.mode_shapes(mp.point_xy_m[:, 0], mp.point_xy_m[:, 1])[:, inband])
        true_sb = StringBed(law="exponential", params={"alpha_n": alpha, "beta_per_m": beta},
                            e_bg_model="constant", e_bg_intercept=e25, e_bg_slope_s_per_m=0.0,
                            speed_min_m_per_s=model.stringbed.speed_min_m_per_s,
                            speed_max_m_per_s=model.stringbed.speed_max_m_per_s,
                            ball_law="exponential", ball_params=gen.BALL_LAW)
        truth_model = model.replace(modal=tm, stringbed=true_sb, modal_replicas=None, stringbed_replicas=None)
        truth_points = truth_model.replace(modal=tp)
        parts = []
        for name, cond in conds:
            lo, hi = predict_replicas(model, grid, cond).interval("rebound_power")
            width = float(np.median(hi - lo))
            shares = []
            for key, tmod in (("grid", truth_model), ("points", truth_points)):
                e_true = predict(tmod, grid, cond)["rebound_power"]
                inside = float(((lo <= e_true) & (e_true <= hi)).mean())
                met[(name, key)] += inside >= 0.8 and width < 0.05
                shares.append(f"{100 * inside:.0f} %")
            parts.append(f"{shares[0]} / {shares[1]} inside, median width {width:.4f}")
        print(f"  seed {seed}: modes {', '.join(f'{f:.0f}' for f in model.modal.natural_frequency_hz)} Hz, campaign "
              f"{t_camp:.0f} s; e: " + "; ".join(parts))
    print("  (x / y % inside: the true e with the truth's shapes at every grid point / with the truth's shapes at "
          "the measured points, interpolated over the face as the model's are)")
    for name, _ in conds:
        print(f"  {name}: {met[(name, 'grid')]} / {met[(name, 'points')]} of {len(seeds)} rackets with e inside its "
              f"95 % interval at >= 80 % of the face points and a median width below 0.05 (true e: the approximate "
              f"method with the true in-band modes and the true string bed)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", nargs="*", default=["timing", "coverage", "hidden"],
                    choices=["timing", "coverage", "hidden"])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--hits", type=int, default=10)
    ap.add_argument("--replicas", type=int, default=100)
    ap.add_argument("--full", type=int, default=3, help="replicas of the full refit to time")
    ap.add_argument("--hidden-seeds", type=int, nargs="*", default=[77, 78, 79, 80, 81, 82, 83, 84])
    ap.add_argument("--hidden-replicas", type=int, default=200)
    args = ap.parse_args(argv)
    if "timing" in args.part:
        timing(args.full)
    if "hidden" in args.part:
        hidden(args.hidden_seeds, args.hidden_replicas)
    if "coverage" in args.part:
        coverage(args.trials, args.hits, args.replicas)
    return 0


if __name__ == "__main__":
    sys.exit(main())
