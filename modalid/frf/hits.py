"""Hit checks: every hammer blow is accepted or rejected with a reason, never dropped silently.

Checks, in this order (the first failing one is the reason):

0. **corrupted record** (docs/ranges.rst, hit checks) --

   * *absurd amplitude*: a force sample beyond :data:`MAX_FORCE_N` (no impact
     hammer measures more) or a response beyond :data:`MAX_RESPONSE` of its kind
     (no accelerometer, vibrometer or displacement sensor measures more): a
     corrupted sample, a bit flip, or a unit mistake;
   * *dead channel*: a force or response channel that is constant over the
     whole record (a sensor off or a broken cable), or a response whose RMS over
     the first quarter of the record after the hit is under twice its pretrigger
     noise;
   * *corrupted sample*: an isolated spike, a sample more than
     :data:`SPIKE_FACTOR` times both of its neighbours and every other sample
     of its channel (a smooth force pulse or response never looks like that);

1. **trigger** — a force pulse must stand out of the noise (peak > ``min_snr`` x
   the noise std of the record's quiet part);
2. **pretrigger** — the pulse must start after the first ``min_pretrigger_samples``
   samples (otherwise its onset was cut off);
3. **clipping / overload** — a run of ``clip_run`` or more consecutive samples at a
   channel's extreme value (force or any response);
4. **double hit** — after the main pulse has fallen below ``pulse_level`` x peak,
   the force rises again above ``double_hit_level`` x peak;
5. **too weak** — peak force below ``min_force_n`` or below ``weak_fraction`` x the
   median peak of the hits at the same point;
6. **not decayed** — a response's RMS over the last ``tail_fraction`` of the
   record (after the exponential window, when one is used) is above
   ``decay_level`` x its peak and above 3 x its noise: leakage; the reason suggests
   an exponential window.

Across the hits of a test (:func:`check_hits`): a **duplicate record** -- a hit
whose force and responses equal those of an earlier hit (to 1e-6 of their peaks:
the same record exported twice, perhaps once in single precision) -- is rejected,
naming the earlier hit, instead of being averaged as an extra blow.  (A record
without any noise before the blow -- a synthetic one -- is exempt: noise-free blows
at one point are identical by construction.)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from modalid.data import HitLog
from modalid.io.records import Hit


#: the largest force an impact hammer measures [N]: the largest modal sledges have ranges of about 22 kN
MAX_FORCE_N = 1e5
#: the largest response of each kind a sensor measures (SI): 1e6 m/s^2 (about 100 000 g, beyond shock
#: accelerometers), 1e3 m/s (laser vibrometers: tens of m/s), 1 m (a racket is 0.7 m long)
MAX_RESPONSE = {"acceleration": 1e6, "velocity": 1e3, "displacement": 1.0}
RESPONSE_UNIT = {"acceleration": "m/s^2", "velocity": "m/s", "displacement": "m"}
#: an isolated sample this many times larger than its neighbours and the rest of its channel is corrupted
SPIKE_FACTOR = 10.0


@dataclass(frozen=True)
class CheckSettings:
    """Thresholds of the hit checks (all dimensionless unless suffixed)."""

    min_snr: float = 20.0
    min_pretrigger_samples: int = 3
    clip_run: int = 3
    pulse_level: float = 0.05
    double_hit_level: float = 0.10
    min_force_n: float = 0.0
    weak_fraction: float = 0.3
    tail_fraction: float = 0.05
    decay_level: float = 0.02


@dataclass(frozen=True)
class Pulse:
    """The main force pulse of a hit: sample indices and peak."""

    onset: int        # first sample above pulse_level x peak (scanning back from the peak)
    peak_index: int
    end: int          # first sample after the peak below pulse_level x peak
    peak_n: float
    noise_n: float    # robust std of the force outside the pulse [N]


def _robust_std(x) -> float:
    x = np.asarray(x, float)
    if x.size < 4:
        return 0.0
    return float(1.4826 * np.median(np.abs(x - np.median(x))))


def find_pulse(force, pulse_level: float = 0.05) -> Pulse:
    """Locate the main pulse of a force record (the largest |F|).

    The onset is found scanning back from the peak to the last sample below
    ``pulse_level`` x peak; the end scanning forward likewise.
    """
    f = np.asarray(force, float)
    k = int(np.argmax(np.abs(f)))
    peak = float(f[k])
    sign = 1.0 if peak >= 0 else -1.0
    g = sign * f
    thr = pulse_level * abs(peak)
    below_before = np.nonzero(g[:k] < thr)[0]
    onset = int(below_before[-1] + 1) if below_before.size else 0
    below_after = np.nonzero(g[k:] < thr)[0]
    end = int(k + below_after[0]) if below_after.size else f.size
    quiet = np.r_[f[:max(onset - 1, 0)], f[min(end + 4 * (end - onset + 1), f.size):]]
    return Pulse(onset, k, end, abs(peak), _robust_std(quiet) if quiet.size >= 8 else 0.0)


def _longest_run_at_extreme(x) -> tuple[int, float]:
    """Length of the longest run of consecutive samples equal to max or min of x, and that value."""
    best, val = 0, 0.0
    x = np.asarray(x, float)
    for extreme in (x.max(), x.min()):
        if extreme == 0:
            continue
        at = np.isclose(x, extreme, rtol=1e-9, atol=0.0)
        if not at.any():
            continue
        # run lengths of True
        d = np.diff(np.r_[0, at.astype(np.int8), 0])
        runs = np.nonzero(d == -1)[0] - np.nonzero(d == 1)[0]
        if runs.max() > best:
            best, val = int(runs.max()), float(extreme)
    return best, val


def _isolated_spike(x) -> tuple[int, float] | None:
    """(index, ratio) of a sample far above its neighbours and every other sample, else None."""
    a = np.abs(np.asarray(x, float))
    if a.size < 8:
        return None
    k = int(np.argmax(a))
    peak = a[k]
    if peak == 0:
        return None
    neighbours = max(a[k - 1] if k > 0 else 0.0, a[k + 1] if k + 1 < a.size else 0.0)
    rest = np.concatenate([a[:max(k - 1, 0)], a[k + 2:]])
    other = max(neighbours, float(rest.max()) if rest.size else 0.0)
    if peak > SPIKE_FACTOR * other:
        return k, (peak / other if other > 0 else float("inf"))
    return None


def corruption(hit: Hit) -> str:
    """The reason a hit's record is corrupted, dead or absurd (check 0 of the module docstring), or ""."""
    kind = hit.response_kind
    unit = RESPONSE_UNIT.get(kind, "")
    f = hit.force_n
    k = int(np.argmax(np.abs(f)))
    if abs(f[k]) > MAX_FORCE_N:
        return (f"absurd amplitude: force sample {k} is {f[k]:.3g} N, beyond any impact hammer (at most "
                f"{MAX_FORCE_N:.0e} N): a corrupted sample or a unit mistake")
    limit = MAX_RESPONSE.get(kind, np.inf)
    for j, out in enumerate(hit.output_point_id):
        x = hit.response[:, j]
        k = int(np.argmax(np.abs(x)))
        if abs(x[k]) > limit:
            return (f"absurd amplitude: response at point {out} reaches {x[k]:.3g} {unit} at sample {k}, beyond any "
                    f"sensor of {kind} (at most {limit:g} {unit}): a corrupted sample or a unit mistake")
    if np.ptp(f) <= 1e-12 * max(abs(float(f[0])), 1e-300) or np.ptp(f) == 0:
        return f"dead channel: the force is constant ({f[0]:.4g} N) over the whole record: hammer sensor off?"
    for j, out in enumerate(hit.output_point_id):
        x = hit.response[:, j]
        if np.ptp(x) == 0 or np.ptp(x) <= 1e-12 * abs(float(x[0])):
            return (f"dead channel: response at point {out} is constant ({x[0]:.4g} {unit}) over the whole record: "
                    f"sensor off or a broken cable?")
    spike = _isolated_spike(f)
    if spike:
        return (f"corrupted sample: force sample {spike[0]} is {f[spike[0]]:.4g} N, {spike[1]:.3g} times every "
                f"other sample of the record (an isolated spike: a bit flip or a transmission error)")
    for j, out in enumerate(hit.output_point_id):
        spike = _isolated_spike(hit.response[:, j])
        if spike:
            return (f"corrupted sample: response at point {out}, sample {spike[0]}, is "
                    f"{hit.response[spike[0], j]:.4g} {unit}, {spike[1]:.3g} times every other sample of the record "
                    f"(an isolated spike: a bit flip or a transmission error)")
    return ""


def _dead_response(hit: Hit, p: Pulse) -> str:
    """A response that never rises above its pretrigger noise, or ""."""
    unit = RESPONSE_UNIT.get(hit.response_kind, "")
    for j, out in enumerate(hit.output_point_id):
        x = hit.response[:, j]
        pre = x[:max(p.onset - 1, 0)]
        if pre.size < 16:
            return ""
        noise = float(np.std(pre))
        seg = x[p.onset:p.onset + max((x.size - p.onset) // 4, 16)] - np.mean(pre)
        after = float(np.sqrt(np.mean(seg ** 2))) if seg.size else 0.0
        if noise > 0 and after < 2 * noise:
            return (f"dead channel: response at point {out} stays at its pretrigger noise after the hit (RMS "
                    f"{after:.3g} {unit}, noise {noise:.3g} {unit}): sensor off or a broken cable?")
    return ""


def check_hit(hit: Hit, settings: CheckSettings = CheckSettings(), exp_window_tau_s: float = 0.0,
              reference_peak_n: float | None = None) -> str:
    """Check one hit; return "" when accepted, else the reason (one phrase).

    Parameters
    ----------
    hit : Hit
    settings : CheckSettings
    exp_window_tau_s : float      exponential window of the response [s] (0: none), used by
                                  the decay check
    reference_peak_n : float      median peak force of the hits at the same point [N]
                                  (for the relative weak-hit check)
    """
    s = settings
    f = hit.force_n
    fs = hit.sample_rate_hz
    bad = corruption(hit)
    if bad:
        return bad
    p = find_pulse(f, s.pulse_level)
    if p.peak_n == 0 or (p.noise_n > 0 and p.peak_n < s.min_snr * p.noise_n):
        return (f"no trigger: force peak {p.peak_n:.3g} N is under {s.min_snr:g} x the force noise "
                f"({p.noise_n:.3g} N)")
    if p.onset < s.min_pretrigger_samples:
        return (f"no pretrigger: the force pulse starts at sample {p.onset} (its onset is cut off; "
                f"increase the pretrigger)")
    dead = _dead_response(hit, p)
    if dead:
        return dead
    run, val = _longest_run_at_extreme(f)
    if run >= s.clip_run:
        return f"clipping: force sits at its extreme {val:.4g} N for {run} consecutive samples (overload)"
    for k, out in enumerate(hit.output_point_id):
        run, val = _longest_run_at_extreme(hit.response[:, k])
        if run >= s.clip_run:
            return (f"clipping: response at point {out} sits at its extreme {val:.4g} for {run} consecutive "
                    f"samples (sensor overload)")
    sign = 1.0 if f[p.peak_index] >= 0 else -1.0
    after = sign * f[p.end:]
    if after.size:
        j = int(np.argmax(after))
        second = float(after[j])
        if second > max(s.double_hit_level * p.peak_n, 6 * p.noise_n):
            # onset of the second pulse: scanning back from its peak to below pulse_level x its peak
            below = np.nonzero(after[:j] < s.pulse_level * second)[0]
            start = p.end + (int(below[-1]) + 1 if below.size else 0)
            t_ms = (start - p.onset) / fs * 1e3
            return (f"double hit: a second force pulse of {second:.3g} N ({100 * second / p.peak_n:.0f} % of the "
                    f"first) {t_ms:.2f} ms after the first")
    if p.peak_n < s.min_force_n:
        return f"too weak: peak force {p.peak_n:.3g} N is under {s.min_force_n:g} N"
    if reference_peak_n and p.peak_n < s.weak_fraction * reference_peak_n:
        return (f"too weak: peak force {p.peak_n:.3g} N is {100 * p.peak_n / reference_peak_n:.0f} % of the median "
                f"{reference_peak_n:.3g} N of the hits at this point")
    n_tail = max(int(round(s.tail_fraction * hit.n_samples)), 4)
    t = (np.arange(hit.n_samples) - p.onset) / fs
    w = np.exp(-t / exp_window_tau_s) if exp_window_tau_s > 0 else np.ones_like(t)
    for k, out in enumerate(hit.output_point_id):
        x = hit.response[:, k]
        pre = x[:max(p.onset - 1, 0)]
        noise = float(np.std(pre)) if pre.size >= 8 else 0.0
        xw = x * w
        peak = float(np.max(np.abs(xw)))
        tail = float(np.sqrt(np.mean(xw[-n_tail:] ** 2)))
        noise_tail = noise * float(np.sqrt(np.mean(w[-n_tail:] ** 2)))
        if peak > 0 and tail > s.decay_level * peak and tail > 3 * noise_tail:
            hint = "shorten tau of" if exp_window_tau_s > 0 else "use"
            return (f"not decayed: response at point {out} ends at {100 * tail / peak:.1f} % of its peak (RMS of the "
                    f"last {100 * s.tail_fraction:g} % of the record); {hint} an exponential window (--exp-window-s) "
                    f"or a longer record")
    return ""


def check_hits(hits: Sequence[Hit], settings: CheckSettings = CheckSettings(), exp_window_tau_s: float = 0.0,
               progress: bool = True) -> HitLog:
    """Check every hit; the log keeps all of them, the rejected ones with their reason.

    The relative weak-hit check uses the median peak force of the hits at the same
    point that pass the other checks.
    """
    from tqdm import tqdm
    hits = list(hits)
    peaks: dict[str, list] = {}
    bad = [corruption(h) for h in hits]
    for h, b in zip(hits, bad):      # a corrupted record must not set the reference of the weak-hit check
        if not b:
            peaks.setdefault(h.input_point_id, []).append(find_pulse(h.force_n, settings.pulse_level).peak_n)
    ref = {p: float(np.median(v)) for p, v in peaks.items()}
    dup = duplicates(hits)
    reasons = [b or dup.get(i, "") or check_hit(h, settings, exp_window_tau_s, ref.get(h.input_point_id))
               for i, (h, b) in enumerate(zip(tqdm(hits, desc="checking hits", unit="hit",
                                                   disable=None if progress and len(hits) > 50 else True,
                                                   leave=False), bad))]
    return HitLog(input_point_id=[h.input_point_id for h in hits], hit=[h.hit for h in hits],
                  accepted=[r == "" for r in reasons], reason=reasons)


def duplicates(hits: Sequence[Hit]) -> dict[int, str]:
    """{index: reason} of the hits whose record repeats an earlier hit's (to 1e-6 of the peaks)."""
    out: dict[int, str] = {}
    buckets: dict[tuple, list[int]] = {}
    for i, h in enumerate(hits):
        f = h.force_n
        k = int(np.argmax(np.abs(f)))
        quiet = f[:max(find_pulse(f).onset - 1, 0)]
        if quiet.size >= 8 and np.ptp(quiet) == 0:
            continue      # a noise-free (synthetic) record: identical blows are expected, not a copy
        key = (h.n_samples, k, float(f"{f[k]:.5g}"))
        for j in buckets.get(key, []):
            g = hits[j]
            if g.response.shape != h.response.shape:
                continue
            tol_f = 1e-6 * max(float(np.max(np.abs(g.force_n))), 1e-300)
            tol_x = 1e-6 * max(float(np.max(np.abs(g.response))), 1e-300)
            if np.allclose(h.force_n, g.force_n, rtol=0, atol=tol_f) and \
                    np.allclose(h.response, g.response, rtol=0, atol=tol_x):
                out[i] = (f"duplicate record: the same samples as point {g.input_point_id} hit {g.hit} "
                          f"({g.source or 'earlier in the file'}): recorded or exported twice; not averaged again")
                break
        else:
            buckets.setdefault(key, []).append(i)
    return out



def summary_lines(log: HitLog) -> list[str]:
    """Per point: hits and hits used; then every rejected hit with its reason."""
    lines = []
    points = list(dict.fromkeys(log.input_point_id))
    for p in points:
        sel = [i for i, q in enumerate(log.input_point_id) if q == p]
        used = int(sum(bool(log.accepted[i]) for i in sel))
        lines.append(f"point {p}: {len(sel)} hit(s), {used} used" + ("  <- no FRF" if used == 0 else ""))
    for i, ok in enumerate(log.accepted):
        if not ok:
            lines.append(f"  rejected: point {log.input_point_id[i]} hit {int(log.hit[i])}: {log.reason[i]}")
    n_ok = int(np.sum(log.accepted))
    lines.append(f"{n_ok} of {len(log.accepted)} hits used")
    return lines
