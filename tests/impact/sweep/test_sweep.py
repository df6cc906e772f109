"""impact sweep: on a Dask LocalCluster of two workers, locally, equal to impact whatif + impact predict;
resuming; refusals naming the TOML field."""
from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests.support import whatif_truth as wt  # noqa: E402

from impact.cli import main as impact_main  # noqa: E402
from impact.result import COLUMNS  # noqa: E402
from modalid.data import StringBed  # noqa: E402
from modalid.model.file import write_model  # noqa: E402

distributed = pytest.importorskip("distributed")     # the `sweep` extra is part of `test`

SPEC = """\
racket = "is10.h5"
method = "{method}"
points = "{points}"
chunk_rows = {chunk}

[conditions]
ball_speed_m_per_s = [10.0, 20.0]
racket_speed_m_per_s = [0.0, 20.0]

[[variant]]
name = "stock"
[[variant]]
name = "tape 12"
add_mass = [[0.004, 0.69, 0.0], [0.002, 0.5089, 0.1446], [0.002, 0.5089, -0.1446]]
[[variant]]
name = "restrung"
string_tension_n = 222.4
"""
VARIANTS = {"stock": [], "tape 12": ["--add-mass", "0.004", "0.69", "0", "--add-mass", "0.002", "0.5089", "0.1446",
                                     "--add-mass", "0.002", "0.5089", "-0.1446"],
            "restrung": ["--string-tension-n", "222.4"]}


def _stringbed():
    return StringBed(law="exponential", params={"alpha_n": 98.0, "beta_per_m": 57.7}, e_bg_model="constant",
                     e_bg_intercept=0.83, e_bg_slope_s_per_m=0.0, speed_min_m_per_s=20.0, speed_max_m_per_s=30.0,
                     ball_law="exponential", ball_params={"alpha_n": 139.0, "beta_per_m": 70.0}, source="fit")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    write_model(d / "is10.h5", wt.identified_model("is10").replace(stringbed=_stringbed()))
    return d


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as c:
        yield c


def _spec(folder, name="spec.toml", method="approximate", points="centerline:9", chunk=7, text=None):
    p = folder / name
    p.write_text(text if text is not None else SPEC.format(method=method, points=points, chunk=chunk))
    return p


def _predict_csv(folder, variant, ball, racket, method, tmp):
    """impact whatif (the variant) then impact predict -> DataFrame."""
    model = folder / "is10.h5"
    if VARIANTS[variant]:
        model = tmp / f"{variant}.h5"
        if not model.exists():
            assert impact_main(["whatif", str(folder / "is10.h5"), *VARIANTS[variant], "-o", str(model)]) == 0
    out = tmp / "p.csv"
    assert impact_main(["predict", str(model), "--centerline", "9", "--ball-speed-m-per-s", str(ball),
                        "--racket-speed-m-per-s", str(racket), "--method", method, "-o", str(out)]) == 0
    return pd.read_csv(out, keep_default_na=False, na_values=[""])


def _assert_equal_to_predict(res, folder, tmp, method):
    numeric = [c for c in COLUMNS if c != "flags"]
    for (variant, ball, racket), rows in res.groupby(["variant", "ball_speed_m_per_s", "racket_speed_m_per_s"],
                                                      sort=False):
        ref = _predict_csv(folder, variant, ball, racket, method, tmp)
        assert len(rows) == len(ref) == 9
        for c in numeric:    # the CSV holds 9 significant digits
            np.testing.assert_allclose(rows[c].to_numpy(), ref[c].to_numpy(), rtol=6e-9, atol=1e-300,
                                       err_msg=f"{variant} {ball} {racket} {c}")
        assert rows["flags"].tolist() == ["" if f != f else f for f in ref["flags"].tolist()]


def test_on_a_two_worker_cluster_equal_to_whatif_and_predict(folder, cluster, tmp_path, capsys):
    spec = _spec(folder)
    out = tmp_path / "res.parquet"
    rc = impact_main(["sweep", str(spec), "-o", str(out), "--scheduler", cluster.scheduler_address])
    assert rc == 0, capsys.readouterr().err
    assert "108 row(s) = 3 variant(s) x 4 condition(s) x 9 point(s)" in capsys.readouterr().out
    res = pd.read_parquet(out)
    assert list(res.columns) == ["variant", "ball_speed_m_per_s", "racket_speed_m_per_s", "x_m", "y_m"] + \
        [c for c in COLUMNS[2:] if c not in ("ball_speed_m_per_s", "racket_speed_m_per_s")]
    assert res["variant"].unique().tolist() == ["stock", "tape 12", "restrung"]
    assert not (tmp_path / "res.parquet.chunks").exists()
    _assert_equal_to_predict(res, folder, tmp_path, "approximate")
    # the variants differ where they should: tape lowers the reduced mass's ... raises M_r at the tip
    tip = res[res["x_m"] == res["x_m"].max()]
    assert (tip[tip.variant == "tape 12"]["reduced_mass_kg"].to_numpy() >
            tip[tip.variant == "stock"]["reduced_mass_kg"].to_numpy()).all()


def test_local_cluster_run_equals_the_cluster_run(folder, cluster, tmp_path):
    spec = _spec(folder, "local.toml", chunk=40)
    a, b = tmp_path / "a.parquet", tmp_path / "b.parquet"
    assert impact_main(["sweep", str(spec), "-o", str(a), "--workers", "2"]) == 0          # its own LocalCluster
    assert impact_main(["sweep", str(spec), "-o", str(b), "--scheduler", cluster.scheduler_address]) == 0
    pd.testing.assert_frame_equal(pd.read_parquet(a), pd.read_parquet(b), rtol=1e-13, atol=0)


def test_time_domain_sweep_equals_predict(folder, cluster, tmp_path):
    text = SPEC.format(method="timedomain", points="centerline:9", chunk=20).replace(
        "[0.0, 20.0]", "[20.0]").replace("[10.0, 20.0]", "[10.0]")
    spec = _spec(folder, "td.toml", text=text)
    out = tmp_path / "td.parquet"
    assert impact_main(["sweep", str(spec), "-o", str(out), "--scheduler", cluster.scheduler_address]) == 0
    res = pd.read_parquet(out)
    assert len(res) == 27
    _assert_equal_to_predict(res, folder, tmp_path, "timedomain")


def test_a_rerun_resumes_the_chunks_left(folder, cluster, tmp_path):
    from impact.racket import load_racket
    from impact.sweep.engine import compute_rows, fingerprint, plan_of, run_sweep
    from impact.sweep.spec import read_spec
    from impact.sweep.store import ChunkStore
    from modalid.inputs import sha256_of

    spec = read_spec(_spec(folder, "resume.toml", chunk=10))
    full = tmp_path / "full.parquet"
    with distributed.Client(cluster, set_as_default=False) as client:
        run_sweep(spec, full, client=client)
        # an interrupted run: three chunks written, one half-written temporary file left
        out = tmp_path / "part.parquet"
        base = load_racket(spec.racket)
        plan = plan_of(spec, base.properties)
        store = ChunkStore(out, fingerprint(spec, sha256_of(spec.racket), plan.xy), plan.n_rows, spec.chunk_rows)
        assert store.open() == []
        for i in (0, 3, 10):
            store.write(i, compute_rows(base, plan, *store.rows(i)))
        (store.folder / ".chunk-000004.parquet.123.tmp").write_bytes(b"PAR1 partial")
        store.path(5).write_bytes(b"not a parquet file")          # a damaged chunk is computed again
        res = run_sweep(spec, out, client=client)
    assert res.n_resumed == 3 and res.n_chunks == 11
    assert not store.folder.exists()
    pd.testing.assert_frame_equal(pd.read_parquet(out), pd.read_parquet(full))


def test_chunks_of_another_sweep_are_refused(folder, tmp_path, capsys):
    from impact.sweep.store import ChunkStore
    spec = _spec(folder, "other.toml")
    out = tmp_path / "r.parquet"
    ChunkStore(out, "0" * 64, 108, 7).open()                         # a folder of a different sweep
    assert impact_main(["sweep", str(spec), "-o", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "r.parquet.chunks: holds the chunks of another sweep" in err and "\n" not in err.strip()
    assert not out.exists()


@pytest.mark.parametrize("body, field, problem", [
    ('method = "fast"', "method", "must be one of approximate, timedomain"),
    ('points = 5.0', "points", "millimetres given as metres"),
    ('points = "nowhere.csv"', "points", "no such points file"),
    ('[conditions]\nball_speed_m_per_s = [10.0, -3.0]', "conditions.ball_speed_m_per_s'[1]", "must be > 0"),
    ('[conditions]\nball_sped = [10.0]', "conditions.ball_sped", "unknown condition"),
    ('[conditions]\nracket_speed_m_per_s = [20.0]\ntorque_n_m = [50.0]', "conditions.torque_n_m",
     "replaces the swing model"),
    ('[[variant]]\nname = "a"\nadd_mass = [[0.003, 0.69]]', "variant[0].add_mass[0]", "expected [kg, x_m, y_m]"),
    ('[[variant]]\nname = "a"\n[[variant]]\nname = "a"', "variant[1].name", "used twice"),
    ('[[variant]]\nname = "a"\nadd_mass = [[0.003, 0.9, 0.0]]', "variant 'a' add_mass #1", "off the racket"),
    ('[[variant]]\nname = "a"\nstring_tension_n = 900.0', "variant 'a' --string-tension-n", "factor of 2"),
    ('chunk_rows = 0', "chunk_rows", "must be an integer"),
    ('colour = "red"', "colour", "unknown field"),
])
def test_bad_spec_refused_naming_the_field(folder, tmp_path, capsys, body, field, problem):
    spec = _spec(folder, "bad.toml", text='racket = "is10.h5"\n' + body + "\n")
    rc = impact_main(["sweep", str(spec), "-o", str(tmp_path / "x.parquet"), "--workers", "1"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and field in err and problem in err and "\n" not in err, err
    assert not (tmp_path / "x.parquet").exists() and not (tmp_path / "x.parquet.chunks").exists()


def test_missing_dask_refused_with_the_install_hint(folder, tmp_path, capsys, monkeypatch):
    import builtins
    real = builtins.__import__

    def no_dask(name, *a, **kw):
        if name == "distributed" or name.startswith("distributed."):
            raise ImportError("No module named 'distributed'")
        return real(name, *a, **kw)
    monkeypatch.setattr(builtins, "__import__", no_dask)
    rc = impact_main(["sweep", str(_spec(folder)), "-o", str(tmp_path / "x.parquet")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "pip install 'modalid-impact[sweep]'" in err and "\n" not in err


def test_output_must_be_parquet(folder, tmp_path, capsys):
    assert impact_main(["sweep", str(_spec(folder)), "-o", str(tmp_path / "x.csv")]) == 2
    assert "must end in .parquet" in capsys.readouterr().err


def test_unreachable_scheduler_refused(folder, tmp_path, capsys, monkeypatch):
    import impact.sweep.engine as engine
    monkeypatch.setattr(engine, "CONNECT_TIMEOUT_S", 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rc = impact_main(["sweep", str(_spec(folder)), "-o", str(tmp_path / "x.parquet"),
                          "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "cannot reach a Dask scheduler" in err


def test_on_a_cluster_started_from_the_command_line(folder, cluster, tmp_path):
    """`dask scheduler` + `dask worker` (on the loopback interface), then impact sweep --scheduler: the same rows."""
    import socket
    import subprocess
    import time

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    dask = str(Path(sys.executable).with_name("dask"))
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        procs.append(subprocess.Popen([dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--host",
                                       "127.0.0.1", "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with distributed.Client(address, timeout="60s", set_as_default=False) as c:
            c.wait_for_workers(1, timeout=60)
        spec = _spec(folder, "cli.toml", chunk=30)
        a, b = tmp_path / "cli.parquet", tmp_path / "ref.parquet"
        assert impact_main(["sweep", str(spec), "-o", str(a), "--scheduler", address]) == 0
        assert impact_main(["sweep", str(spec), "-o", str(b), "--scheduler", cluster.scheduler_address]) == 0
        pd.testing.assert_frame_equal(pd.read_parquet(a), pd.read_parquet(b), rtol=1e-13, atol=0)
    finally:
        for p in reversed(procs):
            p.terminate()
        deadline = time.monotonic() + 20
        for p in reversed(procs):
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
