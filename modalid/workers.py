"""Helper processes that die with their parent, and a helper that prepares while the command works.

Two pieces (docs/identification_plots.rst, "How the plots keep up with the fit"):

* :func:`die_with_parent` -- the first thing a forked helper does: it asks the Linux kernel
  for SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``), exits at once if the parent
  is already gone (the race between fork and prctl), and runs a watchdog thread that exits the
  process when its parent changes (the portable fallback where prctl does not exist, e.g. macOS).
  A helper killed so leaves nothing: it never writes a file (it hands its results back through
  a pipe, and the command writes them through :class:`modalid.outputs.OutputSet`).
* :class:`Prepared` -- one helper forked now, which runs ``prepare`` (e.g. imports matplotlib)
  while the command computes on the other core; :meth:`Prepared.run` then hands it the calls,
  which it runs in itself and in forks of itself (one process a call, all prepared), and returns
  their results in order.  The command waits for every helper before it returns
  (:meth:`Prepared.close`, also on an error or an interrupt): none outlives it.  Where fork does
  not exist (Windows) or fails, the calls run in the command's own process, one after the
  other: the same results, later.
"""
from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import gc
import os
import pickle
import signal
import sys
import threading
import time
import traceback
from typing import NamedTuple

PR_SET_PDEATHSIG = 1
WATCHDOG_PERIOD_S = 0.5
#: how long :meth:`Prepared.close` waits for its helper to end before it kills it [s]
END_TIMEOUT_S = 5.0


def _parent_death_signal() -> bool:
    """Ask for SIGKILL when the parent dies (Linux); True when the kernel accepted it."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):      # pragma: no cover - no libc / no prctl
        return False


def _watchdog(parent_pid: int) -> None:
    event = threading.Event()
    while not event.wait(WATCHDOG_PERIOD_S):
        if os.getppid() != parent_pid:
            os._exit(1)


def die_with_parent(parent_pid: int) -> None:
    """In a freshly forked helper: die with the process ``parent_pid`` (module doc)."""
    _parent_death_signal()
    if os.getppid() != parent_pid:          # the parent died before prctl took effect
        os._exit(1)
    threading.Thread(target=_watchdog, args=(parent_pid,), daemon=True, name="parent-watchdog").start()


#: the signals held across the fork of a helper (:class:`Prepared`, :func:`signals_held`)
_HELD = frozenset({signal.SIGINT, signal.SIGTERM})


class Held(NamedTuple):
    """What :func:`signals_held` yields: the signal mask to restore in a new process, and the held signals the
    command ignores (SIG_IGN), which the new process ignores too."""

    mask: frozenset
    ignored: frozenset


@contextlib.contextmanager
def signals_held(sigs=_HELD):
    """Signals (default SIGINT and SIGTERM) held across forks or renames: yields a :class:`Held`.

    Inside, the Python handlers of the signals only note one (they run in the main thread,
    between two bytecodes: an exception there could leave a fork half done, or a set of renames
    half reported), and the signals themselves are blocked in this thread, so that a handler of
    the command's cannot run in a process just forked, before it has its own handlers, and
    carry it back into the command's code (a second command, or a second test session).  A
    forked process sets its handlers and then the yielded mask (:func:`pool_worker_init`).  On
    leaving, the mask and handlers are restored and the noted signals delivered to the
    command's own handlers.  Outside the main thread (where Python cannot set handlers) the
    signals are only blocked in this thread.
    """
    sigs = frozenset(sigs)
    main = threading.current_thread() is threading.main_thread()
    noted = []
    handlers = {}
    if main:
        handlers = {sig: signal.signal(sig, lambda signum, frame: noted.append(signum)) for sig in sigs}
    ignored = frozenset(s for s in sigs if (handlers[s] if main else signal.getsignal(s)) == signal.SIG_IGN)
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    try:
        yield Held(mask, ignored)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        for sig, handler in handlers.items():
            if handler is not None:    # None: a handler not set from Python, which signal() cannot restore
                signal.signal(sig, handler)
    for sig in noted:                  # the command's own handlers, now that the forks are known
        signal.raise_signal(sig)


def pool_worker_init(parent_pid: int, mask=None, ignored=()) -> None:
    """The initializer of a pool's forked worker (:mod:`impact.timedomain.pool`): Ctrl-C and SIGTERM end it
    (the command ends its pool) unless the command ignores them (``ignored``: then so does the worker), the
    signal mask of the command before :func:`signals_held` is restored, and it dies with the command
    (:func:`die_with_parent`)."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN if sig in ignored else signal.SIG_DFL)
    if mask is not None:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    die_with_parent(parent_pid)


def _helper_main(prepare, fds, parent: int, held) -> None:
    """The forked helper of :class:`Prepared`: its own signal handlers before the signals are let in, the
    command's pipe ends closed, dies with the command, serves the calls; never returns."""
    code = 0
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)      # the command handles Ctrl-C, ends its helpers
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
        for down_r, down_w, up_r, up_w in fds:
            os.close(down_w)
            os.close(up_r)
        die_with_parent(parent)
        _serve(prepare, [(down_r, up_w) for down_r, _, _, up_w in fds])
    except BaseException:          # noqa: BLE001 - the command sees a missing answer
        code = 1
    finally:
        os._exit(code)


class WorkerError(RuntimeError):
    """A helper process failed in a way that is not an exception of the call (it died, or its error cannot be
    sent back)."""


def _write(fd: int, data: bytes) -> None:
    """One message: its length (8 bytes) and ``data``."""
    view = memoryview(len(data).to_bytes(8, "little") + data)
    while view:
        view = view[os.write(fd, view):]


def _send(fd: int, obj) -> None:
    _write(fd, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def _recv(fd: int):
    def exactly(n):
        chunks, got = [], 0
        while got < n:
            b = os.read(fd, min(n - got, 1 << 20))
            if not b:
                raise EOFError
            chunks.append(b)
            got += len(b)
        return b"".join(chunks)
    return pickle.loads(exactly(int.from_bytes(exactly(8), "little")))


def _outcome(fn, args):
    """("ok", result, warnings) or ("error", exception, traceback text, warnings), the exception replaced when it
    cannot be pickled; warnings: those the call raised, as (message, category, filename, lineno, module), for
    the command to show (:func:`_reissue`)."""
    import warnings
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")   # every one goes back: the command's own filters decide what is shown
        try:
            out = ("ok", fn(*args))
        except BaseException as exc:      # noqa: BLE001 - every failure goes back to the command
            text = traceback.format_exc()
            try:
                pickle.dumps(exc)
            except Exception:             # noqa: BLE001
                exc = WorkerError(f"{type(exc).__name__}: {exc}")
            out = ("error", exc, text)
    return out + (_said(caught),)


def _module_of(filename):
    """The name of the loaded module whose file is ``filename`` (the module a warning was raised in), or None."""
    for name, mod in list(sys.modules.items()):
        if getattr(mod, "__file__", None) == filename:
            return name
    return None


def _said(caught) -> list:
    """The caught warnings as (message, category, filename, lineno, module) for the command (:func:`_reissue`):
    the warning itself when it can be pickled, else its text as a UserWarning."""
    said = []
    for w in caught:
        message, category = w.message, w.category
        try:
            pickle.loads(pickle.dumps((message, category)))
        except Exception:                 # noqa: BLE001 - a warning the command could not rebuild
            message, category = str(w.message), UserWarning
        said.append((message, category, w.filename, w.lineno, _module_of(w.filename)))
    return said


def _reissue(said) -> None:
    """Raise again in the command the warnings a helper's call raised (:func:`_outcome`), where they were raised:
    in the module's own registry, so that the command's filters and "once per place" apply as they would have."""
    import warnings
    for message, category, filename, lineno, module in said:
        mod = sys.modules.get(module) if module else None
        registry = None if mod is None else mod.__dict__.setdefault("__warningregistry__", {})
        where = {} if module is None else {"module": module}     # module=None would show nothing
        warnings.warn_explicit(message, category, filename, lineno, registry=registry, **where)


def _serve_one(prepared, k: int, down: int, up: int) -> None:
    """Read the calls, run the ``k``-th, send its outcome (or the failure of ``prepare``)."""
    try:
        calls = _recv(down)
    except EOFError:                       # the command ended before it needed the helper
        return
    if prepared[0] == "error":             # e.g. matplotlib missing: the command raises the same error
        _send(up, prepared)
        return
    if k < len(calls):
        out = _outcome(*calls[k])
        if k == 0:                         # prepare's own warnings, once: with the first call's
            out = out[:-1] + (prepared[-1] + out[-1],)
        _send(up, out)


def _serve(prepare, pipes) -> None:
    """The helper's life: prepare, fork one prepared clone a pipe pair beyond the first, each serving its own."""
    # a short life: no cyclic garbage collection, whose passes over every object of the command's heap would
    # copy each of its pages (copy-on-write) and cost more than the little memory it would free
    gc.disable()
    gc.freeze()
    prepared = _outcome(prepare, ())
    me, clones = os.getpid(), []
    for k in range(1, len(pipes)):
        pid = os.fork()
        if pid == 0:                       # a clone: its own pipes only
            try:
                for n, fds in enumerate(pipes):
                    if n != k:
                        for fd in fds:
                            os.close(fd)
                die_with_parent(me)
                _serve_one(prepared, k, *pipes[k])
            finally:
                os._exit(0)
        clones.append(pid)

    def end_clones(signum, frame):         # the command ends its helper: the clones go first, reaped
        for pid in clones:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        for pid in clones:
            with contextlib.suppress(ChildProcessError):
                os.waitpid(pid, 0)
        os._exit(1)
    signal.signal(signal.SIGTERM, end_clones)
    for fds in pipes[1:]:
        for fd in fds:
            os.close(fd)
    try:
        _serve_one(prepared, 0, *pipes[0])
    finally:
        for pid in clones:                 # every clone answered (or the command ended): reap them
            with contextlib.suppress(ChildProcessError):
                os.waitpid(pid, 0)


def _resolve(prepare):
    """``prepare`` itself, or the function named by "package.module:function" (imported when called)."""
    if not isinstance(prepare, str):
        return prepare

    def call():
        import importlib
        module, _, name = prepare.partition(":")
        getattr(importlib.import_module(module), name)()
    return call


class Prepared:
    """A helper process forked now that runs ``prepare()`` while the command goes on (module doc).

    ``prepare``: a function, or "package.module:function" (imported in the helper only: the fork does not wait
    for the import).  ``processes``: how many calls :meth:`run` may run at once (the helper forks the others,
    prepared, as soon as it is).  Use as a context manager; :meth:`run` at most once.
    """

    def __init__(self, prepare, processes: int = 1):
        prepare = self._prepare = _resolve(prepare)
        self.processes = max(1, int(processes))
        self._pid, self._answered = None, False
        if (not hasattr(os, "fork") or os.environ.get("MODALID_NO_HELPERS", "0") not in ("", "0")
                or threading.current_thread() is not threading.main_thread()):
            return
        fds = [(*os.pipe(), *os.pipe()) for _ in range(self.processes)]    # (down_r, down_w, up_r, up_w)
        parent = os.getpid()
        # Ctrl-C and SIGTERM across the fork (signals_held): no exception can leave the fork half done -- the
        # helper unknown -- and no handler of the command's can run in the new process before it is a helper;
        # noted signals are delivered once the helper is known, and end it
        try:
            with signals_held() as held:
                try:
                    pid = os.fork()
                except OSError:                # no process left: the calls run here
                    pid = None
                    for group in fds:
                        for fd in group:
                            os.close(fd)
                if pid == 0:                   # the helper: never returns into the command
                    _helper_main(prepare, fds, parent, held.mask)
                if pid is not None:
                    for down_r, _, _, up_w in fds:
                        os.close(down_r)
                        os.close(up_w)
                    self._pid = pid
                    self._down = [g[1] for g in fds]
                    self._up = [g[2] for g in fds]
        except BaseException:
            self.close()
            raise

    @property
    def forked(self) -> bool:
        """True when helper processes run the calls (False: they run in this process)."""
        return self._pid is not None

    def run(self, calls, while_waiting=None, on_result=None) -> list:
        """The results of ``[fn(*args) for fn, args in calls]``, at most :attr:`processes` calls, each run by a
        helper process, all at once.

        ``while_waiting()`` runs in this process meanwhile; ``on_result(k, result)`` as each result arrives
        (in the order they finish).  An exception of a call is raised here.  Returns the list of results in
        the order of ``calls``, and the value of ``while_waiting`` appended when given.
        """
        calls = [(fn, tuple(args)) for fn, args in calls]
        if len(calls) > self.processes:
            raise ValueError(f"{len(calls)} calls for {self.processes} helper process(es)")
        if not self.forked:                # one after the other, here: while_waiting first, as it would start
            extra = [while_waiting()] if while_waiting is not None else []
            self._prepare()
            results = []
            for k, (fn, args) in enumerate(calls):
                results.append(fn(*args))
                if on_result is not None:
                    on_result(k, results[-1])
            return results + extra
        try:
            message = pickle.dumps(calls, protocol=pickle.HIGHEST_PROTOCOL)   # once: the calls share their data
            for fd in self._down:
                _write(fd, message)
        except OSError:
            self.close()
            raise WorkerError("a helper process of the command ended early") from None
        try:
            extra = [while_waiting()] if while_waiting is not None else []
            results = self._collect(len(calls), on_result)
        except BaseException:
            self.close()
            raise
        self._answered = True              # the helpers end by themselves now: close() waits for them
        return results + extra

    def _collect(self, n: int, on_result) -> list:
        import select
        results, waiting = [None] * n, dict(zip(self._up[:n], range(n)))
        while waiting:
            ready, _, _ = select.select(list(waiting), [], [])
            for fd in ready:
                k = waiting.pop(fd)
                try:
                    o = _recv(fd)
                except EOFError:
                    raise WorkerError("a helper process of the command ended before it answered") from None
                _reissue(o[-1])
                if o[0] == "error":
                    if o[2] and hasattr(o[1], "add_note"):
                        o[1].add_note("in a helper process:\n" + o[2])
                    raise o[1]
                results[k] = o[1]
                if on_result is not None:
                    on_result(k, o[1])
        return results

    def close(self) -> None:
        """End the helper and its clones, and reap it (which reaps them).

        After :meth:`run` answered, the helpers are ending by themselves and this waits for them; before,
        or after an error, the helper gets SIGTERM, kills and reaps its clones, and exits (SIGKILL if it
        has not within :data:`END_TIMEOUT_S`).  When this returns no helper process is left.
        """
        if self._pid is None:
            return
        pid, fds = self._pid, self._down + self._up
        self._down, self._up = [], []
        for fd in fds:
            with contextlib.suppress(OSError):
                os.close(fd)
        try:
            if not self._answered:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGTERM)
            deadline = time.monotonic() + END_TIMEOUT_S
            while time.monotonic() < deadline:
                done, _ = os.waitpid(pid, os.WNOHANG)
                if done:
                    return
                time.sleep(0.002)
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)           # its clones die with it (die_with_parent)
            os.waitpid(pid, 0)
        except BaseException:              # a second Ctrl-C while waiting: the helper is still ended and reaped
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
            with contextlib.suppress(ChildProcessError):
                os.waitpid(pid, 0)
            raise
        finally:
            self._pid = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
