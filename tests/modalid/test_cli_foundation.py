"""The CLI wrapper: one line, exit 2, no traceback, nothing written; build and show."""
from __future__ import annotations

import subprocess
import sys

import pytest

from modalid.cli import main
from modalid.model.file import read_model
from tests.support.paths import SAMPLE


def run(argv, capsys):
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


def test_build_and_show_sample(tmp_path, capsys):
    out = tmp_path / "is10.h5"
    rc, o, err = run(["build", str(SAMPLE / "is10" / "properties.toml"), "-o", str(out)], capsys)
    assert rc == 0
    assert "warning: IS-10: I_GR = 36.70 g m^2" in err and len(err.strip().splitlines()) == 1
    import h5py
    with h5py.File(out, "r") as f:                     # the message names the groups the file has
        groups = sorted(k for k in f.keys() if isinstance(f[k], h5py.Group))
    said = o.strip().split(" with /")[1].split(", /")
    assert sorted(said) == groups, (said, groups)
    m = read_model(out, require=("properties",))
    assert m.properties.mass_kg == 0.241
    assert m.provenance.sources[0].role == "properties"
    rc, o, err = run(["show", str(out)], capsys)
    assert rc == 0 and "mass                         241.0 g" in o and "I_GX about the long axis     1.510 g m^2" in o


def test_bad_toml_one_line_exit_2_no_output(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text((SAMPLE / "tsl" / "properties.toml").read_text().replace("mass_kg = 0.224", "mass_kg = -1"))
    out = tmp_path / "x.h5"
    rc, o, err = run(["build", str(bad), "-o", str(out)], capsys)
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("modalid: error: ") and str(bad) in err and "field 'mass_kg'" in err
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]


def test_refused_build_leaves_previous_output_intact(tmp_path, capsys):
    out = tmp_path / "r.h5"
    assert run(["build", str(SAMPLE / "tsl" / "properties.toml"), "-o", str(out)], capsys)[0] == 0
    before = out.read_bytes()
    rc, _, _ = run(["build", str(SAMPLE / "tsl" / "properties.toml"), "--modes", str(tmp_path / "none.h5"),
                    "-o", str(out)], capsys)
    assert rc == 2 and out.read_bytes() == before


def test_broken_model_file_one_line(tmp_path, capsys):
    p = tmp_path / "broken.h5"
    p.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\x00" * 40)
    rc, o, err = run(["show", str(p)], capsys)
    assert rc == 2 and err.strip() == f"modalid: error: {p}: not a readable HDF5 file (truncated or corrupted?)"


def test_bad_arguments_one_line(capsys):
    rc, o, err = run(["build"], capsys)
    assert rc == 2 and err.count("\n") == 1 and "arguments" in err


@pytest.mark.parametrize("module", ["modalid", "impact"])
def test_python_m_entry_points(module):
    r = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "COMMAND" in r.stdout


def test_refusal_after_a_warning_is_still_one_line(tmp_path, capsys):
    folder = tmp_path / "model.h5"
    folder.mkdir()
    rc, o, err = run(["build", str(SAMPLE / "is10" / "properties.toml"), "-o", str(folder)], capsys)
    assert rc == 2
    assert err == f"modalid: error: {folder}: is a folder; give a file name for the output\n"
    assert list(folder.iterdir()) == []


def test_output_in_a_new_folder_is_made_and_removed_on_failure(tmp_path):
    from modalid.outputs import OutputSet, atomic_path
    out = tmp_path / "new" / "deeper" / "x.h5"
    with pytest.raises(RuntimeError):
        with atomic_path(out) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("crash while writing")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(RuntimeError):
        with OutputSet() as outs:
            outs.add(tmp_path / "a" / "one.csv").write_text("1")
            outs.add(tmp_path / "a" / "b" / "two.csv").write_text("2")
            raise RuntimeError("crash before the set is complete")
    assert list(tmp_path.iterdir()) == []
    with atomic_path(out) as tmp:
        tmp.write_bytes(b"whole")
    assert out.read_bytes() == b"whole" and sorted(p.name for p in out.parent.iterdir()) == ["x.h5"]


def test_the_same_warning_from_two_places_is_said_once(tmp_path, capsys, monkeypatch):
    """A command whose stages warn the same words twice prints them once; other words still each once."""
    import sys
    import types
    import warnings

    from modalid.cliutil import run_cli
    from modalid.errors import PhysicsWarning
    mod = types.ModuleType("fake_warning_command")

    def run(args):
        warnings.warn("racket X: the same words", PhysicsWarning)
        warnings.warn("racket X: the same words", PhysicsWarning)   # another line of the same module
        warnings.warn("racket Y: other words", PhysicsWarning)
    mod.configure = lambda p: None
    mod.run = run
    monkeypatch.setitem(sys.modules, "fake_warning_command", mod)
    assert run_cli("prog", "test", {"say": ("fake_warning_command", "warn")}, ["say"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["prog: warning: racket X: the same words", "prog: warning: racket Y: other words"]


@pytest.mark.parametrize("when", ["after", "during"])
def test_an_interrupted_command_says_which_outputs_it_had_completed(tmp_path, monkeypatch, capsys, when):
    """Ctrl-C after an output set was written leaves that set, complete, and says so; inside a set, nothing."""
    import types

    from modalid.cliutil import run_cli
    from modalid.outputs import OutputSet
    mod = types.ModuleType("fake_interrupted_command")
    target = tmp_path / "a.txt"

    def run(args):
        with OutputSet() as outs:
            outs.add(target, named=True).write_text("done\n")
            if when == "during":
                raise KeyboardInterrupt
        raise KeyboardInterrupt                       # the command had more to do
    mod.configure = lambda p: None
    mod.run = run
    monkeypatch.setitem(sys.modules, "fake_interrupted_command", mod)
    assert run_cli("prog", "test", {"go": ("fake_interrupted_command", "go")}, ["go"]) == 130
    err = capsys.readouterr().err.strip()
    if when == "after":
        assert target.read_text() == "done\n"
        assert err == f"prog: interrupted; {target} had been written, complete; no partial output is left"
    else:
        assert not target.exists() and not list(tmp_path.iterdir())
        assert err == "prog: interrupted; no partial output is left"
