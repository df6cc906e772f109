"""The helper of ``modalid fit --plots`` (modalid.workers.Prepared): the calls' results in order, their errors
raised in the command, and no process or temporary file left behind, even when the command is killed."""
from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tests.support.processes import children_then_kill

from modalid.errors import InputError
from modalid.workers import Prepared, WorkerError

psutil = pytest.importorskip("psutil")       # installed with the test extra (dask[distributed])

MODALID = Path(sys.executable).with_name("modalid")
fork_only = pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork: the calls run in the command")


def _pid_and_parent(_):
    return os.getpid(), os.getppid()


def _refuse(place):
    raise InputError("cannot be read", place=place)


def _no_matplotlib():
    raise ImportError("No module named 'nothing_here'")


def _children():
    return [c for c in psutil.Process().children(recursive=True) if c.status() != psutil.STATUS_ZOMBIE]


@fork_only
def test_calls_run_in_parallel_processes_in_order_and_none_is_left():
    before = {c.pid for c in _children()}
    seen = []
    with Prepared(lambda: None, processes=4) as helper:
        assert helper.forked
        out = helper.run([(pow, (2, 10)), (_pid_and_parent, (0,)), (_pid_and_parent, (1,)), (divmod, (7, 2))],
                         while_waiting=os.getpid, on_result=lambda k, r: seen.append(k))
    assert out[0] == 1024 and out[3] == (3, 1) and out[4] == os.getpid()        # while_waiting: this process
    (p1, pp1), (p2, pp2) = out[1], out[2]
    assert len({os.getpid(), p1, p2}) == 3                 # each call in its own process
    assert pp1 != os.getpid() and pp2 != os.getpid()       # forks of the helper, not of the command
    assert sorted(seen) == [0, 1, 2, 3]                    # every result handed over as it came
    assert {c.pid for c in _children()} == before          # every helper reaped


def test_without_fork_the_calls_run_here_with_the_same_results(monkeypatch):
    monkeypatch.setenv("MODALID_NO_HELPERS", "1")
    calls = [(pow, (3, 4)), (divmod, (9, 4))]
    with Prepared(lambda: None, processes=2) as helper:
        assert not helper.forked
        assert helper.run(calls, while_waiting=lambda: "here") == [81, (2, 1), "here"]


@pytest.mark.parametrize("helpers", ["1", ""])
def test_an_error_of_a_call_or_of_prepare_is_raised_in_the_command(monkeypatch, helpers):
    monkeypatch.setenv("MODALID_NO_HELPERS", helpers)
    with Prepared(lambda: None, processes=2) as helper:
        with pytest.raises(InputError, match="cannot be read") as info:
            helper.run([(pow, (2, 2)), (_refuse, ("row 3",))])
    assert info.value.place == "row 3"
    with Prepared(_no_matplotlib) as helper:
        with pytest.raises(ImportError, match="nothing_here"):
            helper.run([(pow, (2, 2))])


@fork_only
def test_a_helper_never_used_is_ended_and_reaped():
    before = {c.pid for c in _children()}
    with Prepared("time:time") as helper:                 # a prepare named "module:function"
        assert helper.forked
    assert {c.pid for c in _children()} == before


@fork_only
@pytest.mark.parametrize("how", ["kill", "kill, another thread", "handler at once"])
def test_a_ctrl_c_during_the_fork_ends_and_reaps_the_helper(monkeypatch, how):
    """A Ctrl-C that arrives during the fork is noted, and delivered once the helper is known: the helper is
    ended and reaped, its pipes closed, the signals unblocked again -- also when another thread of the
    process (a test runner's, a progress bar's) takes the signal, so that Python's handler runs in the main
    thread right after the fork ("handler at once": what that looks like, made certain; seen in CI, where the
    signals were left blocked and the helper unknown)."""
    import threading

    import modalid.workers as w
    real_fork = os.fork

    def fork():
        pid = real_fork()
        if pid and how == "handler at once":
            signal.getsignal(signal.SIGINT)(signal.SIGINT, None)
        elif pid:
            os.kill(os.getpid(), signal.SIGINT)
        return pid
    stop = threading.Event()
    if how == "kill, another thread":
        threading.Thread(target=stop.wait, daemon=True).start()
    before = {c.pid for c in psutil.Process().children(recursive=True)}
    fds_before = set(os.listdir("/proc/self/fd"))
    monkeypatch.setattr(w.os, "fork", fork)
    try:
        with pytest.raises(KeyboardInterrupt):
            with Prepared("time:time", processes=2):
                pytest.fail("the block ran")
    finally:
        monkeypatch.setattr(w.os, "fork", real_fork)
        stop.set()
    assert not {signal.SIGINT, signal.SIGTERM} & signal.pthread_sigmask(signal.SIG_BLOCK, [])
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert {c.pid for c in psutil.Process().children(recursive=True)} <= before     # none left, not a zombie
    assert set(os.listdir("/proc/self/fd")) <= fds_before


def test_helpers_are_off_only_when_the_variable_asks(monkeypatch):
    for value, forked in (("1", False), ("yes", False), ("0", True), ("", True)):
        monkeypatch.setenv("MODALID_NO_HELPERS", value)
        with Prepared("time:time") as helper:
            assert helper.forked is (forked and hasattr(os, "fork")), value


def _kill_with_helpers(script, sig, n, tmp_path):
    """Run ``script``, wait for ``n`` helper processes (the helper and its forks), send ``sig``; return the
    helpers alive 5 s later."""
    path = tmp_path / "parent.py"
    path.write_text(textwrap.dedent(script))
    return children_then_kill([sys.executable, str(path)], sig, n, cwd=tmp_path)


SLEEPERS = """
    import time
    {patch}
    from modalid.workers import Prepared
    with Prepared(lambda: None, processes=2) as helper:
        helper.run([(time.sleep, (60,)), (time.sleep, (60,))])
"""


@fork_only
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_the_command_ends_the_helper_and_its_forks(tmp_path, sig):
    assert _kill_with_helpers(SLEEPERS.format(patch=""), sig, 2, tmp_path) == []


@fork_only
def test_the_watchdog_alone_ends_them_where_prctl_does_not_exist(tmp_path):
    patch = "import modalid.workers; modalid.workers._parent_death_signal = lambda: False"
    assert _kill_with_helpers(SLEEPERS.format(patch=patch), signal.SIGKILL, 2, tmp_path) == []


@fork_only
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_fit_plots_during_the_fit_leaves_no_helper_and_no_file(tmp_path, sig):
    from modalid.io.frf_set import write_frf_set
    from tests.modalid.identify.test_pipeline import racket_truth
    frf = write_frf_set(tmp_path / "frf.h5", racket_truth()[0])   # the racket FRF set of the fit's tests
    out = tmp_path / "out"
    script = f"""
        import sys
        from modalid.cli import main
        sys.argv = ["modalid", "fit", {str(frf)!r}, "--band-hz", "60", "1000", "--max-order", "400",
                    "--plots", {str(out / "plots")!r}, "-o", {str(out / "m.h5")!r}]
        sys.exit(main())
    """
    assert _kill_with_helpers(script, sig, 1, tmp_path) == []
    assert not out.exists() or not any(out.rglob("*"))            # no plot, no model, no temporary file
    leftovers = [p for p in tmp_path.rglob(".*")]
    assert leftovers == []


def test_more_calls_than_processes_is_refused():
    with Prepared(lambda: None) as helper:
        with pytest.raises(ValueError, match="2 calls for 1"):
            helper.run([(pow, (2, 2)), (pow, (2, 3))])


@fork_only
def test_a_dead_helper_is_an_error_not_a_hang(monkeypatch):
    with Prepared(lambda: None) as helper:
        os.kill(helper._pid, signal.SIGKILL)
        with pytest.raises(WorkerError, match="helper process"):
            helper.run([(pow, (2, 2))])


def _images(folder):
    """{file name: pixels (PNG) or text (HTML)} of a plot folder."""
    import numpy as np
    from PIL import Image
    out = {}
    for p in sorted(Path(folder).iterdir()):
        out[p.name] = np.asarray(Image.open(p)) if p.suffix == ".png" else p.read_text(encoding="utf-8")
    return out


def _same_plots(a, b):
    import numpy as np
    ia, ib = _images(a), _images(b)
    assert sorted(ia) == sorted(ib)
    for name in ia:                    # the same drawing code on the same data: the same pixels, the same pages
        if name.endswith(".png"):
            assert ia[name].shape == ib[name].shape and np.array_equal(ia[name], ib[name]), name
        else:
            assert ia[name] == ib[name], name


@fork_only
def test_fit_plots_drawn_by_the_helpers_are_those_drawn_in_the_command(tmp_path, monkeypatch, capsys):
    from modalid.cli import main
    from modalid.io.frf_set import write_frf_set
    from tests.modalid.identify.test_pipeline import racket_truth
    frf = write_frf_set(tmp_path / "frf.h5", racket_truth()[0])
    argv = ["fit", str(frf), "--band-hz", "60", "1000", "--max-order", "30"]
    assert main(argv + ["--plots", str(tmp_path / "a"), "-o", str(tmp_path / "a.h5")]) == 0
    monkeypatch.setenv("MODALID_NO_HELPERS", "1")
    assert main(argv + ["--plots", str(tmp_path / "b"), "-o", str(tmp_path / "b.h5")]) == 0
    capsys.readouterr()
    _same_plots(tmp_path / "a", tmp_path / "b")
    assert {p.name for p in (tmp_path / "a").iterdir()} >= {"frf_fit.png", "mode_shapes.png", "stabilization.png",
                                                            "auto_mac.png"}


@fork_only
def test_stringbed_plots_drawn_by_the_helpers_are_those_drawn_in_the_command(tmp_path, monkeypatch, capsys):
    from modalid.cli import main
    data = Path(__file__).resolve().parents[2] / "sample_data" / "is10"
    argv = ["stringbed", str(data / "cor_tests.csv"), "--static", str(data / "static_tests.csv")]
    assert main(argv + ["--plots", str(tmp_path / "a"), "-o", str(tmp_path / "a.h5")]) == 0
    monkeypatch.setenv("MODALID_NO_HELPERS", "1")
    assert main(argv + ["--plots", str(tmp_path / "b"), "-o", str(tmp_path / "b.h5")]) == 0
    capsys.readouterr()
    _same_plots(tmp_path / "a", tmp_path / "b")
    assert len(list((tmp_path / "a").iterdir())) == 4


@fork_only
def test_a_helper_ended_as_it_starts_never_runs_on_as_the_command(tmp_path):
    """SIGTERM right after the fork (a command refused at once): the helper dies, it never returns into the
    command's code (which would run the rest of the command, or of a test session, a second time)."""
    script = tmp_path / "parent.py"
    script.write_text(textwrap.dedent("""
        import signal, sys, time
        from modalid.workers import Prepared

        class Terminated(Exception):
            pass

        def handler(signum, frame):          # as modalid.cliutil's: SIGTERM becomes an exception
            raise Terminated

        signal.signal(signal.SIGTERM, handler)

        def command():                       # as modalid.cliutil.run_cli: a Terminated is a clean exit
            try:
                with Prepared(lambda: time.sleep(1), processes=2):
                    pass                     # closed at once: SIGTERM to a helper just forked
            except Terminated:
                return 143
            return 0

        for _ in range(200):
            command()
        print("the command went on", flush=True)
    """))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=tmp_path, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=120)
    finally:                                 # a helper that came back as the command would still run: end all
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == 0, err
    assert out.count("the command went on") == 1          # once: no helper came back as the command


def test_the_blas_threads_are_limited_only_before_numpy_loads_and_a_users_choice_is_kept(tmp_path):
    from modalid.identify.threads import START_VARIABLES, limit_at_start
    assert limit_at_start(1) is False                      # numpy is loaded in this process: nothing changes
    code = ("import os, sys; from modalid.identify.threads import limit_at_start, START_VARIABLES; "
            "print(limit_at_start(1), 'numpy' in sys.modules, [os.environ.get(v) for v in START_VARIABLES])")
    env = {k: v for k, v in os.environ.items() if k not in START_VARIABLES}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert r.stdout.split(None, 2)[:2] == ["True", "False"] and r.stdout.count("'1'") == len(START_VARIABLES)
    env["OPENBLAS_NUM_THREADS"] = "2"                      # the user's setting stays
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert "'2'" in r.stdout


def _warn_and_return(x):
    import warnings

    from modalid.errors import PhysicsWarning
    warnings.warn(f"plot {x}: a curve is clipped", PhysicsWarning)
    return x * 2


@pytest.mark.parametrize("helpers", ["1", "0"])
def test_warnings_raised_in_a_helper_are_shown_by_the_command(monkeypatch, helpers):
    """A warning raised while a helper draws reaches the command, where the command's filters and collector
    show it -- the same warnings as when the calls run in the command itself (MODALID_NO_HELPERS=1)."""
    import warnings

    from modalid.errors import PhysicsWarning
    monkeypatch.setenv("MODALID_NO_HELPERS", "0" if helpers == "1" else "1")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with Prepared(lambda: None, processes=2) as helper:
            assert helper.forked == (helpers == "1" and hasattr(os, "fork"))
            assert helper.run([(_warn_and_return, (1,)), (_warn_and_return, (2,))]) == [2, 4]
    said = sorted(str(w.message) for w in caught if issubclass(w.category, PhysicsWarning))
    assert said == ["plot 1: a curve is clipped", "plot 2: a curve is clipped"]
    assert all(w.filename.endswith("test_workers.py") for w in caught if issubclass(w.category, PhysicsWarning))


class CodedWarning(UserWarning):
    """A warning class whose constructor takes more than the text."""

    def __init__(self, text, code):
        super().__init__(text)
        self.code = code

    def __reduce__(self):
        return (CodedWarning, (str(self), self.code))


def _warn_coded(x):
    import warnings
    warnings.warn(CodedWarning(f"coded {x}", 7))
    for _ in range(3):                       # one place, three times: shown once under "default"
        warnings.warn("the same words", UserWarning)
    return x


def _prepare_warns():
    import warnings
    warnings.warn("prepared with a warning", UserWarning)


@pytest.mark.parametrize("helpers", ["1", "0"])
def test_helper_warnings_keep_their_class_place_and_once_per_place(monkeypatch, helpers):
    """A warning object of its own class comes back as itself; prepare's warnings once; repeats at one place
    shown once under the "default" filter, as in the command."""
    import warnings
    monkeypatch.setenv("MODALID_NO_HELPERS", "0" if helpers == "1" else "1")
    with warnings.catch_warnings(record=True) as caught:
        warnings.resetwarnings()
        warnings.simplefilter("default")
        with Prepared(_prepare_warns, processes=2) as helper:
            assert helper.run([(_warn_coded, (1,)), (_warn_coded, (2,))]) == [1, 2]
    texts = sorted(str(w.message) for w in caught)
    assert texts == ["coded 1", "coded 2", "prepared with a warning", "the same words"], texts
    coded = [w for w in caught if w.category is CodedWarning]
    assert all(w.message.code == 7 for w in coded)
