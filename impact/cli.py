"""``impact`` command line: a thin adapter over the library (see modalid.cliutil)."""
from __future__ import annotations

import sys

from modalid.cliutil import run_cli

COMMANDS: dict[str, tuple[str, str]] = {
    "predict": ("impact.commands.predict", "predict impacts at points of the face -> CSV"),
    "map": ("impact.commands.map", "map a quantity over the face with the sweet area and spots"),
    "compare": ("impact.commands.compare", "compare rackets along the centreline and their sweet areas"),
    "report": ("impact.commands.report", "measured vs predicted rebound power coefficients"),
    "compare-methods": ("impact.commands.compare_methods", "approximate vs time-domain predictions"),
    "whatif": ("impact.commands.whatif", "a racket model with point masses added or restrung -> VARIANT.h5"),
    "explore": ("impact.commands.explore", "an interactive explorer of rackets in the browser -> one HTML page"),
    "sweep": ("impact.commands.sweep", "every variant x condition x point of a sweep spec, on Dask -> Parquet"),
}


def available_commands():
    import importlib.util
    return {k: v for k, v in COMMANDS.items() if importlib.util.find_spec(v[0]) is not None}


def main(argv=None) -> int:
    return run_cli("impact", "Racket model files -> predictions of power and stability (Kawazoe's method).",
                   available_commands(), argv)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
