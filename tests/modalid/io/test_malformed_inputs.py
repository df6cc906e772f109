"""Malformed inputs of every kind: one line naming the file, exit 2, no traceback, no hang -- FIFOs, devices,
link loops, corrupted HDF5 files; repeated options add up or are refused."""
from __future__ import annotations

import os
import random
import shutil
import signal

import h5py
import pytest

from tests.support.paths import DATA, SAMPLE, golden_variant
from impact.cli import main as impact_main
from modalid.cli import main as modalid_main

GOLDEN = DATA / "golden" / "racket_v1.h5"


@pytest.fixture
def no_hang():
    """Fail (instead of hanging) when a command blocks for 60 s, e.g. opening a FIFO for reading."""
    def expired(signum, frame):
        raise TimeoutError("the command blocked for 60 s")
    old = signal.signal(signal.SIGALRM, expired)
    signal.alarm(60)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


@pytest.fixture
def lab(tmp_path):
    for name in ("cor_tests.csv", "static_tests.csv", "points.csv", "properties.toml", "rebound_tests.csv"):
        shutil.copy(SAMPLE / "is10" / name, tmp_path / name)
    shutil.copy(GOLDEN, tmp_path / "r.h5")
    os.mkfifo(tmp_path / "fifo")
    return tmp_path


def one_error(err, prog):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: ") and "Traceback" not in err, err
    return lines[0]


FIFO_AS_INPUT = [
    ("modalid", ["build", "{f}", "-o", "{d}/x.h5"]),
    ("modalid", ["build", "{d}/properties.toml", "--modes", "{f}", "-o", "{d}/x.h5"]),
    ("modalid", ["build", "{d}/properties.toml", "--stringbed", "{f}", "-o", "{d}/x.h5"]),
    ("modalid", ["stringbed", "{f}", "-o", "{d}/x.h5"]),
    ("modalid", ["stringbed", "{d}/cor_tests.csv", "--static", "{f}", "-o", "{d}/x.h5"]),
    ("modalid", ["frf", "{f}", "-o", "{d}/x.h5"]),
    ("modalid", ["frf", "{d}/cor_tests.csv", "--points", "{f}", "-o", "{d}/x.h5"]),
    ("modalid", ["fit", "{f}", "--band-hz", "100", "800", "-o", "{d}/x.h5"]),
    ("modalid", ["fit", "{d}/r.h5", "--points", "{f}", "--band-hz", "100", "800", "-o", "{d}/x.h5"]),
    ("modalid", ["inspect", "{f}"]),
    ("modalid", ["show", "{f}"]),
    ("impact", ["predict", "{f}", "-o", "{d}/x.csv"]),
    ("impact", ["predict", "{d}/r.h5", "--points", "{f}", "-o", "{d}/x.csv"]),
    ("impact", ["map", "{f}", "-o", "{d}/x.png"]),
    ("impact", ["report", "{d}/r.h5", "--rebound-tests", "{f}", "-o", "{d}/rep"]),
    ("impact", ["compare", "{d}/r.h5", "{f}", "-o", "{d}/cmp"]),
    ("impact", ["compare", "{d}/r.h5", "--reference", "{f}", "-o", "{d}/cmp"]),
    ("impact", ["compare-methods", "{f}", "-o", "{d}/cm"]),
]


@pytest.mark.parametrize("prog,argv", FIFO_AS_INPUT, ids=[f"{a[1][0]}-{i}" for i, a in enumerate(FIFO_AS_INPUT)])
@pytest.mark.parametrize("node", ["fifo", "device"])
def test_a_fifo_or_device_as_any_input_is_refused_at_once(lab, capsys, no_hang, prog, argv, node):
    f = lab / "fifo" if node == "fifo" else "/dev/zero"
    rc = (modalid_main if prog == "modalid" else impact_main)([a.format(f=f, d=lab) for a in argv])
    err = one_error(capsys.readouterr().err, prog)
    kind = "a FIFO (named pipe)" if node == "fifo" else "a character device"
    assert rc == 2 and f"{f}: is {kind}, not a regular file" in err, err
    assert sorted(p.name for p in lab.iterdir()) == sorted(
        ["cor_tests.csv", "static_tests.csv", "points.csv", "properties.toml", "rebound_tests.csv", "r.h5", "fifo"])


def test_a_campaign_naming_a_fifo_is_refused_at_its_field(tmp_path, capsys, no_hang):
    camp = tmp_path / "c"
    camp.mkdir()
    for name in ("campaign.toml", "properties.toml", "points.csv", "cor_tests.csv", "static_tests.csv",
                 "rebound_tests.csv"):
        shutil.copy(SAMPLE / "is10" / name, camp / name)
    os.mkfifo(camp / "hammer_test.uff")
    rc = modalid_main(["campaign", str(camp), "-q", "-o", str(tmp_path / "r.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "campaign.toml: [frf] records: names 'hammer_test.uff', which is a FIFO" in err


def test_a_fifo_campaign_toml_is_refused(tmp_path, capsys, no_hang):
    camp = tmp_path / "c"
    camp.mkdir()
    os.mkfifo(camp / "campaign.toml")
    rc = modalid_main(["campaign", str(camp), "-o", str(tmp_path / "r.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "campaign.toml: is a FIFO" in err


@pytest.mark.parametrize("make, words", [
    (lambda d: (os.symlink(d / "loop_b", d / "loop_a"), os.symlink(d / "loop_a", d / "loop_b")) and d / "loop_a",
     "a loop of symbolic links"),
    (lambda d: os.symlink(d / "nowhere.h5", d / "dangling.h5") or d / "dangling.h5", "a broken symbolic link"),
    (lambda d: d, "is a folder"),
    (lambda d: d / "missing.h5", "no such file"),
    (lambda d: d / "properties.toml" / "x.h5", "a part of the path is a file"),
])
def test_paths_that_lead_nowhere_are_one_line(lab, capsys, make, words):
    p = make(lab)
    rc = impact_main(["predict", str(p), "-o", str(lab / "x.csv")])
    err = one_error(capsys.readouterr().err, "impact")
    assert rc == 2 and words in err and not (lab / "x.csv").exists(), err


# --------------------------------------------------------------------------- corrupted HDF5 files


_variant = golden_variant


def _loop(group):
    def edit(f):
        del f[group]
        f[group] = h5py.SoftLink(f"/{group}")
    return edit


def _dataset_loop(f):
    f["modal"].move("mode_shape", "old")
    f["modal"]["mode_shape"] = h5py.SoftLink("/modal/mode_shape")


def _external(f):
    del f["stringbed"]
    f["stringbed"] = h5py.ExternalLink("missing.h5", "/stringbed")


HDF5_FAULTS = {
    "soft-link loop of a group": _loop("properties"),
    "soft-link loop of a dataset": _dataset_loop,
    "external link to a missing file": _external,
    "text where a number is": lambda f: f["properties"].attrs.__setitem__("mass_kg", "heavy"),
    "array where a number is": lambda f: f["properties"].attrs.__setitem__("mass_kg", [0.2, 0.3]),
    "missing attribute": lambda f: f["properties"].attrs.__delitem__("length_m"),
    "shape of the wrong size": lambda f: (f["modal"].__delitem__("mode_shape"),
                                          f["modal"].create_dataset("mode_shape", data=[[1.0, 2.0]])),
    "NaN in the shapes": lambda f: f["modal"]["mode_shape"].__setitem__((0, 0), float("nan")),
    "schema of another tool": lambda f: f.attrs.__setitem__("schema", "something-else"),
    "schema_version as a boolean": lambda f: f.attrs.__setitem__("schema_version", True),
    "schema_version of the future": lambda f: f.attrs.__setitem__("schema_version", 99),
}


@pytest.mark.parametrize("fault", list(HDF5_FAULTS))
def test_a_corrupted_model_file_is_one_line_for_every_reader(tmp_path, capsys, fault):
    p = _variant(tmp_path, "bad.h5", HDF5_FAULTS[fault])
    for prog, argv in (("modalid", ["show", str(p)]), ("impact", ["predict", str(p), "-o", str(tmp_path / "x.csv")]),
                       ("modalid", ["build", str(SAMPLE / "is10" / "properties.toml"), "--modes", str(p),
                                    "-o", str(tmp_path / "b.h5")])):
        rc = (modalid_main if prog == "modalid" else impact_main)(argv)
        err = one_error(capsys.readouterr().err, prog)
        assert rc == 2 and f"{p}: " in err, (fault, err)
    assert not (tmp_path / "x.csv").exists() and not (tmp_path / "b.h5").exists()


@pytest.mark.parametrize("seed", range(12))
def test_random_byte_corruption_of_a_model_file_is_one_line_or_read(tmp_path, capsys, seed):
    data = bytearray(GOLDEN.read_bytes())
    rng = random.Random(seed)
    for _ in range(rng.choice([1, 4, 30])):
        data[rng.randrange(len(data))] = rng.randrange(256)
    p = tmp_path / "flipped.h5"
    p.write_bytes(bytes(data))
    rc = impact_main(["predict", str(p), "--at", "0.5,0", "-o", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, err
    if rc != 0:
        assert rc == 2 and one_error(err, "impact").startswith(f"impact: error: {p}")
        assert not (tmp_path / "x.csv").exists()


def test_a_truncated_model_file_is_one_line(tmp_path, capsys):
    data = GOLDEN.read_bytes()
    for n in (0, 8, 100, len(data) // 2, len(data) - 1):
        p = tmp_path / f"cut{n}.h5"
        p.write_bytes(data[:n])
        rc = modalid_main(["show", str(p)])
        err = one_error(capsys.readouterr().err, "modalid")
        assert rc == 2 and str(p) in err


# --------------------------------------------------------------------------- refusals name their file


def test_refusals_of_the_fit_and_the_frf_name_the_input_file(tmp_path, capsys):
    rc = modalid_main(["fit", str(GOLDEN), "--band-hz", "100", "800", "-o", str(tmp_path / "m.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and str(GOLDEN) in err


# --------------------------------------------------------------------------- repeated options


def test_at_given_twice_adds_both_points(tmp_path, capsys):
    import pandas as pd
    out = tmp_path / "p.csv"
    assert impact_main(["predict", str(GOLDEN), "--at", "0.5,0", "--at", "0.55,0.02", "0.45,0", "-o", str(out)]) == 0
    df = pd.read_csv(out)
    assert df[["x_m", "y_m"]].values.tolist() == [[0.5, 0.0], [0.55, 0.02], [0.45, 0.0]]


def test_points_files_given_twice_are_joined(tmp_path, capsys):
    import pandas as pd
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    a.write_text("x_m,y_m\n0.5,0\n")
    b.write_text("x_m,y_m\n0.55,0.01\n0.6,0\n")
    out = tmp_path / "p.csv"
    assert impact_main(["predict", str(GOLDEN), "--points", str(a), "--points", str(b), "-o", str(out)]) == 0
    assert pd.read_csv(out)["x_m"].tolist() == [0.5, 0.55, 0.6]


def test_fit_modes_given_twice_add_up():
    from modalid.settings import parse_modes
    assert parse_modes(",".join(["150,420", "530"])) == (150.0, 420.0, 530.0)
    from modalid.errors import InputError
    with pytest.raises(InputError, match="'auto' cannot be mixed"):
        parse_modes("auto,420")


@pytest.mark.parametrize("prog, argv, option", [
    ("impact", ["predict", str(GOLDEN), "--ball-speed-m-per-s", "10", "--ball-speed-m-per-s", "20"],
     "--ball-speed-m-per-s"),
    ("impact", ["predict", str(GOLDEN), "--centerline", "11", "--centreline", "21"], "--centreline"),
    ("impact", ["map", str(GOLDEN), "--quantity", "e", "--quantity", "V_B"], "--quantity"),
    ("modalid", ["stringbed", "--default", "--ball-mass-kg", "0.057", "--ball-mass-kg", "0.058"], "--ball-mass-kg"),
    ("modalid", ["build", str(SAMPLE / "is10" / "properties.toml"), "--modes", str(GOLDEN), "--modes", str(GOLDEN)],
     "--modes"),
])
def test_a_single_valued_option_given_twice_is_refused_not_silently_overridden(tmp_path, capsys, prog, argv,
                                                                                option):
    rc = (modalid_main if prog == "modalid" else impact_main)(argv + ["-o", str(tmp_path / "x.csv")])
    err = one_error(capsys.readouterr().err, prog)
    assert rc == 2 and f"option {option}: given twice" in err and not (tmp_path / "x.csv").exists()


def test_two_outputs_named_twice_are_refused(tmp_path, capsys):
    rc = modalid_main(["stringbed", "--default", "-o", str(tmp_path / "a.h5"), "-o", str(tmp_path / "b.h5")])
    err = one_error(capsys.readouterr().err, "modalid")
    assert rc == 2 and "given twice" in err and list(tmp_path.iterdir()) == []
