"""What the command line imports: ``--help`` no numerical stage, a command only what it runs.

Each case runs in a fresh interpreter (a subprocess) and lists ``sys.modules`` after the
command returned; the assertions are on module names, not on timings (a light ``--help``
is the start-up of Python plus argparse; docs/commands.rst says what start-up imports).

The rules, strict so that new options (settings objects, new commands) keep to them:

* ``modalid --help``, ``impact --help`` and ``PROG CMD --help`` of every command import
  no numpy, scipy, h5py, pandas, matplotlib or tqdm, no command module other than the one
  asked for, and no numerical module of the toolkit (only the light command layer:
  ``modalid.{cli,cliutil,errors,inputs,outputs}``, the ``commands`` packages, and the
  import-free vocabularies ``modalid.identify.{defaults,rules,threads}`` and the settings
  types ``modalid.settings.*``,
  ``impact.{conditions,defaults}``).  A default an option shows must therefore live in a
  module without numerical imports.
* A centreline prediction (``impact predict RACKET.h5 --centerline -o P.csv``) imports the
  approximate chain and what it needs (numpy, h5py to read the model, the interpolation of
  the shapes), but not the time domain, the identification, the string-bed fit, the FRF
  estimation, pandas, matplotlib, tqdm, Dask or Arrow.
"""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from impact.cli import COMMANDS as IMPACT_COMMANDS
from modalid.cli import COMMANDS as MODALID_COMMANDS
from tests.support.impact_models import is10, is10_properties, modal_from_fields

_PROBE = r"""
import contextlib, io, json, sys
prog, argv = sys.argv[1], sys.argv[2:]
from importlib import import_module
main = import_module(prog + ".cli").main
out, err = io.StringIO(), io.StringIO()
with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code
print(json.dumps({"rc": rc, "modules": sorted(sys.modules), "out": out.getvalue(), "err": err.getvalue()}))
"""

#: third-party numerical or heavy packages that --help must not import
HEAVY = ("numpy", "scipy", "h5py", "pandas", "matplotlib", "tqdm", "pyarrow", "dask", "distributed", "numba")
#: the toolkit's modules --help may import (every other modalid.* / impact.* module is a stage)
LIGHT = {"modalid", "modalid.cli", "modalid.cliutil", "modalid.errors", "modalid.inputs", "modalid.outputs",
         "modalid.commands", "modalid.identify", "modalid.identify.defaults", "modalid.identify.rules",
         "modalid.identify.threads", "modalid.settings", "modalid.settings.base", "modalid.settings.names",
         "modalid.settings.fit", "modalid.settings.frf", "modalid.settings.stringbed", "modalid.settings.bootstrap",
         "impact", "impact.cli", "impact.commands", "impact.commands.options", "impact.conditions",
         "impact.defaults"}


def _run(prog, *argv, cwd=None) -> dict:
    res = subprocess.run([sys.executable, "-c", _PROBE, prog, *map(str, argv)], capture_output=True, text=True,
                         cwd=cwd, timeout=120)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def _top(name):
    return name.split(".")[0]


def _assert_light(got, allowed_command=None, prog=""):
    mods = got["modules"]
    heavy = sorted({m for m in mods if _top(m) in HEAVY})
    assert not heavy, f"{prog} imports {', '.join(sorted({_top(m) for m in heavy}))}: {heavy[:8]}"
    allowed = set(LIGHT) | ({allowed_command} if allowed_command else set())
    ours = sorted(m for m in mods if _top(m) in ("modalid", "impact") and m not in allowed)
    assert not ours, f"{prog} imports numerical or other command modules: {ours}"


@pytest.mark.parametrize("prog", ["modalid", "impact"])
def test_top_level_help_imports_no_command(prog):
    got = _run(prog, "--help")
    assert got["rc"] == 0
    assert "COMMAND" in got["out"]
    registry = MODALID_COMMANDS if prog == "modalid" else IMPACT_COMMANDS
    for name, (_, help_text) in registry.items():
        assert name in got["out"] and help_text.split()[0] in got["out"]
    _assert_light(got, prog=f"{prog} --help")


@pytest.mark.parametrize("prog,command", [("modalid", c) for c in MODALID_COMMANDS]
                         + [("impact", c) for c in IMPACT_COMMANDS])
def test_command_help_imports_its_module_only(prog, command):
    registry = MODALID_COMMANDS if prog == "modalid" else IMPACT_COMMANDS
    got = _run(prog, command, "--help")
    assert got["rc"] == 0, got["err"]
    assert f"{prog} {command}" in got["out"] and "--" in got["out"]     # the command's own usage and options
    _assert_light(got, allowed_command=registry[command][0], prog=f"{prog} {command} --help")


def test_version_imports_nothing_numerical():
    got = _run("modalid", "--version")
    assert got["rc"] == 0
    _assert_light(got, prog="modalid --version")


def test_centreline_prediction_imports_only_the_approximate_chain(tmp_path):
    from modalid.model.file import write_model
    props = is10_properties()
    model = write_model(tmp_path / "is10.h5", is10(modal=modal_from_fields(
        props, [205.0, 400.0], [lambda x, y: np.full_like(x, 1.2), lambda x, y: 4.0 * y / 0.13])))
    got = _run("impact", "predict", model, "--centerline", "-o", tmp_path / "p.csv")
    assert got["rc"] == 0, got["err"]
    assert (tmp_path / "p.csv").read_text().count("\n") == 42            # header + 41 points
    mods = set(got["modules"])
    assert {"impact.chain", "impact.approximate", "numpy", "h5py"} <= mods
    forbidden = ("impact.timedomain", "impact.analysis", "impact.views", "impact.whatif",
                 "impact.sweep", "modalid.identify", "modalid.stringbed", "modalid.pipeline",
                 "modalid.frf.estimate", "pandas", "matplotlib", "tqdm", "dask", "distributed", "pyarrow",
                 "scipy.optimize", "numba")
    bad = sorted(m for m in mods if any(m == f or m.startswith(f + ".") for f in forbidden))
    assert not bad, f"a centreline prediction imports {bad}"
