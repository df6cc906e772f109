"""``modalid`` command line: a thin adapter over the library.

Commands are registered by name -> module; each module has ``configure(parser)``
and ``run(args)``.  Every refusal is one line and exit status 2
(:mod:`modalid.cliutil`).
"""
from __future__ import annotations

import sys

from modalid.cliutil import run_cli

COMMANDS: dict[str, tuple[str, str]] = {
    "inspect": ("modalid.commands.inspect", "summarise any lab file"),
    "frf": ("modalid.commands.frf", "hammer-test records -> checked hits -> FRF set"),
    "fit": ("modalid.commands.fit", "FRF set -> poles, stabilisation, mass-normalised modes"),
    "stringbed": ("modalid.commands.stringbed", "COR and static tests -> string-bed model"),
    "build": ("modalid.commands.build", "properties (+ modes, + string bed) -> racket model file"),
    "campaign": ("modalid.commands.campaign", "one racket's lab campaign -> racket model file"),
    "show": ("modalid.commands.show", "print a model file in words"),
    "export": ("modalid.commands.export", "racket model (+ FRF set) -> UFF nodes, mode shapes and FRFs"),
}


def available_commands() -> dict[str, tuple[str, str]]:
    """The registered commands whose modules exist in this installation."""
    import importlib.util
    return {k: v for k, v in COMMANDS.items() if importlib.util.find_spec(v[0]) is not None}


def main(argv=None) -> int:
    from modalid.settings import as_option       # a refusal naming a settings field names its flag
    return run_cli("modalid", "Racket lab files -> racket model file (front half of modalid + impact).",
                   available_commands(), argv, translate=as_option)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
