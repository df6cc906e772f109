"""Export a racket model to UFF for other modal software: nodes, mode shapes, FRFs.

``modalid export MODEL.h5 [--frf FRF.h5] [--no-nodes] [--no-modes] [--no-synth]
[--no-coherence] [--nodes-dataset 2411|15] [--binary] -o OUT.uff``

Writes dataset 164 (SI units), the model's points as nodes (2411, or 15), one dataset 55
a mode (normal mode: frequency, damping ratio, modal mass 1 kg for mass-normalised
shapes; the shape along +z, normal to the string plane) and, with ``--frf``, the
measured FRFs of the FRF set with their coherences and the FRFs synthesised from the
model's modes at the same points and lines (UFF 58; see :mod:`modalid.io.uff_export`).
MODEL.h5 may be a racket model file or a partial one with a ``/modal`` group (the output
of ``modalid fit``). The output is written atomically and may not be one of the inputs (:mod:`modalid.inputs`).
"""
from __future__ import annotations


def configure(p):
    p.add_argument("model", metavar="MODEL.h5", help="racket model file, or MODES.h5 from 'modalid fit'")
    p.add_argument("--frf", metavar="FRF.h5", help="FRF set (from 'modalid frf'): its FRFs, measured and synthesised")
    p.add_argument("--no-nodes", action="store_true", help="leave out the nodes (2411/15)")
    p.add_argument("--no-modes", action="store_true", help="leave out the mode shapes (55)")
    p.add_argument("--no-synth", action="store_true", help="leave out the synthesised FRFs")
    p.add_argument("--no-coherence", action="store_true", help="leave out the coherences of the measured FRFs")
    p.add_argument("--nodes-dataset", type=int, choices=(2411, 15), default=2411,
                   help="dataset of the nodes (default 2411)")
    p.add_argument("--binary", action="store_true", help="FRFs as binary 58b (default ASCII 58)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.uff")


def run(args):
    from modalid.io.frf_set import read_frf_set
    from modalid.io.uff_export import export_uff
    from modalid.model.file import read_model

    model = read_model(args.model, require=())
    frf_set = read_frf_set(args.frf) if args.frf else None
    plan = export_uff(args.output, model, frf_set=frf_set, nodes=not args.no_nodes, modes=not args.no_modes,
                      synthesised=not args.no_synth, coherence=not args.no_coherence,
                      nodes_dataset=args.nodes_dataset, binary=args.binary, model_file=args.model,
                      frf_file=args.frf)
    parts = []
    if plan.nodes:
        parts.append(f"{plan.nodes} nodes ({args.nodes_dataset})")
    if plan.modes:
        scale = "mass-normalised" if model.modal.mass_normalised else "arbitrary scale"
        parts.append(f"{plan.modes} mode shapes (55, {scale}, +z)")
    if plan.measured:
        parts.append(f"{plan.measured} measured FRFs (58{'b' if args.binary else ''}"
                     f"{'' if args.no_coherence else ' + coherence'})")
    if plan.synthesised:
        parts.append(f"{plan.synthesised} synthesised FRFs")
    print(f"wrote {args.output}: " + ", ".join(parts))
