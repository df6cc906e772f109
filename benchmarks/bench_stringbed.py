"""Benchmark of the string-bed fit (``modalid stringbed``): the dynamic law and a large COR campaign.

Prints, timed in the same run:

* the dynamic law of IS-10's 12 COR tests (sample_data/is10), one family (exponential +
  hunt_crossley_force, the one the sample rackets choose) by
  :func:`modalid.stringbed.dynamic.fit_dynamic_law` (batched RK4 of every test and every
  perturbed parameter set at once, then its refit with the residual scales and the static
  points' test), against the baseline: the same residuals minimised by scipy's
  ``least_squares`` (forward differences) from the same start, each residual evaluation one
  ``solve_ivp`` (DOP853, rtol 1e-9, separation events) per test - the plain way to write the fit.
  Both laws are printed with their difference in standard errors, so that the ratio compares
  equal work done to the same answer;
* the whole fit with every family ("auto", 10 families), in seconds;
* the whole process ``modalid stringbed`` on IS-10 beside the start-up of an interpreter
  importing what it must (numpy, scipy.optimize, h5py): its ratio to that floor;
* ``--campaign N`` (default 10^5): N generated COR tests read and fitted in a child process,
  its seconds and peak memory beside ``numpy.loadtxt`` of the same file.

Nothing asserts a time (RULES: benchmarks print ratios).  The machine's load is printed:
the ratios are of runs in turn on the same machine, seconds are not comparable across loads.

Run: ``.venv/bin/python benchmarks/bench_stringbed.py [--campaign 100000] [--repeat 3]``
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from modalid.physics.laws import DAMPINGS, LAWS  # noqa: E402
from modalid.stringbed.dynamic import SIGMA_START, fit_dynamic_law  # noqa: E402
from modalid.stringbed.dynamic_problem import Family, starts, step_sizes, Problem  # noqa: E402
from modalid.stringbed.fit import read_cor_tests, read_static_tests  # noqa: E402

M_B = 0.057
FAMILY = ("exponential", "hunt_crossley_force")


def clamped_ivp(elastic, ep, damping, dp, U, m):
    """(e, Tc) of one clamped impact by solve_ivp with terminal separation events."""
    from scipy.integrate import solve_ivp
    el, dm = LAWS[elastic], DAMPINGS[damping]

    def fu(x, v):
        xp = max(x, 0.0)
        fel = float(el.force(xp, **ep))
        return fel + float(dm.force(xp, v, fel, **dp))

    def rhs(t, y):
        return [y[1], -max(fu(y[0], y[1]), 0.0) / m]

    def ev_x(t, y):
        return y[0] if t > 0 else 1.0
    ev_x.terminal, ev_x.direction = True, -1

    def ev_f(t, y):
        return fu(y[0], y[1]) if t > 1e-7 else 1.0
    ev_f.terminal, ev_f.direction = True, -1
    s = solve_ivp(rhs, (0.0, 0.05), [0.0, U], method="DOP853", rtol=1e-9, atol=1e-12, events=(ev_x, ev_f))
    return -s.y[1, -1] / U, s.t[-1]


def baseline_fit(v, e, tc, theta0, sigma):
    """least_squares with forward differences, one solve_ivp per test per evaluation; (theta, evaluations).

    The residuals are the toolkit's, (e - e_i) / s_e and (Tc / Tc_i - 1) / s_T, at the residual scales the
    toolkit's fit ended with, so that both minimise the same sum."""
    from scipy import optimize
    fam = Family(*FAMILY)
    calls = [0]

    def res(theta):
        calls[0] += 1
        ep, dp = fam.split({k: float(x) for k, x in fam.values(theta).items()})
        out = np.array([clamped_ivp(fam.elastic, ep, fam.damping, dp, u, M_B) for u in v])
        return np.concatenate([(out[:, 0] - e) / sigma[0], (out[:, 1] / tc - 1.0) / sigma[1]])

    lo, hi = [-np.inf, -np.inf, -np.inf, 0.0], [np.inf, np.inf, np.inf, 3.0]
    sol = optimize.least_squares(res, theta0, bounds=(lo, hi), method="trf", xtol=1e-10, ftol=1e-10, gtol=1e-10,
                                 max_nfev=200)
    return sol.x, calls[0]


def toolkit_start(v, e, tc):
    """The toolkit's best start of the family (the baseline starts there too)."""
    fam = Family(*FAMILY)
    st = starts(fam, v, e, tc, M_B, np.zeros(0), np.zeros(0))
    prob = Problem(fam, v, e, tc, M_B, np.zeros(0), np.zeros(0), step_sizes(fam, st[0], v, tc, M_B, 60),
                   SIGMA_START, 60)
    S = np.array([fam.clip(s) for s in st])
    r = prob.residuals(S)
    return S[int(np.argmin(np.sum(r * r, axis=1)))]


def timed(f, repeat):
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def whole_process(cmd, repeat):
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def campaign(n, repeat):
    from modalid.physics.clamped import integrate_clamped
    ep, dp = {"alpha_n": 99.06, "beta_per_m": 57.43}, {"damping_s_per_m": 0.00789, "damping_force_exponent": 0.624}
    grid = np.linspace(14.0, 37.0, 400)
    r = integrate_clamped("exponential", ep, "hunt_crossley_force", dp, grid, M_B)
    rng = np.random.default_rng(1)
    v = rng.uniform(15.0, 36.0, n)
    e = np.interp(v, grid, r["cor"]) + 0.005 * rng.standard_normal(n)
    tc = np.interp(v, grid, r["contact_time_s"]) * (1 + 0.005 * rng.standard_normal(n))
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "cor.csv"
        with open(path, "w") as f:
            f.write("inbound_speed_m_per_s,rebound_speed_m_per_s,contact_time_s\n")
            np.savetxt(f, np.column_stack([v, e * v, tc]), fmt=["%.5f", "%.5f", "%.8f"], delimiter=",")
        probe = ("import resource, sys, time; t = time.perf_counter(); {body}; "
                 "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
        fit = probe.format(body="import warnings; warnings.simplefilter('ignore'); "
                                "from modalid.stringbed.fit import identify_stringbed, read_cor_tests; "
                                f"identify_stringbed(read_cor_tests({str(path)!r}))")
        load = probe.format(body=f"import numpy; numpy.loadtxt({str(path)!r}, delimiter=',', skiprows=1)")
        rows = []
        for what, code in (("read + fit", fit), ("numpy.loadtxt", load)):
            runs = [subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                                   cwd=ROOT).stdout.split() for _ in range(repeat)]
            rows.append((what, float(np.median([float(a) for a, _ in runs])), max(int(b) for _, b in runs) / 1024))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", type=int, default=100_000, help="COR tests of the generated campaign (0: skip)")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each timing (the best or the median is printed)")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    cor = read_cor_tests(ROOT / "sample_data/is10/cor_tests.csv")
    st = read_static_tests(ROOT / "sample_data/is10/static_tests.csv")
    v, vr, tc = cor.inbound_speed_m_per_s, cor.rebound_speed_m_per_s, cor.contact_time_s
    e = vr / v
    t_one, one = timed(lambda: fit_dynamic_law(v, vr, tc, M_B, elastic=FAMILY[0], damping=FAMILY[1]), args.repeat)
    theta0 = toolkit_start(v, e, tc)
    t0 = time.perf_counter()
    theta_b, nfev = baseline_fit(v, e, tc, theta0, (one.sigma["e_bg"], one.sigma["contact_time_relative"]))
    t_base = time.perf_counter() - t0
    fam = Family(*FAMILY)
    base = {k: float(x) for k, x in fam.values(theta_b).items()}
    print(f"\nIS-10, 12 COR tests, {FAMILY[0]} + {FAMILY[1]}:")
    print(f"  modalid fit_dynamic_law   {t_one:8.3f} s  ({one.n_integrations} batched integrations)")
    print(f"  baseline solve_ivp fit    {t_base:8.3f} s  ({nfev} evaluations x 12 solve_ivp)")
    print(f"  ratio baseline / modalid  {t_base / t_one:8.1f} x")
    for k, val in one.law.params.items():
        print(f"    {k:24s} modalid {val:.6g}  baseline {base[k]:.6g}  ({(base[k] - val) / one.law.standard_errors[k]:+.3f} se)")
    t_auto, auto = timed(lambda: fit_dynamic_law(v, vr, tc, M_B, static_deflection_m=st.deflection_m[st.mask(
        "ball_on_strings")], static_force_n=st.force_n[st.mask("ball_on_strings")]), args.repeat)
    print(f"  every family ('auto', {len(auto.candidates)} families, with the static points): {t_auto:.3f} s, "
          f"chose {auto.law.describe()}")
    with tempfile.TemporaryDirectory() as d:
        cmd = [sys.executable, "-m", "modalid", "stringbed", str(ROOT / "sample_data/is10/cor_tests.csv"), "--static",
               str(ROOT / "sample_data/is10/static_tests.csv"), "-o", str(Path(d) / "sb.h5")]
        t_cli = whole_process(cmd, args.repeat)
        t_floor = whole_process([sys.executable, "-c", "import numpy, scipy.optimize, h5py"], args.repeat)
    print(f"\nwhole process 'modalid stringbed' on IS-10: {t_cli:.2f} s (median of {args.repeat}); "
          f"interpreter + numpy, scipy.optimize, h5py: {t_floor:.2f} s; ratio {t_cli / t_floor:.1f} x")
    if args.campaign:
        rows = campaign(args.campaign, max(1, args.repeat // 2))
        print(f"\na campaign of {args.campaign} COR tests (child processes, median):")
        for what, s, mb in rows:
            print(f"  {what:14s} {s:7.2f} s  peak {mb:7.0f} MB")
        print(f"  ratio read + fit / numpy.loadtxt: {rows[0][1] / rows[1][1]:.1f} x in time, "
              f"{rows[0][2] / rows[1][2]:.1f} x in memory")
    return 0


if __name__ == "__main__":
    sys.exit(main())
