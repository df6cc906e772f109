"""A racket model with design edits: point masses (lead tape, handle weights) and string tension.

``impact whatif RACKET.h5 --add-mass KG X Y [--add-mass KG X Y ...] [--string-tension-n T]
[--name NAME] -o VARIANT.h5``

Mass, balance, I_GY, I_GX and I_GR are updated exactly; the modes by structural dynamic
modification in the racket's modal coordinates (3 rigid-body + the identified modes; the
modes above the highest identified one are truncated, which the output notes); the string
bed is restrung with its stiffness proportional to the tension (needs the model's tension
and the ball's own law).  The new model records the edit in /provenance; the changes are
printed (docs/whatif.rst).  ``impact predict VARIANT.h5 ...`` then predicts it.
"""
from __future__ import annotations


def _mass_kg(text):
    import argparse
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def configure(p):
    p.add_argument("racket", metavar="RACKET.h5", help="racket model file (with /properties)")
    p.add_argument("--add-mass", nargs=3, action="append", type=_mass_kg, default=[], metavar=("KG", "X", "Y"),
                   help="add a point mass of KG kilograms at (X, Y) metres (x from the butt, y across); "
                        "repeat for several (lead tape: 0.003 0.69 0 at 12 o'clock)")
    p.add_argument("--string-tension-n", type=_mass_kg, default=None, metavar="T",
                   help="restring at T newtons (1 lb = 4.448 N); needs string_tension_n in the model and the "
                        "ball's own law in /stringbed")
    p.add_argument("--name", default=None, help="name of the new model (default: the racket's + ' + edits')")
    p.add_argument("-o", "--output", required=True, metavar="VARIANT.h5")


def run(args):
    import os
    from pathlib import Path

    from impact.whatif import apply_edits
    from modalid.errors import InputError
    from modalid.inputs import sha256_of
    from modalid.model.file import read_model, write_model

    out = Path(args.output)
    if out.suffix.lower() not in (".h5", ".hdf5"):
        raise InputError("the new racket model must end in .h5", file=out, place="option -o")
    src = Path(args.racket)
    if out.exists() and src.exists() and os.path.samefile(out, src):
        raise InputError("is the input model; write the variant to a new file", file=out, place="option -o")
    if not args.add_mass and args.string_tension_n is None:
        raise InputError("nothing to edit: give --add-mass KG X Y and/or --string-tension-n T", place="arguments")
    model = read_model(src, require=("properties",))
    new, report = apply_edits(model, [tuple(m) for m in args.add_mass], args.string_tension_n, name=args.name,
                              base_file=os.fspath(src), base_sha256=sha256_of(src))
    write_model(out, new)
    print(f"racket {model.name!r} -> {new.name!r}")
    for line in report.lines():
        print(line)
    print(f"wrote {out}")
