"""A measurement: `impact whatif` on racket models identified by the pipeline from noisy synthetic lab files.

The what-if tests give the SDM exact modal models (tests/support/whatif_truth.py); a lab gives it the modes
`modalid campaign` identified from its hammer test.  This writes a campaign with sample_data/generate.py's
own ``generate_racket`` -- changed in memory only: a wider fit band, a harder hammer tip for it, a variant
racket of whatif_truth.VARIANTS, no bootstrap -- into a temporary folder, runs ``modalid campaign`` on it,
and compares ``apply_edits`` for 5, 10 and 15 g at the tip, at 3 and 9 o'clock and at the throat with the FE
truth with the same masses.

``python -m tests.support.identified_whatif`` (a few seconds a racket).  Measured on 2026-12-24, modes to
1.1-1.3 kHz (6-8 identified, 3-5 of them twist), the twist tail from the fitted rod in every case (its
frequencies within 0.14-0.54 %, shapes 0.18-0.42 %): the first five modes within 0.20 % of the truth at
every place and mass, MAC >= 0.965 (0.965 once, where the tape brings a bending and a twist mode within
1 Hz of each other and the identification's noise couples them); the error 1.1, 1.4 and 2.7 times the
printed estimate on three of the four (errors <= 0.20 %), where a mode's identified mass normalisation is
1-2 % off (the estimate does not hold the identification's own error).
"""
from __future__ import annotations

import contextlib
import dataclasses
import io
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

#: (name, sample folder, variant of whatif_truth.VARIANTS or None, fit band [Hz], hammer pulse [s])
CASES = (("is10", "is10", None, (150.0, 1300.0), 0.5e-3),
         ("eos120a high", "eos120a", "eos120a high", (100.0, 1400.0), 0.5e-3),
         ("tsl stiff handle", "tsl", "tsl stiff handle", (150.0, 1300.0), 0.9e-3),
         ("wood stiff", "wood", "wood stiff", (60.0, 1300.0), 0.5e-3))


def identified(folder, variant, band_hz, pulse_s, workdir):
    """The racket model `modalid campaign` identifies from a generated campaign (see the module doc)."""
    from modalid.cli import main as modalid_main
    from modalid.model.file import read_model
    from sample_data import generate as gen
    from tests.support import whatif_truth as wt
    saved = (dict(gen.RACKETS[folder]), gen.PULSE_WIDTH_S, gen.spec_of)
    try:
        gen.RACKETS[folder]["band_hz"] = band_hz
        gen.RACKETS[folder].pop("bootstrap", None)
        gen.PULSE_WIDTH_S = pulse_s
        if variant is not None:
            changes = wt.VARIANTS[variant][1]
            gen.spec_of = lambda f, p, _orig=saved[2]: dataclasses.replace(_orig(f, p), **changes)
        gen.generate_racket(folder, workdir, quiet=True)
    finally:
        gen.RACKETS[folder].clear()
        gen.RACKETS[folder].update(saved[0])
        gen.PULSE_WIDTH_S, gen.spec_of = saved[1], saved[2]
    out = workdir / f"{folder}.h5"
    said = io.StringIO()
    with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
        rc = modalid_main(["campaign", str(workdir / folder), "-o", str(out)])
    if rc != 0:
        raise RuntimeError(f"modalid campaign failed on {workdir / folder}:\n{said.getvalue()}")
    return read_model(out)


def lead_tape(model, folder, variant):
    """Yield (place, grams, errors (n, 2) of paired_errors, the what-if's report) for 5, 10 and 15 g at the tip,
    at 3 and 9 o'clock and at the throat, against the FE truth with the same masses."""
    from impact.whatif import apply_edits
    from modalid.errors import PhysicsWarning
    from tests.support import whatif_truth as wt
    spec = wt.spec(folder, **(wt.VARIANTS[variant][1] if variant else {}))
    for place in ("12 o'clock", "3 and 9 o'clock", "throat"):
        for g in (5.0, 10.0, 15.0):
            masses = [(w * g * 1e-3, x, y) for w, x, y in wt.lead_places(folder)[place]]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", PhysicsWarning)
                new, report = apply_edits(model, masses)
            yield place, g, wt.paired_errors(new.modal, wt.solve(spec, masses), n=min(5, new.modal.n_modes)), report


def main():          # pragma: no cover - a measurement, printed
    for name, folder, variant, band, pulse in CASES:
        with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = identified(folder, variant, band, pulse, Path(tmp))
        worst = (0.0, 1.0, 0.0)
        fit = None
        for _, _, e, rep in lead_tape(model, folder, variant):
            mod = rep.modification
            est = (mod.truncation_error + 2 * mod.shape_error + 2e-4)[:len(e)]
            fit = mod.rod if mod.rod is not None else fit
            worst = (max(worst[0], float(np.abs(e[:, 0]).max())), min(worst[1], float(e[:, 1].min())),
                     max(worst[2], float(np.max(np.abs(e[:, 0]) / est))))
        rod = ("no rod" if fit is None else
               f"rod {'used' if fit.ok else 'refused'} ({fit.n_fitted} twist modes, frequencies within "
               f"{fit.frequency_misfit:.2%}, shapes {fit.shape_misfit:.2%})")
        print(f"{name:18s} {model.modal.n_modes} modes to {model.modal.natural_frequency_hz.max():.0f} Hz, {rod}: "
              f"worst {worst[0]:.2%}, MAC >= {worst[1]:.4f}, error / estimate <= {worst[2]:.2f}", flush=True)


if __name__ == "__main__":
    sys.exit(main())
