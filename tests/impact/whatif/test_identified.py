"""`impact whatif` on racket models identified by the pipeline, not on exact modal models.

Truth: the finite-element rackets (sample_data/racket_truth.py) of two sample rackets and two variants
not in sample_data, whose hammer tests sample_data/generate.py writes with its noise (clipped and
double hits, sensor noise) to 1.1-1.4 kHz; `modalid campaign` identifies them
(tests/support/identified_whatif.py).  The FE truth solved with the same point masses is the answer.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from tests.support import identified_whatif as iw

pytestmark = pytest.mark.numerics


@pytest.mark.parametrize("case", iw.CASES, ids=[c[0] for c in iw.CASES])
def test_lead_tape_on_identified_models_against_the_fe_truth(case, tmp_path):
    """5-15 g at the tip, at 3 and 9 o'clock and at the throat: the first five modes within 0.3 % of the FE truth
    (0.20 % at most measured), the twist tail from the rod fitted to the identified twist modes, and MAC > 0.95
    (> 0.98 but once: 10 g at 3 and 9 o'clock on "eos120a high" brings a bending and a twist mode within 1 Hz,
    and the identification's noise couples them, MAC 0.965; exact shapes give > 0.9999 there)."""
    name, folder, variant, band, pulse = case
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = iw.identified(folder, variant, band, pulse, Path(tmp_path))
    assert model.modal.n_modes >= 6
    macs = []
    for place, g, e, report in iw.lead_tape(model, folder, variant):
        assert np.all(np.abs(e[:, 0]) < 0.003), (name, place, g, e)
        assert report.modification.twist_tail == "rod", report.modification.rod
        macs.append(e[:, 1].min())
    assert min(macs) > 0.95 and np.sum(np.array(macs) <= 0.98) <= 1, (name, macs)
