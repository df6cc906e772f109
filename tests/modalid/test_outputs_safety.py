"""A lab's data is never lost: outputs never replace an input, a file nobody named, or a non-regular file;
sets are all or none; signals, kills, a full disk and concurrent runs leave no temp file and a consistent set."""
from __future__ import annotations

import errno
import hashlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.support.paths import DATA, SAMPLE
from modalid.cli import main as modalid_main
from impact.cli import main as impact_main
from modalid.outputs import TMP_TAG, OutputError, OutputSet, atomic_path

GOLDEN = DATA / "golden" / "racket_v1.h5"
PY = sys.executable


def digest(p) -> str:
    return hashlib.sha256(Path(p).read_bytes()).hexdigest()


def one_error(err, prog):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: "), err
    assert "Traceback" not in err
    return lines[0]


def temps(folder) -> list[str]:
    return sorted(p.name for p in Path(folder).rglob("*") if TMP_TAG in p.name or p.name.endswith(".tmp"))


@pytest.fixture
def lab(tmp_path):
    """A copy of the IS-10 lab files (small ones) and the golden model file."""
    for name in ("cor_tests.csv", "static_tests.csv", "points.csv", "properties.toml", "rebound_tests.csv"):
        shutil.copy(SAMPLE / "is10" / name, tmp_path / name)
    shutil.copy(GOLDEN, tmp_path / "r.h5")
    return tmp_path


# --------------------------------------------------------------------------- never an input

INPUT_AS_OUTPUT = [
    ("modalid", ["stringbed", "{d}/cor_tests.csv", "-o", "{d}/cor_tests.csv"], "cor_tests.csv"),
    ("modalid", ["stringbed", "{d}/cor_tests.csv", "--static", "{d}/static_tests.csv", "-o", "{d}/static_tests.csv"],
     "static_tests.csv"),
    ("modalid", ["build", "{d}/properties.toml", "-o", "{d}/properties.toml"], "properties.toml"),
    ("modalid", ["build", "{d}/properties.toml", "--modes", "{d}/r.h5", "-o", "{d}/r.h5"], "r.h5"),
    ("modalid", ["fit", "{d}/r.h5", "--band-hz", "100", "800", "-o", "{d}/r.h5"], "r.h5"),
    ("modalid", ["frf", "{d}/cor_tests.csv", "-o", "{d}/cor_tests.csv"], "cor_tests.csv"),
    ("impact", ["predict", "{d}/r.h5", "--points", "{d}/points.csv", "-o", "{d}/points.csv"], "points.csv"),
    ("impact", ["predict", "{d}/r.h5", "-o", "{d}/r.h5"], "r.h5"),
    ("impact", ["report", "{d}/r.h5", "--rebound-tests", "{d}/rebound_report.csv", "-o", "{d}"], "rebound_report.csv"),
]


@pytest.mark.parametrize("prog,argv,victim", INPUT_AS_OUTPUT, ids=[" ".join(a[1][:1]) + f"-{i}"
                                                                     for i, a in enumerate(INPUT_AS_OUTPUT)])
@pytest.mark.parametrize("how", ["same", "hardlink"])
def test_an_output_never_replaces_an_input(lab, capsys, prog, argv, victim, how):
    argv = [a.format(d=lab) for a in argv]
    if victim == "rebound_report.csv":      # the report's own file in -o DIR is the input
        if how == "same":
            shutil.copy(lab / "rebound_tests.csv", lab / victim)
        else:
            os.link(lab / "rebound_tests.csv", lab / victim)
            argv[argv.index(str(lab / victim))] = str(lab / "rebound_tests.csv")
    elif how == "hardlink":      # the output is another name of the input file
        target = lab / f"link_{victim}"
        os.link(lab / victim, target)
        argv[len(argv) - 1 - argv[::-1].index(str(lab / victim))] = str(target)
    before = digest(lab / victim)
    rc = (modalid_main if prog == "modalid" else impact_main)(argv)
    err = one_error(capsys.readouterr().err, prog)
    assert rc == 2 and "is an input of this command" in err, err
    assert digest(lab / victim) == before and temps(lab) == []


def test_campaign_output_onto_its_hammer_test_is_refused_before_the_work(tmp_path, capsys):
    camp = tmp_path / "is10"
    shutil.copytree(SAMPLE / "is10", camp)
    before = digest(camp / "hammer_test.uff")
    rc = modalid_main(["campaign", str(camp), "-q", "-o", str(camp / "hammer_test.uff")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "hammer_test.uff: is an input of this command" in err
    assert digest(camp / "hammer_test.uff") == before and temps(camp) == []


def test_a_symbolic_link_to_an_input_is_refused_and_left_alone(lab, capsys):
    (lab / "out.toml").symlink_to("properties.toml")
    rc = modalid_main(["build", str(lab / "properties.toml"), "-o", str(lab / "out.toml")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "is a symbolic link to 'properties.toml', the input" in err
    assert (lab / "out.toml").is_symlink() and (lab / "properties.toml").read_text().startswith("#") is not None


# --------------------------------------------------------------------------- only regular files


def _special(kind, folder: Path) -> Path:
    p = folder / f"special_{kind}.h5"
    if kind == "fifo":
        os.mkfifo(p)
    elif kind == "socket":
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(p))
        s.close()
    elif kind == "folder":
        p.mkdir()
    elif kind == "device":
        p.symlink_to("/dev/null")       # a link to a device: refused as a link, the device untouched
    return p


@pytest.mark.parametrize("kind", ["fifo", "socket", "folder", "device"])
def test_an_output_onto_a_non_regular_file_is_refused_never_replaced(lab, capsys, kind):
    node = _special(kind, lab)
    mode = os.lstat(node).st_mode
    rc = modalid_main(["stringbed", "--default", "-o", str(node)])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and str(node) in err
    assert os.lstat(node).st_mode == mode and temps(lab) == []


def test_dev_null_as_output_is_refused(capsys):
    rc = modalid_main(["stringbed", "--default", "-o", "/dev/null"])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "is a character device, not a regular file" in err


# --------------------------------------------------------------------------- only what the user named


def test_map_beside_a_measured_file_does_not_overwrite_it(lab, capsys):
    before = digest(lab / "rebound_tests.csv")
    rc = impact_main(["map", str(lab / "r.h5"), "--grid-step-m", "0.01", "-o", str(lab / "rebound_tests.png")])
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and "rebound_tests.csv: exists and was not written by this toolkit" in err
    assert digest(lab / "rebound_tests.csv") == before
    assert not (lab / "rebound_tests.png").exists() and temps(lab) == []


def test_map_rerun_replaces_its_own_set_but_not_an_edited_table(lab, capsys):
    argv = ["map", str(lab / "r.h5"), "--grid-step-m", "0.01", "-o", str(lab / "m.png")]
    assert impact_main(argv) == 0
    assert impact_main(argv) == 0               # its own files: replaced
    capsys.readouterr()
    with open(lab / "m.csv", "a") as fh:        # the user edits the table: no longer the toolkit's
        fh.write("# my note\n")
    edited = digest(lab / "m.csv")
    png = digest(lab / "m.png")
    rc = impact_main(argv)
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and "m.csv: exists and was not written by this toolkit (or was changed since)" in err
    assert digest(lab / "m.csv") == edited and digest(lab / "m.png") == png     # neither file of the set


def test_report_into_a_folder_with_a_user_file_of_the_same_name_is_refused_whole(lab, capsys):
    out = lab / "rep"
    out.mkdir()
    (out / "index.html").write_text("my notes")
    rc = impact_main(["report", str(lab / "r.h5"), "--rebound-tests", str(lab / "rebound_tests.csv"),
                      "-o", str(out)])
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and "index.html: exists and was not written by this toolkit" in err
    assert sorted(p.name for p in out.iterdir()) == ["index.html"] and (out / "index.html").read_text() == "my notes"


def test_a_set_with_one_foreign_sibling_writes_none(tmp_path):
    from modalid.inputs import session
    (tmp_path / "b.csv").write_text("theirs")
    with session(named=[tmp_path / "a.png"]):
        with pytest.raises(OutputError, match="b.csv: exists and was not written"):
            with OutputSet() as outs:
                outs.add(tmp_path / "a.png").write_text("mine")
                outs.add(tmp_path / "b.csv").write_text("mine")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.csv"] and (tmp_path / "b.csv").read_text() == "theirs"


def test_the_same_file_twice_in_a_set_is_refused(tmp_path):
    with pytest.raises(OutputError, match="would write this file twice"):
        with OutputSet() as outs:
            outs.add(tmp_path / "a.csv").write_text("1")
            outs.add(tmp_path / "x" / ".." / "a.csv").write_text("2")
    assert list(tmp_path.iterdir()) == []


def test_a_sibling_that_appears_during_the_work_is_caught_at_the_commit(tmp_path):
    from modalid.inputs import session
    with session(named=[tmp_path / "a.png"]):
        with pytest.raises(OutputError, match="b.csv: exists"):
            with OutputSet() as outs:
                outs.add(tmp_path / "a.png").write_text("mine")
                outs.add(tmp_path / "b.csv").write_text("mine")
                (tmp_path / "b.csv").write_text("a measurement saved meanwhile")
    assert (tmp_path / "b.csv").read_text() == "a measurement saved meanwhile" and not (tmp_path / "a.png").exists()


# --------------------------------------------------------------------------- names, disk full


def test_a_300_character_output_name_is_one_line(lab, capsys):
    out = lab / ("x" * 300 + ".h5")
    rc = modalid_main(["stringbed", "--default", "-o", str(out)])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "the file name is 303 bytes long" in err and temps(lab) == []


def test_a_long_but_legal_name_gets_a_legal_temporary_name(tmp_path):
    out = tmp_path / ("y" * 250 + ".h5")
    with atomic_path(out) as tmp:
        assert len(tmp.name.encode()) <= 255
        tmp.write_bytes(b"ok")
    assert out.read_bytes() == b"ok"


def test_disk_full_while_writing_is_one_line_and_keeps_the_previous_file(lab, capsys, monkeypatch):
    out = lab / "sb.h5"
    assert modalid_main(["stringbed", "--default", "-o", str(out)]) == 0
    before = digest(out)
    capsys.readouterr()
    import modalid.hdf5 as h

    real_open = open

    def full_open(file, mode="r", *a, **kw):
        fh = real_open(file, mode, *a, **kw)
        if "w" in mode and (TMP_TAG in os.fspath(file) or os.fspath(file).startswith("/proc/self/fd/")):
            def write(_data):
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), os.fspath(file))
            fh.write = write
        return fh

    monkeypatch.setattr(h, "open", full_open, raising=False)
    rc = modalid_main(["stringbed", "--default", "-o", str(out)])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and f"{out}: cannot write: No space left on device" in err
    assert digest(out) == before and temps(lab) == []


FSIZE = textwrap.dedent("""
    import resource, signal, sys
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (4000, 4000))   # files grow past 4 kB: EFBIG, like a full disk
    from {mod}.cli import main
    sys.exit(main(sys.argv[1:]))
""")


@pytest.mark.parametrize("prog,argv", [
    ("modalid", ["stringbed", "--default", "-o", "{d}/sb.h5"]),
    ("modalid", ["build", "{d}/properties.toml", "-o", "{d}/b.h5"]),
    ("impact", ["predict", "{d}/r.h5", "--grid-step-m", "0.01", "-o", "{d}/g.csv"]),
    ("impact", ["map", "{d}/r.h5", "--grid-step-m", "0.01", "-o", "{d}/m.png"]),
])
def test_a_real_write_failure_in_each_library_is_one_line_without_temp(lab, prog, argv):
    r = subprocess.run([PY, "-c", FSIZE.format(mod=prog)] + [a.format(d=lab) for a in argv],
                       capture_output=True, text=True, timeout=300)
    err = one_error(r.stderr, prog)
    assert r.returncode == 2 and "cannot write: File too large" in err, r.stderr
    assert temps(lab) == [] and not any((lab / n).exists() for n in ("sb.h5", "b.h5", "g.csv", "m.png", "m.csv"))


# --------------------------------------------------------------------------- signals, kills, concurrency

WRITER = textwrap.dedent("""
    import os, signal, sys, time
    from pathlib import Path
    from modalid.cliutil import _terminate_as_exception, Terminated
    import modalid.outputs as o
    from modalid.outputs import OutputSet
    folder, how = Path(sys.argv[1]), sys.argv[2]
    if sys.argv[3:] == ["named"]:          # the fallback where O_TMPFILE is not available
        o._unnamed_file = lambda folder: None
    try:
        with _terminate_as_exception():
            with OutputSet() as outs:
                outs.add(folder / "a.csv").write_text("half")
                outs.add(folder / "b.csv").write_text("half")
                print("writing", flush=True)
                if how == "kill":
                    os.kill(os.getpid(), signal.SIGKILL)
                time.sleep(60)
    except Terminated as exc:
        sys.exit(128 + exc.signum)
    except KeyboardInterrupt:
        sys.exit(130)
""")


HAS_TMPFILE = hasattr(os, "O_TMPFILE") and os.path.isdir("/proc/self/fd")


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
@pytest.mark.parametrize("kind", ["unnamed", "named"])
def test_a_signal_while_writing_leaves_no_temp_file(tmp_path, sig, kind):
    with subprocess.Popen([PY, "-c", WRITER, str(tmp_path), "wait", kind], stdout=subprocess.PIPE, text=True) as p:
        assert p.stdout.readline().strip() == "writing"
        assert len(temps(tmp_path)) == (0 if kind == "unnamed" and HAS_TMPFILE else 2)   # unnamed files show no name
        p.send_signal(sig)
        rc = p.wait(timeout=60)
    assert rc == (130 if sig == signal.SIGINT else 128 + sig)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not HAS_TMPFILE, reason="Linux O_TMPFILE")
def test_sigkill_while_writing_leaves_nothing(tmp_path):
    p = subprocess.run([PY, "-c", WRITER, str(tmp_path), "kill"], capture_output=True, text=True, timeout=60)
    assert p.returncode == -signal.SIGKILL
    assert list(tmp_path.iterdir()) == []                 # the unnamed files died with the process


def test_sigkill_leaves_named_temp_files_that_the_next_run_removes(tmp_path, capsys):
    p = subprocess.run([PY, "-c", WRITER, str(tmp_path), "kill", "named"], capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == -signal.SIGKILL
    left = temps(tmp_path)
    assert len(left) == 2 and all(f"-{TMP_TAG}-" in n or TMP_TAG in n for n in left)
    assert modalid_main(["show", str(GOLDEN)]) == 0       # any later run, whatever it does
    capsys.readouterr()
    assert list(tmp_path.iterdir()) == []


def test_the_temp_file_of_a_live_process_is_not_removed(tmp_path, capsys):
    with subprocess.Popen([PY, "-c", WRITER, str(tmp_path), "wait", "named"], stdout=subprocess.PIPE,
                          text=True) as p:
        try:
            assert p.stdout.readline().strip() == "writing"
            assert modalid_main(["show", str(GOLDEN)]) == 0
            assert len(temps(tmp_path)) == 2
        finally:
            p.terminate()
            p.wait(timeout=60)
    capsys.readouterr()
    assert list(tmp_path.iterdir()) == []


KILLED_MID_COMMIT = textwrap.dedent("""
    import os, sys
    from pathlib import Path
    import modalid.outputs as o
    folder = Path(sys.argv[1])
    real = os.replace
    n = {"done": 0}
    def replace(a, b):
        if o.TMP_TAG in str(a) and n["done"] == 1:     # killed between the first and the second rename
            os._exit(9)
        real(a, b)
        n["done"] += o.TMP_TAG in str(a)
    o.os.replace = replace
    with o.OutputSet() as outs:
        outs.add(folder / "a.csv").write_text("new a")
        outs.add(folder / "b.csv").write_text("new b")
""")


def test_a_set_killed_between_its_renames_is_completed_by_the_next_run(tmp_path, capsys):
    (tmp_path / "a.csv").write_text("old a")
    (tmp_path / "b.csv").write_text("old b")
    r = subprocess.run([PY, "-c", KILLED_MID_COMMIT, str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 9, r.stderr
    assert (tmp_path / "a.csv").read_text() == "new a" and (tmp_path / "b.csv").read_text() == "old b"
    assert modalid_main(["show", str(GOLDEN)]) == 0
    capsys.readouterr()
    assert (tmp_path / "a.csv").read_text() == "new a" and (tmp_path / "b.csv").read_text() == "new b"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "b.csv"]


RACER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from modalid.outputs import OutputSet
    folder, tag = Path(sys.argv[1]), sys.argv[2]
    for k in range(40):
        with OutputSet() as outs:
            outs.add(folder / "same.png").write_text(f"{tag} {k}")
            time.sleep(0.001)
            outs.add(folder / "same.csv").write_text(f"{tag} {k}")
""")


def test_concurrent_runs_writing_the_same_set_leave_one_runs_set(tmp_path):
    procs = [subprocess.Popen([PY, "-c", RACER, str(tmp_path), tag], stderr=subprocess.PIPE, text=True)
             for tag in ("A", "B", "C")]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
    assert (tmp_path / "same.png").read_text() == (tmp_path / "same.csv").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["same.csv", "same.png"]


def test_a_crash_while_writing_a_set_removes_every_temp_and_keeps_the_old_files(tmp_path):
    (tmp_path / "a.csv").write_text("old")
    with pytest.raises(ZeroDivisionError):
        with OutputSet() as outs:
            outs.add(tmp_path / "a.csv").write_text("new")
            outs.add(tmp_path / "sub" / "b.csv").write_text("new")
            1 / 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"] and (tmp_path / "a.csv").read_text() == "old"


def test_sigkill_at_any_moment_of_a_large_write_leaves_no_temp_file_and_a_whole_file(lab):
    """``impact predict --grid-step-m 0.001`` (a CSV of about 17 MB) killed at seeded random moments from the start
    to the end of its write: no temporary file is left beside it, and the output is either the previous file or the
    whole new one (docs/safety.rst)."""
    import random
    import time
    out = lab / "g.csv"
    out.write_text("previous\n")
    argv = [PY, "-m", "impact", "predict", str(lab / "r.h5"), "--grid-step-m", "0.001", "-o", str(out)]
    t0 = time.perf_counter()
    subprocess.run(argv, capture_output=True, check=True, timeout=300)      # the whole run, to time the kills
    whole = out.read_text()
    n_rows = whole.count("\n")
    assert n_rows > 50_000 and whole.endswith("\n")
    full = time.perf_counter() - t0
    out.write_text("previous\n")
    rng = random.Random(23)
    outcomes = set()
    for delay in sorted(rng.uniform(0.2, 1.1) * full for _ in range(6)):
        with subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) as p:
            time.sleep(delay)
            p.kill()
            p.wait(timeout=60)
        names = sorted(q.name for q in lab.iterdir())
        assert [n for n in names if n.startswith(".") or TMP_TAG in n or n.endswith(".tmp")] == [], names
        text = out.read_text()
        assert text == "previous\n" or (text.count("\n") == n_rows and text.split("\n", 1)[0] == whole.split("\n", 1)[0]
                                        and text.endswith("\n")), "a partial output"
        outcomes.add("previous" if text == "previous\n" else "whole")
        out.write_text("previous\n")
    assert outcomes, "no kill landed"


def test_a_ctrl_c_between_the_renames_is_delivered_after_them_and_they_are_reported(tmp_path):
    """SIGINT while a set is renamed, with another thread running (BLAS, tqdm): the kernel hands the signal to
    that thread, Python runs its handler in the main thread at once -- it was a KeyboardInterrupt between two
    renames, with both files complete on disk and the session saying none was written.  Now the handlers
    only note it during the renames: it is raised after them, and the session lists both."""
    import subprocess
    import textwrap
    script = tmp_path / "renames.py"
    script.write_text(textwrap.dedent(f"""
        import os, signal, threading
        import modalid.outputs as O
        from modalid import inputs
        import time
        def busy():                                          # a Python thread: the GIL changes hands
            while True:
                sum(range(1000))
        threading.Thread(target=busy, daemon=True).start()
        d = {str(tmp_path / "out")!r}
        os.makedirs(d)
        real = os.replace
        def replace(a, b):
            real(a, b)
            if str(b).startswith(d) and str(b).endswith("a.csv"):
                os.kill(os.getpid(), signal.SIGINT)          # the first of the two renames is done
                time.sleep(0.05)
        O.os.replace = replace
        with inputs.session(named=[d + "/a.csv", d + "/b.csv"]) as s:
            try:
                with O.OutputSet() as outs:
                    for n in ("a.csv", "b.csv"):
                        outs.add(d + "/" + n).write_text("x")
            except KeyboardInterrupt:
                print("interrupted after", sorted(os.path.basename(str(p)) for p in s.written))
                print("on disk", sorted(os.listdir(d)))
    """))
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60, env=env)
    assert out.returncode == 0, out.stderr
    assert "interrupted after ['a.csv', 'b.csv']" in out.stdout, out.stdout + out.stderr
    assert "on disk ['a.csv', 'b.csv']" in out.stdout, out.stdout
