"""Join properties, modes and a string bed into a racket model file.

``modalid build PROPERTIES.toml [--modes MODES.h5] [--stringbed SB.h5] -o RACKET.h5``
"""
from __future__ import annotations


def configure(p):
    p.add_argument("properties", metavar="PROPERTIES.toml", help="physical properties (TOML)")
    p.add_argument("--modes", metavar="MODES.h5", help="file with a /modal group (from 'modalid fit')")
    p.add_argument("--stringbed", metavar="SB.h5", help="file with a /stringbed group (from 'modalid stringbed')")
    p.add_argument("-o", "--output", required=True, metavar="RACKET.h5")


def run(args):
    from modalid.pipeline.build import build_model
    from modalid.model.file import write_model
    model = build_model(args.properties, modes=args.modes, stringbed=args.stringbed)
    write_model(args.output, model)
    groups = (["properties"] + (["modal"] if model.modal else []) + (["stringbed"] if model.stringbed else [])
              + (["ball"] if model.ball is not None else []) + ["provenance"])
    reps = [f"/{g}/replicas ({r.n_replicas})" for g, r in (("modal", model.modal_replicas),
                                                          ("stringbed", model.stringbed_replicas)) if r is not None]
    print(f"wrote {args.output}: racket {model.name!r} with /{', /'.join(groups)}"
          + (f"; bootstrap replicas {', '.join(reps)}" if reps else ""))
