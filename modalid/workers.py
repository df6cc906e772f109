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

import ctypes
import ctypes.util
import gc
import os
import pickle
import signal
import sys
import threading
import traceback

PR_SET_PDEATHSIG = 1
WATCHDOG_PERIOD_S = 0.5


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


class WorkerError(RuntimeError):
    """A helper process failed in a way that is not an exception of the call (it died, or its error cannot be
    sent back)."""


def _send(fd: int, obj) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(len(data).to_bytes(8, "little") + data)
    while view:
        view = view[os.write(fd, view):]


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
    """("ok", result) or ("error", exception, traceback text), the exception replaced when it cannot be pickled."""
    try:
        return ("ok", fn(*args))
    except BaseException as exc:          # noqa: BLE001 - every failure goes back to the command
        text = traceback.format_exc()
        try:
            pickle.dumps(exc)
        except Exception:                 # noqa: BLE001
            exc = WorkerError(f"{type(exc).__name__}: {exc}")
        return ("error", exc, text)


def _serve(prepare, down: int, up: int) -> None:
    """The helper's life: prepare, read the calls, run them on as many processes, send the outcomes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # the command handles Ctrl-C and ends its helpers
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # a short life: no cyclic garbage collection, whose passes over every object of the command's heap would
    # copy each of its pages (copy-on-write) and cost more than the little memory it would free
    gc.disable()
    gc.freeze()
    prepared = _outcome(prepare, ())
    try:
        calls = _recv(down)
    except EOFError:                       # the command ended before it needed the helper
        return
    if prepared[0] == "error":             # e.g. matplotlib missing: the command raises the same error
        _send(up, [prepared])
        return
    children = []
    for fn, args in calls[1:]:             # one fork a call beyond the first, each prepared already
        r, w = os.pipe()
        me = os.getpid()
        pid = os.fork()
        if pid == 0:
            try:
                os.close(r)
                die_with_parent(me)
                _send(w, _outcome(fn, args))
            finally:
                os._exit(0)
        os.close(w)
        children.append((pid, r))
    outcomes = [_outcome(*calls[0])]
    for pid, r in children:
        try:
            outcomes.append(_recv(r))
        except EOFError:
            outcomes.append(("error", WorkerError("a helper process died before it answered"), ""))
        os.close(r)
        os.waitpid(pid, 0)
    _send(up, outcomes)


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
    for the import).  Use as a context manager; :meth:`run` at most once.
    """

    def __init__(self, prepare):
        prepare = self._prepare = _resolve(prepare)
        self._pid = None
        if hasattr(os, "fork") and not os.environ.get("MODALID_NO_HELPERS"):
            down_r, down_w = os.pipe()
            up_r, up_w = os.pipe()
            parent = os.getpid()
            try:
                pid = os.fork()
            except OSError:                # no process left: the calls run here
                for fd in (down_r, down_w, up_r, up_w):
                    os.close(fd)
                return
            if pid == 0:                   # the helper: never returns into the command
                code = 0
                try:
                    os.close(down_w)
                    os.close(up_r)
                    die_with_parent(parent)
                    _serve(prepare, down_r, up_w)
                except BaseException:      # noqa: BLE001 - the command sees a missing answer
                    code = 1
                finally:
                    os._exit(code)
            os.close(down_r)
            os.close(up_w)
            self._pid, self._down, self._up = pid, down_w, up_r

    @property
    def forked(self) -> bool:
        """True when a helper process runs the calls (False: they run in this process)."""
        return self._pid is not None

    def run(self, calls, while_waiting=None) -> list:
        """The results of ``[fn(*args) for fn, args in calls]``, the calls run in parallel by the helper.

        ``while_waiting()`` runs in this process meanwhile.  An exception of a call is raised here (the
        first, in the order of ``calls``).  Returns the list of results and the value of ``while_waiting``
        appended when given.
        """
        calls = [(fn, tuple(args)) for fn, args in calls]
        if not self.forked:
            self._prepare()
            outcomes = [_outcome(fn, args) for fn, args in calls]
            extra = [while_waiting()] if while_waiting is not None else []
        else:
            try:
                _send(self._down, calls)
            except OSError:
                raise WorkerError("the helper process of the plots ended early") from None
            extra = [while_waiting()] if while_waiting is not None else []
            try:
                outcomes = _recv(self._up)
            except EOFError:
                raise WorkerError("the helper process of the plots ended before it answered") from None
            finally:
                self.close()
        for o in outcomes:
            if o[0] == "error":
                if o[2] and hasattr(o[1], "add_note"):
                    o[1].add_note("in a helper process:\n" + o[2])
                raise o[1]
        return [o[1] for o in outcomes] + extra

    def close(self) -> None:
        """End the helper (if it still runs) and reap it."""
        if self._pid is None:
            return
        pid, self._pid = self._pid, None
        for fd in (self._down, self._up):
            try:
                os.close(fd)
            except OSError:
                pass
        try:                               # its answer was read (or is not wanted): nothing is lost
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.waitpid(pid, 0)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
