"""One racket's lab campaign -> racket model file: frf -> fit -> stringbed -> build.

``modalid campaign DIR [--bootstrap N] -o RACKET.h5``

``--bootstrap N`` overrides campaign.toml's ``[bootstrap] replicas`` (0: none).

DIR/campaign.toml names the lab files (properties, points, hammer-test records,
COR and static tests) and the settings of each stage (see :mod:`modalid.pipeline.campaign`):
every option of ``modalid frf``, ``fit`` and ``stringbed`` is a key of its section
(:mod:`modalid.settings`; docs/formats.rst lists them), and the campaign gives the model of
those commands run one by one with the same options.
Prints each stage as it starts, then what was used and what was rejected; the
model file's provenance lists every source file with its SHA-256.
"""
from __future__ import annotations


def configure(p):
    p.add_argument("folder", metavar="DIR", help="campaign folder with campaign.toml")
    p.add_argument("-o", "--output", required=True, metavar="RACKET.h5", help="racket model file to write")
    p.add_argument("-q", "--quiet", action="store_true", help="print only the summary")
    p.add_argument("--bootstrap", type=int, metavar="N", default=None,
                   help="replicas of the bootstrap (default: campaign.toml's [bootstrap] replicas; 0: none)")


def run(args):
    from modalid.pipeline.campaign import run_campaign
    from modalid.model.file import write_model

    echo = None if args.quiet else (lambda line: print(line, flush=True))
    if args.bootstrap is not None and (args.bootstrap < 0 or args.bootstrap == 1):
        from modalid.errors import InputError
        raise InputError(f"must be 0 (none) or at least 2 replicas, got {args.bootstrap}", place="option --bootstrap")
    result = run_campaign(args.folder, echo=echo, bootstrap=args.bootstrap)
    write_model(args.output, result.model)
    print("\n".join(result.summary_lines()))
    groups = "/properties, /modal, /stringbed, /ball, /provenance"
    if result.model.modal_replicas is not None:
        groups += ", /modal/replicas, /stringbed/replicas"
    print(f"wrote {args.output}: racket {result.model.name!r} with {groups}")
    return 0
