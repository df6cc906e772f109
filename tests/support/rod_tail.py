"""The measurements behind impact.twist: the fitted rod's twist tail against the FE truth's, and the law's.

``python -m tests.support.rod_tail`` prints, for the four variant rackets of whatif_truth.VARIANTS
identified at the sample campaigns' points to 1, 1.4 and 2 kHz, the tail of the twist modes above the
band at the head's centre -- sum over them of theta(x_c)^2 / omega^2 -- from the rod fitted to the
identified twist modes (:func:`impact.twist.fit_rod`) and from the asymptotic law
(:func:`impact.whatif.residual.family_tail`), each over the truth's own (1.0 is exact), and how well the
rod reproduced the identified frequencies and shapes.  Measured on 2026-12-24: the rod 0.88-1.25 (its
frequencies within 0.02-0.30 %, shapes within 0.08-0.52 %), the law 0.63-1.57.

``... noise``: the same with seeded noise on the shapes (1, 3 and 10 % of each mode's largest value, and a
tenth of that on the frequencies; three draws each, seed 0): the tail over the truth's, "!" where the fit
is refused (the law then).  Measured: 0.87-1.33 at 1-3 %; at 10 % refused in 26 of the 36 draws, the
accepted ones 0.80-1.18.

``... igx``: the same with I_GX given 10, 5 and 2 % off: the tail goes about as I_GX^-1.4 (the polar
inertia and the mass-normalised shapes both set the scale of j), which is why ROD_FACTOR is 1.5, not 1.3.

``... missed``: each twist mode dropped from the model in turn (an identification that missed it): whether
the fit passes, and where it does, the what-if's error for 15 g at 3 and 9 o'clock and its ratio to the
printed estimate.  Measured: refused in 37 of 55 cases; where passed, within 0.03-0.56 % and at most 0.34
of the estimate, but 9 % where the dropped mode is among the first five (wood stiff, 1 kHz).
"""
from __future__ import annotations

import dataclasses
import sys

import numpy as np
from scipy import linalg

from sample_data import beam_fe
from sample_data import racket_truth as rt


def cases(bands=(1000.0, 1400.0, 2000.0)):
    """(band [Hz], name, model, twist mask, the truth's twist tail at the head's centre) of each variant and band."""
    from impact.shapes import shape_field
    from impact.whatif.residual import twist_family
    from tests.support import whatif_truth as wt
    for band in bands:
        for name, (folder, changes) in wt.VARIANTS.items():
            spec = wt.spec(folder, **changes)
            model = wt.wide_model(folder, wt.solve(spec), "sample", band_hz=band)
            m = model.modal
            tw = twist_family(shape_field(m), m.point_xy_m)
            edges, _, j, _, gj, _ = rt._tuned_distributions(spec)
            lam, vec = linalg.eigh(*rt._torsion_matrices(edges, j, gj))
            lam, vec = lam[1:], vec[:, 1:]
            up = np.sqrt(lam) > 2 * np.pi * band
            theta = beam_fe.linear_interp(edges, vec, np.array([model.properties.head_center_from_butt_m]))[0]
            yield band, name, model, tw, float((theta[up] ** 2 / lam[up]).sum()), (lam, theta, up)


def _tail(fit, model):
    at = np.array([[model.properties.head_center_from_butt_m, 1.0]])
    return fit.tail(at, at)[0, 0]


def main(what="table"):          # pragma: no cover - a measurement, printed
    from impact.whatif.residual import family_tail, twist_rod
    from impact.twist import TWIST_POINT_M, fit_rod
    rng = np.random.default_rng(0)
    for band, name, model, tw, true, (lam, theta, up) in cases():
        m, props = model.modal, model.properties
        head = f"{band:6.0f} Hz  {name:18s} twist modes {int(tw.sum())}"
        if what == "table":
            fit = twist_rod(m, props, tw)
            law = float(family_tail(np.sqrt(lam[~up]), np.ones((~up).sum(), bool)) @ theta[~up] ** 2)
            print(f"{head}  rod: frequencies within {fit.frequency_misfit:6.2%}, shapes {fit.shape_misfit:6.2%}, "
                  f"tail / truth {_tail(fit, model) / true:5.2f}{'' if fit.ok else ' (not used)'}   "
                  f"law / truth {law / true:5.2f}")
        elif what == "noise":
            off = np.abs(m.point_xy_m[:, 1]) > TWIST_POINT_M
            phi, om = m.mode_shape[off][:, tw], 2 * np.pi * m.natural_frequency_hz[tw]
            out = []
            for level in (0.01, 0.03, 0.10):
                draws = []
                for _ in range(3):
                    ph = phi + level * np.abs(phi).max(axis=0) * rng.standard_normal(phi.shape)
                    o = om * (1 + 0.1 * level * rng.standard_normal(om.size))
                    order = np.argsort(o)
                    fit = fit_rod(props.length_m, props.inertia_long_axis_kg_m2, o[order], m.point_xy_m[off],
                                  ph[:, order])
                    draws.append(f"{_tail(fit, model) / true:.2f}{'' if fit.ok else '!'}")
                out.append(f"{level:.0%}: " + " ".join(draws))
            print(head, " | ".join(out))
        elif what == "missed":
            import warnings

            from impact.whatif import apply_edits
            from tests.support import whatif_truth as wt
            folder, changes = wt.VARIANTS[name]
            spec = wt.spec(folder, **changes)
            masses = [(w * 0.015, x, y) for w, x, y in wt.lead_places(folder)["3 and 9 o'clock"]]
            truth = wt.solve(spec, masses)
            for drop in np.flatnonzero(tw):
                keep = np.arange(m.n_modes) != drop
                mm = dataclasses.replace(m, natural_frequency_hz=m.natural_frequency_hz[keep],
                                         damping_ratio=m.damping_ratio[keep], mode_shape=m.mode_shape[:, keep])
                fit = twist_rod(mm, props, tw[keep])
                line = f"{head}  without {m.natural_frequency_hz[drop]:5.0f} Hz: "
                if not fit.ok:
                    print(line + f"refused ({fit.frequency_misfit:.1%} in frequency)")
                    continue
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    new, rep = apply_edits(dataclasses.replace(model, modal=mm), masses)
                e = wt.paired_errors(new.modal, truth, n=min(5, new.modal.n_modes))
                mod = rep.modification
                est = mod.truncation_error[:len(e)] + 2 * mod.shape_error[:len(e)] + 2e-4
                print(line + f"used, 15 g at 3 and 9 o'clock {np.abs(e[:, 0]).max():.2%} off, "
                      f"{np.max(np.abs(e[:, 0]) / est):.2f} of the estimate")
        elif what == "igx":
            row = []
            for f in (0.90, 0.95, 0.98, 1.02, 1.05, 1.10):
                fit = twist_rod(m, dataclasses.replace(props, inertia_long_axis_kg_m2=f * props.inertia_long_axis_kg_m2), tw)
                row.append(f"{f:.2f}: {_tail(fit, model) / true:.2f}{'' if fit.ok else '!'}")
            print(head, " | ".join(row))


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:2]))
