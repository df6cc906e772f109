"""A small racket-like truth for the bootstrap tests: 2 modes, 3 face points, a roving hammer.

Small on purpose (3 FRFs, 101 band lines) so that hundreds of campaigns and
their bootstraps run in seconds.  Displacement responses, whose spectrum falls
as 1/f^2 above the modes, sampled at 8192 Hz: the 2 ms blow's spectrum beyond
the Nyquist frequency is 0.2 % of its level at the modes, so the DFT's
aliasing leaves no bias common to every hit (a bias the hits' scatter cannot
show; docs/uncertainty.rst; at 2048 Hz it distorts the FRFs by a smooth few
per cent and biases the shapes by half their noise).  Records of 0.25 s hold
the decays to 1e-4.
"""
from __future__ import annotations

import numpy as np

from modalid.data import Ball, ModalModel, RacketModel, StringBed
from modalid.frf.estimate import frf_set_from_hits
from modalid.data import HitLog
from modalid.synth import poles_from_modal
from modalid.io.points import PointTable
from modalid.simulate import simulate_campaign

from tests.support.model_examples import is10_properties

IDS = ("1", "2", "3")
XY = np.array([[0.50, 0.0], [0.56, 0.05], [0.62, 0.0]])
PHI = np.array([[-1.2, 1.1], [-1.6, -0.9], [-2.1, 0.8]])     # [1/sqrt(kg)]
FREQ_HZ = np.array([150.0, 420.0])
ZETA = np.array([0.04, 0.02])
TRUTH = ModalModel(FREQ_HZ, ZETA, IDS, XY, ("face",) * 3, PHI)
TABLE = PointTable(IDS, XY, ("face",) * 3)
SENSOR = "3"                                                  # the driving point: mass-normalised shapes
BAND = (100.0, 500.0)
POLES = poles_from_modal(FREQ_HZ, ZETA)
NOISE_M = 5e-6                                                # response noise [m] per sample (shapes to ~0.3 %)
SB_TRUTH = StringBed(law="exponential", params={"alpha_n": 98.0, "beta_per_m": 57.7}, e_bg_model="constant",
                     e_bg_intercept=0.83, e_bg_slope_s_per_m=0.0, speed_min_m_per_s=20.0, speed_max_m_per_s=30.0)


def campaign(seed, hits=3, noise=NOISE_M):
    """The FRF set (with per-hit spectra) of one simulated roving-hammer test; every hit accepted."""
    hs = simulate_campaign(TRUTH, None, IDS, [SENSOR], hits_per_point=hits, seed=seed, sample_rate_hz=8192.0,
                           n_samples=2048, pulse_width_s=2e-3, pulse_amplitude_n=100.0, response_noise=noise,
                           response_kind="displacement", pretrigger_s=0.005)
    log = HitLog([h.input_point_id for h in hs], [h.hit for h in hs], [True] * len(hs), [""] * len(hs))
    return frf_set_from_hits(hs, TABLE, log=log, progress=False).frf_set


def racket(modal, stringbed, **kw):
    """A racket model of IS-10's properties with the given modes and string bed."""
    return RacketModel(name="small", properties=is10_properties(), modal=modal, stringbed=stringbed, ball=Ball(),
                       **kw)
