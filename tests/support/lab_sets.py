"""FRF sets of lab set-ups that are no clean roving-hammer racket test, with known truth (seeded).

* :func:`beam_set` -- a free-free Euler-Bernoulli beam of any length (analytic modes), roving hammer, one
  or more fixed accelerometers;
* :func:`hanning_leakage` -- the bias of an H1 estimate with a Hanning window on random excitation: the
  FRF convolved with the window's power spectrum (a sharp peak is smeared; no rational function fits
  it, so pLSCF adds poles beside it with the peak's own shape);
* :func:`mass_loaded_shaker_set` -- one shaker input whose averages saw two loadings of the drive
  point: every FRF holds each mode twice, at ``f_k`` and at ``f_k / sqrt(1 + m phi_dk^2)`` (Rayleigh's
  quotient), with one shape: a fit splits the mode into two poles with collinear residues.

Free-free beam (Blevins, *Formulas for natural frequency and mode shape*, 1979, table 8-1):
``f_n = (beta_n L)^2 / (2 pi L^2) sqrt(E I / (rho A))``, shapes
``cosh(b x) + cos(b x) - s_n (sinh(b x) + sin(b x))``, ``s_n = (cosh bL - cos bL) / (sinh bL - sin bL)``,
normalised to ``int phi^2 dx = L``, mass-normalised by ``1 / sqrt(rho A L)``.
"""
from __future__ import annotations

import numpy as np

from modalid.data import FrfSet
from modalid.synth import synthesize_real

BETA_L = np.array([4.730041, 7.853205, 10.995608, 14.137165, 17.278760, 20.420352, 23.561945, 26.703538])


def beam_modes(x_m, length_m=1.5, ei_n_m2=700.0, mass_per_m_kg=3.14, n_modes=6):
    """Natural frequencies [Hz] and mass-normalised shapes [1/sqrt(kg)] (n_points, n_modes) of a free beam."""
    x = np.asarray(x_m, float)
    bl = BETA_L[:n_modes]
    fn = bl ** 2 / (2 * np.pi * length_m ** 2) * np.sqrt(ei_n_m2 / mass_per_m_kg)
    b = bl / length_m
    s = (np.cosh(bl) - np.cos(bl)) / (np.sinh(bl) - np.sin(bl))
    phi = (np.cosh(np.outer(x, b)) + np.cos(np.outer(x, b))
           - s * (np.sinh(np.outer(x, b)) + np.sin(np.outer(x, b))))
    return fn, phi / np.sqrt(mass_per_m_kg * length_m)


def _noisy(H, noise, seed):
    rng = np.random.default_rng(seed)
    rms = np.sqrt(np.mean(np.abs(H) ** 2, axis=0, keepdims=True))
    return H + noise * rms * (rng.standard_normal(H.shape) + 1j * rng.standard_normal(H.shape)) / np.sqrt(2)


def beam_set(length_m=1.5, n_points=16, accelerometers=(0.1,), zeta=0.005, n_modes=6, noise=0.01, seed=3,
             df=0.25, fmax=None, ei_n_m2=700.0, mass_per_m_kg=3.14):
    """A roving-hammer test of a free beam: points along x (y = 0), accelerometer(s) at given x (also hit).

    Returns
    -------
    (FrfSet accelerance, truth dict: frequency_hz, damping_ratio, shape (n_points, n_modes), x_m)
    """
    x = np.r_[np.linspace(0.02 * length_m, 0.98 * length_m, n_points), np.asarray(accelerometers, float)]
    fn, phi = beam_modes(x, length_m, ei_n_m2, mass_per_m_kg, n_modes)
    zeta = np.broadcast_to(np.asarray(zeta, float), fn.shape).copy()
    fmax = fmax or 1.2 * fn[-1]
    f = np.arange(1, int(fmax / df) + 1) * df
    ids = [f"B{i + 1}" for i in range(x.size)]
    outs = list(range(n_points, x.size))
    m = mass_per_m_kg * length_m
    rigid = (np.c_[np.full(x.size, 1 / np.sqrt(m)), (x - length_m / 2) / np.sqrt(m * length_m ** 2 / 12)])
    H = synthesize_real(f, fn, zeta, phi[outs], phi, "accelerance", lower_residual=rigid[outs] @ rigid.T)
    H = _noisy(H, noise, seed)
    s = FrfSet(f, H, np.ones(H.shape), [ids[o] for o in outs], ids, ids, np.c_[x, np.zeros(x.size)],
               ["frame"] * x.size, frf_kind="accelerance", estimator="H1")
    return s, dict(frequency_hz=fn, damping_ratio=zeta, shape=phi, x_m=x)


def hanning_leakage(frequency_hz, fn, zeta, phi_out, phi_in, oversample=16, lobes=6):
    """Accelerance of real modes as an H1 estimate with a Hanning window sees it (the bias, no noise).

    The estimate is the true FRF convolved with the normalised power spectrum of a Hanning window of the
    record length ``T = 1 / df``, ``|W(f)|^2``, evaluated on a grid ``oversample`` times finer over
    ``+- lobes`` lines (Bendat & Piersol, *Random Data*, 4th ed., 2010, 8.5 and 11.2: the bias of a
    spectral estimate is its convolution with the spectral window).
    """
    f = np.asarray(frequency_hz, float)
    df = float(f[1] - f[0])
    u = np.arange(-lobes * oversample, lobes * oversample + 1) / oversample          # offsets [lines]
    with np.errstate(invalid="ignore", divide="ignore"):
        # DTFT of the Hanning window, in lines: W(u) ~ sinc(u) / (1 - u^2)
        W = np.where(np.isclose(np.abs(u), 1.0), 0.5, np.sinc(u) / (1 - u ** 2))
    K = W ** 2
    K /= K.sum()
    fine = (f[:, None] + u[None, :] * df).ravel()
    Hf = synthesize_real(np.abs(fine) + 1e-9, fn, zeta, phi_out, phi_in, "accelerance")
    Hf = Hf.reshape(f.size, u.size, *Hf.shape[1:])
    return np.einsum("fu...,u->f...", Hf, K)


def mass_loaded_shaker_set(length_m=1.5, n_points=30, shaker_x=0.03, added_kg=0.06, zeta=0.004, n_modes=6,
                           noise=0.01, seed=4, df=0.125, ei_n_m2=700.0, mass_per_m_kg=3.14):
    """A shaker run whose averages were taken with two loadings of the drive point (the stinger re-clamped
    half-way, a moving mass ``added_kg`` more in the second half): every FRF is the mean of the unloaded
    beam's and the loaded beam's, whose modes are lowered by ``f_k / sqrt(1 + m phi_dk^2)`` (Rayleigh).
    One input (the shaker, also measured: a driving point), ``n_points`` responses.

    Returns
    -------
    (FrfSet accelerance, truth dict: frequency_hz (unloaded), damping_ratio, shape, loaded_hz (n_modes,))
    """
    x = np.r_[np.linspace(0.02 * length_m, 0.98 * length_m, n_points - 1), shaker_x]
    fn, phi = beam_modes(x, length_m, ei_n_m2, mass_per_m_kg, n_modes)
    zeta = np.full(fn.size, zeta)
    f = np.arange(1, int(1.2 * fn[-1] / df) + 1) * df
    ids = [f"S{i + 1}" for i in range(x.size)]
    loaded = fn / np.sqrt(1 + added_kg * phi[-1] ** 2)
    m = mass_per_m_kg * length_m
    rigid = (np.c_[np.full(x.size, 1 / np.sqrt(m)), (x - length_m / 2) / np.sqrt(m * length_m ** 2 / 12)])
    H = 0.5 * sum(synthesize_real(f, fk, zeta, phi, phi[-1:], "accelerance", lower_residual=rigid @ rigid[-1:].T)
                  for fk in (fn, loaded))
    H = _noisy(H, noise, seed)
    s = FrfSet(f, H, np.ones(H.shape), ids, [ids[-1]], ids, np.c_[x, np.zeros(x.size)], ["frame"] * x.size,
               frf_kind="accelerance", estimator="H1")
    return s, dict(frequency_hz=fn, damping_ratio=zeta, shape=phi, loaded_hz=loaded, x_m=x)
