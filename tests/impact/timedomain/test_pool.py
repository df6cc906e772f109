"""The time domain's worker processes die with their parent (SIGKILL, SIGTERM): no orphan is left."""
from __future__ import annotations

import math
import signal
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

psutil = pytest.importorskip("psutil")       # installed with the test extra (dask[distributed])

from tests.support.processes import children_then_kill  # noqa: E402
from impact.timedomain.beam import beam_modal_model  # noqa: E402
from impact.timedomain.pool import run_in_pool  # noqa: E402
from modalid.data import Properties, RacketModel  # noqa: E402
from modalid.model.file import write_model  # noqa: E402
from modalid.stringbed.default import default_stringbed  # noqa: E402

IMPACT = Path(sys.executable).with_name("impact")


@pytest.fixture(scope="module")
def racket_file(tmp_path_factory):
    a, b = 0.175, 0.1346
    props = Properties(name="IS-10 beam", length_m=0.7, face_area_m2=math.pi * a * b, mass_kg=0.241,
                       cg_from_butt_m=0.382, inertia_cg_kg_m2=0.0112, inertia_long_axis_kg_m2=0.00151,
                       head_center_from_butt_m=0.5089, head_semi_axis_long_m=a, head_semi_axis_cross_m=b)
    path = tmp_path_factory.mktemp("pool") / "is10.h5"
    write_model(path, RacketModel(name=props.name, properties=props, stringbed=default_stringbed(),
                                  modal=beam_modal_model(props, 205.0, n_modes=3)))
    return path


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_impact_predict_leaves_no_worker(racket_file, tmp_path, sig):
    cmd = [str(IMPACT), "predict", str(racket_file), "--method", "timedomain", "--grid-step-m", "0.002",
           "-o", str(tmp_path / "p.csv")]
    alive = children_then_kill(cmd, sig)
    assert alive == []
    assert not list(tmp_path.glob(".p.csv.*"))      # no temporary output left beside it


def test_watchdog_alone_ends_the_workers(tmp_path):
    """Where prctl is not available (macOS), the parent watchdog thread still ends the workers."""
    script = tmp_path / "parent.py"
    script.write_text(textwrap.dedent("""
        import time
        import impact.timedomain.pool as pool
        import modalid.workers
        modalid.workers._parent_death_signal = lambda: False      # the portable path only
        pool.run_in_pool(time.sleep, [60, 60], 2)
    """))
    alive = children_then_kill([sys.executable, str(script)], signal.SIGKILL)
    assert alive == []


def _square(x):
    return x * x


def test_run_in_pool_keeps_order_and_reports_each_result():
    seen = []
    out = run_in_pool(_square, list(range(7)), 2, on_result=lambda i, r: seen.append((i, r)))
    assert out == [i * i for i in range(7)]
    assert seen == list(enumerate(out))


@pytest.mark.filterwarnings("ignore::modalid.errors.PhysicsWarning")   # the default string bed: no dynamic law
def test_pool_and_in_process_integration_agree(racket_file):
    from impact.conditions import Conditions
    from impact.points import face_grid
    from impact.racket import load_racket
    from impact.timedomain.predict import integrate_all, setup

    model = load_racket(racket_file)
    batch, info = setup(model, face_grid(model.properties, 0.02), Conditions(ball_speed_m_per_s=10.0))
    a = integrate_all(batch, info["max_steps"], workers=1, chunk=16)
    b = integrate_all(batch, info["max_steps"], workers=2, chunk=16)
    for k in a:
        np.testing.assert_allclose(a[k], b[k], rtol=1e-12, atol=0, err_msg=k)


def test_killing_impact_sweep_leaves_no_dask_worker(racket_file, tmp_path):
    """The local Dask cluster of impact sweep: its worker processes end with the parent too."""
    spec = tmp_path / "spec.toml"
    spec.write_text(f'racket = "{racket_file}"\nmethod = "timedomain"\npoints = 0.002\nchunk_rows = 500\n'
                    '[conditions]\nball_speed_m_per_s = [10.0, 20.0, 30.0, 40.0]\n')
    cmd = [str(IMPACT), "sweep", str(spec), "-o", str(tmp_path / "r.parquet"), "--workers", "1"]
    alive = children_then_kill(cmd, signal.SIGKILL, n_children=2)   # the resource tracker and the worker
    assert alive == []
    assert not (tmp_path / "r.parquet").exists()


def test_a_worker_signalled_as_it_is_forked_never_runs_on_as_the_command(tmp_path):
    """SIGTERM in a worker right after its fork, where the command's handler turns it into an exception (as
    modalid.cliutil's does): the worker must die, not raise before multiprocessing's own guard and run the rest
    of the command a second time.  The fork is patched to signal the new process at once; without the signals
    held across the fork (modalid.workers.signals_held) the script's last line was printed by a worker too."""
    import contextlib
    import os
    import subprocess
    script = tmp_path / "parent.py"
    script.write_text(textwrap.dedent("""
        import os, signal
        from concurrent.futures.process import BrokenProcessPool
        from impact.timedomain.pool import run_in_pool

        class Terminated(Exception):
            pass

        def handler(signum, frame):
            raise Terminated

        signal.signal(signal.SIGTERM, handler)
        real_fork = os.fork

        def fork():
            pid = real_fork()
            if pid == 0:
                os.kill(os.getpid(), signal.SIGTERM)      # the signal lands just after the fork
            return pid
        os.fork = fork

        def command():
            try:
                return run_in_pool(abs, [-1, -2, -3], 2)
            except BrokenProcessPool:                     # the workers died: the command's own error
                return "broken"
            except Terminated:
                return "terminated"

        print("result", command(), flush=True)
        print("the command went on", flush=True)
    """))
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[3])}
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path, start_new_session=True, env=env)
    try:
        out, err = proc.communicate(timeout=120)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == 0, err
    assert out.count("the command went on") == 1, out      # once: no worker came back as the command
    assert "result broken" in out, out


def _ctrl_c_to_self(x):
    import os
    import signal
    os.kill(os.getpid(), signal.SIGINT)
    return -x


def test_workers_ignore_ctrl_c_when_the_command_does():
    """A command that ignores SIGINT (started in the background by a script) runs on through a Ctrl-C to its
    process group: its workers ignore it too (they took the default, died, and left the pool broken or hung)."""
    import subprocess
    import os
    code = textwrap.dedent("""
        import signal
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        from impact.timedomain.pool import run_in_pool
        from tests.impact.timedomain.test_pool import _ctrl_c_to_self
        print(run_in_pool(_ctrl_c_to_self, [1, 2, 3, 4], 2), flush=True)
    """)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[3])}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env,
                         cwd=Path(__file__).resolve().parents[3])
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[-1, -2, -3, -4]"
