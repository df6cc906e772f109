"""FRF estimation from checked hits: H1, H2, Hv with coherence; kind conversions.

Convention e^{+i w t}: X(w) = H(w) F(w) with X = sum x[n] e^{-i w n dt} (numpy's
``rfft``); an SDOF receptance 1/(k - m w^2 + i c w) has a negative imaginary
part at resonance.

Averaging over the accepted hits h of one input point, per output o::

    G_ff = sum_h |F_h|^2,  G_xx = sum_h |X_h|^2,  G_xf = sum_h X_h conj(F_h)

    H1 = G_xf / G_ff                 (unbiased by output noise)
    H2 = G_xx / conj(G_xf)           (unbiased by input noise)
    Hv = (G_xx - G_ff + sqrt((G_xx - G_ff)^2 + 4 |G_xf|^2)) / (2 conj(G_xf))
                                     (total least squares, equal noise weighting)
    coherence = |G_xf|^2 / (G_ff G_xx)

References: J. S. Bendat, A. G. Piersol, *Random Data*, 4th ed., Wiley 2010,
ch. 9; D. J. Ewins, *Modal Testing*, 2nd ed., 2000, sec. 3.8 (impact testing
and windows).
"""
from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from modalid.errors import InputError, ValidationError
from modalid.data import FrfSet, HitLog, HitSpectra
from modalid.synth import convert_frf
from modalid.frf.hits import CheckSettings, check_hits, find_pulse
from modalid.io.records import FRF_KIND_OF_RESPONSE, Hit
from modalid.frf.windows import exponential_window, force_window, validate_window_settings

from modalid.settings.names import ESTIMATORS  # noqa: E402


# --------------------------------------------------------------------------- pure estimators


def estimate(g_ff, g_xx, g_xf, estimator: str = "H1"):
    """FRF and coherence from averaged auto/cross spectra.

    Parameters
    ----------
    g_ff : ndarray (n_freq, ...)     sum |F|^2
    g_xx : ndarray (n_freq, ...)     sum |X|^2
    g_xf : ndarray complex           sum X conj(F)
    estimator : "H1" | "H2" | "Hv"

    Returns
    -------
    H (complex), coherence (in [0, 1])
    """
    g_ff, g_xx, g_xf = np.asarray(g_ff, float), np.asarray(g_xx, float), np.asarray(g_xf, complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        if estimator == "H1":
            h = g_xf / g_ff
        elif estimator == "H2":
            h = g_xx / np.conj(g_xf)
        elif estimator == "Hv":
            d = g_xx - g_ff
            h = (d + np.sqrt(d ** 2 + 4 * np.abs(g_xf) ** 2)) / (2 * np.conj(g_xf))
        else:
            raise ValidationError(f"must be one of {ESTIMATORS}, got {estimator!r}", place="argument 'estimator'")
        coh = np.abs(g_xf) ** 2 / (g_ff * g_xx)
    return h, np.clip(np.nan_to_num(coh, nan=0.0), 0.0, 1.0)


def convert_frf_set(s: FrfSet, to_kind: str) -> FrfSet:
    """The same FRF set in another kind (per-hit response spectra converted with it)."""
    sp = s.spectra
    if sp is not None:
        resp = convert_frf(sp.response, s.frequency_hz, s.frf_kind, to_kind)
        sp = dataclasses.replace(sp, response=resp)
    return dataclasses.replace(s, frf=convert_frf(s.frf, s.frequency_hz, s.frf_kind, to_kind), frf_kind=to_kind,
                               spectra=sp)


# --------------------------------------------------------------------------- from hits


@dataclass(frozen=True)
class FrfResult:
    """What :func:`frf_set_from_hits` did: the FRF set plus the inputs it dropped."""

    frf_set: FrfSet
    dropped_inputs: tuple = ()    # input points with no accepted hit (no FRF)
    force_window_s: float = 0.0


def _auto_force_window(hits, pulse_level):
    widths = [(p.end - p.onset) / h.sample_rate_hz for h in hits for p in [find_pulse(h.force_n, pulse_level)]]
    return 5.0 * float(np.median(widths)), float(np.max(widths))


def frf_set_from_hits(hits: Sequence[Hit], points, *, estimator: str = "H1", force_window_s: float | None = None,
                      exp_window_s: float | None = None, settings: CheckSettings = CheckSettings(),
                      log: HitLog | None = None, progress: bool = True, keep_spectra: bool = True) -> FrfResult:
    """Checked hits -> averaged FRFs with coherence, as an FRF set.

    Parameters
    ----------
    hits : sequence of Hit          all with the same sample rate and length
    points : PointTable             coordinates of every input and output point
    estimator : "H1" | "H2" | "Hv"
    force_window_s : float, optional  force window length after the pulse onset [s]
                                    (default 5 x the median pulse duration)
    exp_window_s : float, optional  exponential window time constant tau [s] (none by default)
    settings : CheckSettings        thresholds of the hit checks
    log : HitLog, optional          a log from :func:`modalid.frf.hits.check_hits` (computed if absent)
    keep_spectra : bool             keep the windowed DFTs of every accepted hit in the set
                                    (``FrfSet.spectra``, for ``modalid fit --bootstrap``)

    Returns
    -------
    FrfResult  (its ``frf_set`` carries the complete hit log; FRF kind from the response kind)

    Raises
    ------
    InputError  no hits, mixed sampling / record lengths / response kinds, no accepted hit
                at all, an incomplete FRF matrix, a point without coordinates.
    """
    if estimator not in ESTIMATORS:
        raise InputError(f"must be one of {', '.join(ESTIMATORS)}, got {estimator!r}", place="frf.estimator")
    hits = list(hits)
    axes = _check_one_axis(hits)
    h0 = hits[0]
    auto_w, max_pulse = _auto_force_window(hits, settings.pulse_level)
    validate_window_settings(force_window_s, exp_window_s, h0.duration_s, max_pulse)
    fw_s = float(force_window_s) if force_window_s is not None else min(auto_w, h0.duration_s)
    tau = float(exp_window_s or 0.0)
    if log is None:
        log = check_hits(hits, settings, tau, progress=progress)
    sums = _averaged_spectra(hits, log, settings, fw_s, tau, keep_spectra)
    if not sums.count.any():
        raise _none_accepted(log)
    keep_in = [j for j in range(len(sums.inputs)) if sums.count[:, j].any()]
    dropped = tuple(p for j, p in enumerate(sums.inputs) if j not in keep_in)
    if dropped:
        warnings.warn(f"no accepted hit at point(s) {', '.join(dropped)}: no FRF for them", stacklevel=2)
    count = sums.count[:, keep_in]
    g_ff, g_xx, g_xf = sums.g_ff[:, :, keep_in], sums.g_xx[:, :, keep_in], sums.g_xf[:, :, keep_in]
    inputs, outputs, freq = [sums.inputs[j] for j in keep_in], sums.outputs, sums.frequency_hz
    missing = np.argwhere(count == 0)
    if missing.size:
        o, i = missing[0]
        raise InputError(f"incomplete FRF matrix: no accepted hit at point {inputs[i]} measured at point {outputs[o]}")
    H, coh = estimate(g_ff, g_xx, g_xf, estimator)
    if not np.all(np.isfinite(H)):
        bad = np.argwhere(~np.isfinite(H))[0]
        raise InputError(f"FRF is undefined at {freq[bad[0]]:.4g} Hz (zero force or response spectrum) for "
                         f"output {outputs[bad[1]]} / input {inputs[bad[2]]}")
    table = points.require(list(dict.fromkeys(outputs + inputs)))
    spectra = _hit_spectra(sums.kept, keep_in, freq.size, len(outputs)) if keep_spectra else None
    s = FrfSet(frequency_hz=freq, frf=H, coherence=coh, output_point_id=outputs, input_point_id=inputs,
               point_id=table.point_id, point_xy_m=table.point_xy_m, point_region=table.point_region,
               frf_kind=FRF_KIND_OF_RESPONSE[h0.response_kind], estimator=estimator,
               exponential_window_tau_s=tau, hits=log, n_averaged=count, spectra=spectra,
               measured_direction=axes[0] if axes else "none")
    return FrfResult(s, dropped, fw_s)


def _check_one_axis(hits) -> list[str]:
    """Refuse hits that cannot share one FRF set (sampling, length, response kind, direction); their axes."""
    if not hits:
        raise InputError("no hits")
    h0 = hits[0]
    for h in hits[1:]:
        if h.n_samples != h0.n_samples or abs(h.sample_rate_hz - h0.sample_rate_hz) > 1e-9 * h0.sample_rate_hz:
            raise InputError(f"hit {h.hit} at point {h.input_point_id} has {h.n_samples} samples at "
                             f"{h.sample_rate_hz:g} Hz, the first hit {h0.n_samples} at {h0.sample_rate_hz:g} Hz; "
                             "one FRF set needs one frequency axis", place=h.source or None)
        if h.response_kind != h0.response_kind:
            raise InputError(f"hit {h.hit} at point {h.input_point_id} measures {h.response_kind}, the first hit "
                             f"{h0.response_kind}", place=h.source or None)
    axes = sorted({h.measured_direction for h in hits} - {"none"})
    if len(axes) > 1:
        h = next(h for h in hits if h.measured_direction != hits[0].measured_direction)
        raise InputError(f"hit {h.hit} at point {h.input_point_id} is measured along {h.measured_direction}, other "
                         f"hits along {', '.join(a for a in axes if a != h.measured_direction)}: mixed directions "
                         "cannot be one FRF set", place=h.source or None)
    return axes


@dataclass
class _Sums:
    """Auto and cross spectra summed over the accepted hits, (n_freq, n_outputs, n_inputs)."""

    frequency_hz: np.ndarray
    inputs: list
    outputs: list
    g_ff: np.ndarray
    g_xx: np.ndarray
    g_xf: np.ndarray
    count: np.ndarray
    kept: list          # (hit row, input, outputs, F, X) of every accepted hit (with keep_spectra)


def _averaged_spectra(hits, log, settings, fw_s, tau, keep_spectra) -> _Sums:
    """Window every accepted hit (force window, exponential window from its pulse onset) and sum its spectra."""
    h0 = hits[0]
    fs, n = h0.sample_rate_hz, h0.n_samples
    freq = np.fft.rfftfreq(n, 1.0 / fs)[1:]
    inputs = list(dict.fromkeys(h.input_point_id for h in hits))
    outputs = list(dict.fromkeys(o for h in hits for o in h.output_point_id))
    nf, no, ni = freq.size, len(outputs), len(inputs)
    sums = _Sums(freq, inputs, outputs, np.zeros((nf, no, ni)), np.zeros((nf, no, ni)),
                 np.zeros((nf, no, ni), complex), np.zeros((no, ni), int), [])
    oi = {p: k for k, p in enumerate(outputs)}
    ii = {p: k for k, p in enumerate(inputs)}
    for row, (h, ok) in enumerate(zip(hits, log.accepted)):
        if not ok:
            continue
        p = find_pulse(h.force_n, settings.pulse_level)
        ew = exponential_window(n, fs, p.onset, tau)
        fwin = force_window(n, fs, p.onset, fw_s)
        F = np.fft.rfft(h.force_n * fwin * ew)[1:]
        X = np.fft.rfft(h.response * ew[:, None], axis=0)[1:]
        j = ii[h.input_point_id]
        for k, o in enumerate(h.output_point_id):
            sums.g_ff[:, oi[o], j] += np.abs(F) ** 2
            sums.g_xx[:, oi[o], j] += np.abs(X[:, k]) ** 2
            sums.g_xf[:, oi[o], j] += X[:, k] * np.conj(F)
            sums.count[oi[o], j] += 1
        if keep_spectra:
            sums.kept.append((row, j, [oi[o] for o in h.output_point_id], F, X))
    return sums


def _none_accepted(log) -> InputError:
    """The refusal when every hit was rejected: how many for each reason, and the first."""
    kinds: dict[str, int] = {}
    for r in log.reason:
        kinds[r.split(":")[0]] = kinds.get(r.split(":")[0], 0) + 1
    i = 0 if not len(log.reason) else next((k for k, a in enumerate(log.accepted) if not a), 0)
    return InputError(f"no hit was accepted: {len(log.reason)} hit(s) rejected, "
                      f"{', '.join(f'{n} {k}' for k, n in sorted(kinds.items(), key=lambda kv: -kv[1]))}; the "
                      f"first: point {log.input_point_id[i]} hit {int(log.hit[i])}: {log.reason[i]}")


def _hit_spectra(kept, keep_in, nf, no) -> HitSpectra:
    """The per-hit DFTs of the accepted hits, inputs renumbered to the kept inputs."""
    new_index = {j: k for k, j in enumerate(keep_in)}
    kept = [k for k in kept if k[1] in new_index]
    n = len(kept)
    force = np.zeros((nf, n), complex)
    resp = np.zeros((nf, n, no), complex)
    measured = np.zeros((n, no), bool)
    for u, (row, j, outs, F, X) in enumerate(kept):
        force[:, u] = F
        resp[:, u, outs] = X
        measured[u, outs] = True
    return HitSpectra(hit_row=np.array([k[0] for k in kept], int),
                      input_index=np.array([new_index[k[1]] for k in kept], int),
                      measured=measured, force=force, response=resp)
