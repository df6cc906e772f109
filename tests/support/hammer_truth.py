"""A racket-like modal truth for the hammer-test tests (known modes + free-free rigid body)."""
from __future__ import annotations

import numpy as np

from modalid.data import ModalModel
from modalid.io.points import PointTable
from modalid.simulate import RigidBody

POINTS = ("1", "2", "3", "4", "5", "6")
XY = np.array([[0.25, 0.0], [0.40, 0.0], [0.50, 0.04], [0.55, -0.05], [0.62, 0.02], [0.66, 0.0]])
REGION = ("frame", "frame", "face", "face", "face", "face")
# mass-normalised shapes [1/sqrt(kg)]: a first bending mode (node near 0.45 m), a torsion-like mode,
# a second bending mode
PHI = np.array([[0.9, 0.0, -1.1],
                [-0.2, 0.0, 0.8],
                [-0.9, 1.3, 0.9],
                [-1.2, -1.6, 0.2],
                [-1.8, 0.6, -0.9],
                [-2.2, 0.0, -1.5]])
FREQ_HZ = np.array([140.0, 420.0, 780.0])
ZETA = np.array([0.012, 0.015, 0.01])
TRUTH = ModalModel(FREQ_HZ, ZETA, POINTS, XY, REGION, PHI)
RIGID = RigidBody(mass_kg=0.34, cg_from_butt_m=0.33, inertia_cg_kg_m2=0.0155, inertia_long_axis_kg_m2=0.0016)
TABLE = PointTable(POINTS, XY, REGION)
# sampling that resolves a 1 ms half-sine blow (useful band up to about 1 kHz)
FS = 16384.0
N = 16384
PULSE_S = 1e-3
