"""The measurement behind impact.whatif.rod: the fitted rod's twist tail against the FE truth's, and the law's.

``python -m tests.support.rod_tail`` prints, for the four variant rackets of whatif_truth.VARIANTS
identified at the sample campaigns' points to 1, 1.4 and 2 kHz, the tail of the twist modes above the
band at the head's centre -- sum over them of theta(x_c)^2 / omega^2 -- from the rod fitted to the
identified twist modes (:func:`impact.whatif.rod.fit_rod`) and from the asymptotic law
(:func:`impact.whatif.residual.family_tail`), each over the truth's own (1.0 is exact), and how well the
rod reproduced the identified frequencies and shapes.  Measured on 2026-12-24: the rod 0.88-1.25 (its
frequencies within 0.03-0.30 %, shapes within 0.08-0.52 %), the law 0.63-1.57.
"""
from __future__ import annotations

import sys

import numpy as np
from scipy import linalg

from sample_data import beam_fe
from sample_data import racket_truth as rt


def main():          # pragma: no cover - a measurement, printed
    from impact.shapes import shape_field
    from impact.whatif.residual import family_tail, twist_family, twist_rod
    from tests.support import whatif_truth as wt
    for band in (1000.0, 1400.0, 2000.0):
        for name, (folder, changes) in wt.VARIANTS.items():
            spec = wt.spec(folder, **changes)
            m = (model := wt.wide_model(folder, wt.solve(spec), "sample", band_hz=band)).modal
            tw = twist_family(shape_field(m), m.point_xy_m)
            fit = twist_rod(m, model.properties, tw)
            xc = model.properties.head_center_from_butt_m
            edges, _, j, _, gj, _ = rt._tuned_distributions(spec)
            lam, vec = linalg.eigh(*rt._torsion_matrices(edges, j, gj))
            lam, vec = lam[1:], vec[:, 1:]
            up = np.sqrt(lam) > 2 * np.pi * band
            theta = beam_fe.linear_interp(edges, vec, np.array([xc]))[0]
            true = float((theta[up] ** 2 / lam[up]).sum())
            law = float(family_tail(np.sqrt(lam[~up]), np.ones((~up).sum(), bool)) @ theta[~up] ** 2)
            at = np.array([[xc, 1.0]])
            print(f"{band:6.0f} Hz  {name:18s} twist modes {int(tw.sum())}  rod: frequencies within "
                  f"{fit.frequency_misfit:6.2%}, shapes {fit.shape_misfit:6.2%}, tail / truth "
                  f"{fit.tail(at, at)[0, 0] / true:5.2f}{'' if fit.ok else ' (not used)'}   law / truth {law / true:5.2f}")


if __name__ == "__main__":
    sys.exit(main())
