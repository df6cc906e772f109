"""Outputs: written whole or not at all, and never over what is not theirs to replace.

Every command writes through :func:`atomic_path` (one file) or
:class:`OutputSet` (several files committed together).  The rules
(docs/safety.rst):

* **Never an input.**  An output that is the same file as an input of the
  command (same device and inode: the path itself, a hard link, a symbolic
  link to it) is refused (:mod:`modalid.inputs`).
* **Only regular files.**  An output path that is a folder, a FIFO, a device,
  a socket or a symbolic link is refused, never replaced.
* **Only what the user named.**  A file the user typed (``-o FILE``) may be
  replaced.  A file the command derives (``MAP.csv`` beside ``-o MAP.png``,
  the files inside ``-o DIR`` or ``--plots DIR``) may replace an existing file
  only when this toolkit wrote that file and nobody changed it since (the
  register of written files, below); otherwise the whole set is refused before
  anything is written.
* **All or none.**  Data go to temporary files in the destination folders; when
  every file of the set is complete they are renamed over their targets, under
  a lock on the destination folders (concurrent runs writing the same set leave
  the set of one of them) with SIGINT/SIGTERM held back during the renames.  A
  crash or a refusal removes the temporary files and the folders the set made.
* **No temporary file outlives its process.**  On Linux an output is written
  to an unnamed file in its destination folder (``open(FOLDER, O_TMPFILE)``; the
  writers get its path ``/proc/self/fd/N``), which has no name until the set is
  committed: a process killed, even by SIGKILL, while it writes leaves nothing
  behind, the kernel frees the file.  At the commit each file is linked to a
  temporary name (``linkat``) and renamed over its target, with SIGINT, SIGTERM
  and SIGHUP held back.  Where ``O_TMPFILE`` is not available (another system, a
  file system without it), and for that instant of the commit, temporary files are
  named ``.NAME.modalid-tmp-HOST-PID-RANDOM.SUFFIX.tmp``.  An exception, SIGINT or
  SIGTERM (``modalid.cliutil`` turns it into an exception) removes them at once;
  after a SIGKILL, the next run of any command removes every temporary file whose
  process is dead (the register lists the folders where live ones may be), and
  completes the renames of a set that was killed between its first and last
  rename (a journal in the register).

The register (``outputs.json`` in ``$MODALID_STATE_DIR``, default
``$XDG_STATE_HOME/modalid-impact`` or ``~/.local/state/modalid-impact``) records
the path, inode, size and SHA-256 of every file written, the folders holding
live temporary files, and the journal of the set being renamed.  Without a
writable register nothing is lost: derived outputs then never replace an
existing file.
"""
from __future__ import annotations

import contextlib
import errno
import json
import os
import re
import secrets
import signal
import socket
import stat
import threading
import time
from pathlib import Path

from modalid.errors import ToolkitError
from modalid.inputs import absolute, current, kind_of, sha256_of

TMP_TAG = "modalid-tmp"
#: Pillow options of the toolkit's PNG figures (``savefig(..., pil_kwargs=FAST_PNG)``): zlib level 1 encodes
#: several times faster than the default 6, the pixels are the same, the files somewhat larger
FAST_PNG = {"compress_level": 1}
REGISTER_LIMIT = 5000            # files remembered; the oldest are forgotten beyond
_HOST = re.sub(r"[^A-Za-z0-9]", "_", socket.gethostname())[:32] or "host"
_TMP_RE = re.compile(r"^\..*\." + TMP_TAG + r"-(?P<host>[A-Za-z0-9_]+)-(?P<pid>\d+)-[0-9a-f]+(\..*)?\.tmp$")
_ACTIVE: set[str] = set()        # temporary paths of the open sets of this process
_PROC_FD = "/proc/self/fd"
_LOCAL = threading.local()


class OutputError(ToolkitError):
    """An output cannot be written here (not a regular file, an input, not ours to replace, disk full ...)."""


# --------------------------------------------------------------------------- small helpers


def _default_mode() -> int:
    """File mode a plain ``open(..., "w")`` would give (0o666 less the umask)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _name_max(folder: Path) -> int:
    f = folder
    while not f.exists() and f != f.parent:
        f = f.parent
    try:
        return os.pathconf(f, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255



def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def _tmp_name(final: Path, suffix: str) -> str:
    """A temporary name beside ``final``: hidden, tagged with the host and PID, within NAME_MAX."""
    base = final.name
    enc = base.encode()
    if len(enc) > 80:
        base = enc[:80].decode("utf-8", "ignore")
    suffix = suffix if len(suffix.encode()) <= 16 else ""
    return f".{base}.{TMP_TAG}-{_HOST}-{os.getpid()}-{secrets.token_hex(4)}{suffix}.tmp"


def _unnamed_file(folder: Path):
    """(fd, path) of a new unnamed file in ``folder`` (Linux ``O_TMPFILE``), or None where that is not possible."""
    flag = getattr(os, "O_TMPFILE", None)
    if flag is None or not os.path.isdir(_PROC_FD):
        return None
    try:
        fd = os.open(folder, flag | os.O_RDWR, 0o600)
    except OSError:              # EOPNOTSUPP, EISDIR (an old kernel), EINVAL ...: the named temporary file
        return None
    path = Path(f"{_PROC_FD}/{fd}")
    try:
        os.stat(path)
    except OSError:              # pragma: no cover - /proc not mounted for this process
        os.close(fd)
        return None
    return fd, path


def _link_fd(fd: int, name: Path) -> None:
    """``linkat(/proc/self/fd/FD, NAME, AT_SYMLINK_FOLLOW)``: a name for an unnamed file (os.link calls plain
    link(2) unless a directory descriptor is given, and link(2) would link the /proc entry itself)."""
    proc = os.open(_PROC_FD, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        os.link(str(fd), name, src_dir_fd=proc, follow_symlinks=True)
    finally:
        os.close(proc)


def _make_dirs(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; return the folders created (outermost first)."""
    missing = []
    f = folder
    while not os.path.lexists(f):
        missing.append(f)
        f = f.parent
    created = []
    for d in reversed(missing):
        try:
            d.mkdir()
        except FileExistsError:
            continue
        except OSError as exc:
            _remove_dirs(created)
            raise OutputError(f"cannot create the folder: {exc.strerror}", file=d) from None
        created.append(d)
    return created


def _remove_dirs(created: list[Path]) -> None:
    for d in reversed(created):
        with contextlib.suppress(OSError):
            d.rmdir()


# --------------------------------------------------------------------------- the register


def state_dir() -> Path:
    """The folder of the register of written files (see the module docstring)."""
    env = os.environ.get("MODALID_STATE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(base) / "modalid-impact"


class _Register:
    """The register, read and written under an exclusive lock (``with _Register() as reg``)."""

    def __enter__(self):
        self.ok = False
        self.changed = False
        self.data = {"schema": "modalid-outputs", "files": {}, "temp_dirs": {}, "journal": {}}
        d = state_dir()
        self.path = d / "outputs.json"
        self._fd = None
        try:
            d.mkdir(parents=True, exist_ok=True)
            self._fd = os.open(d / "outputs.lock", os.O_RDWR | os.O_CREAT, 0o600)
            _flock(self._fd)
            if self.path.exists():
                data = json.loads(self.path.read_text(encoding="utf-8"))
                if isinstance(data, dict) and data.get("schema") == "modalid-outputs":
                    for k in ("files", "temp_dirs", "journal"):
                        if isinstance(data.get(k), dict):
                            self.data[k] = data[k]
            self.ok = True
        except (OSError, ValueError):
            self.ok = self._fd is not None
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            if self.ok and self.changed:
                files = self.data["files"]
                if len(files) > REGISTER_LIMIT:
                    for k in sorted(files, key=lambda k: files[k].get("t", 0))[:len(files) - REGISTER_LIMIT]:
                        del files[k]
                tmp = self.path.with_name(f"outputs.json.{os.getpid()}.tmp")
                tmp.write_text(json.dumps(self.data), encoding="utf-8")
                os.replace(tmp, self.path)
        except OSError:
            pass
        finally:
            if self._fd is not None:
                os.close(self._fd)
        return False

    # files
    def record(self, path: Path) -> None:
        try:
            st = os.stat(path)
        except OSError:
            return
        self.data["files"][str(path)] = {"dev": st.st_dev, "ino": st.st_ino, "size": st.st_size,
                                         "sha256": sha256_of(path), "t": time.time()}
        self.changed = True

    def wrote(self, path: Path, st) -> bool:
        """True when the register says this toolkit wrote ``path`` and it is unchanged since."""
        e = self.data["files"].get(str(path))
        if not e or e.get("size") != st.st_size or e.get("dev") != st.st_dev or e.get("ino") != st.st_ino:
            return False
        try:
            return e.get("sha256") == sha256_of(path)
        except OSError:
            return False

    # temporary files and the journal
    def note_temp_dir(self, folder: Path) -> None:
        key = f"{_HOST}-{os.getpid()}"
        dirs = self.data["temp_dirs"].setdefault(key, [])
        if str(folder) not in dirs:
            dirs.append(str(folder))
            self.changed = True

    def sweep(self) -> None:
        """Finish the journals and remove the temporary files of dead processes of this host."""
        for key, entry in list(self.data["journal"].items()):
            host, _, pid = key.rpartition("-")
            if host == _HOST and pid.isdigit() and not _pid_alive(int(pid)):
                for tmp, final in entry:
                    if os.path.lexists(tmp):
                        with contextlib.suppress(OSError):
                            os.replace(tmp, final)
                            self.record(Path(final))
                del self.data["journal"][key]
                self.changed = True
        for key, dirs in list(self.data["temp_dirs"].items()):
            host, _, pid = key.rpartition("-")
            if host != _HOST or not pid.isdigit() or _pid_alive(int(pid)):
                continue
            for d in dirs:
                sweep_folder(Path(d))
            del self.data["temp_dirs"][key]
            self.changed = True


def _flock(fd) -> None:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        return
    fcntl.flock(fd, fcntl.LOCK_EX)


def sweep_folder(folder: Path) -> list[Path]:
    """Remove the temporary files in ``folder`` whose process (on this host) is dead; return them."""
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        m = _TMP_RE.match(e.name)
        if m and m.group("host") == _HOST and not _pid_alive(int(m.group("pid"))):
            with contextlib.suppress(OSError):
                os.unlink(e.path)
                removed.append(Path(e.path))
    return removed


def clean_up_after_killed_runs() -> None:
    """Remove what killed runs of this host left (called when a command starts)."""
    with _Register() as reg:
        if reg.ok:
            reg.sweep()


@contextlib.contextmanager
def _folder_locks(folders):
    """Exclusive locks (flock) on the destination folders, in a fixed order."""
    fds = []
    try:
        keyed = []
        for f in folders:
            try:
                fd = os.open(f, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
            except OSError:
                continue
            st = os.fstat(fd)
            keyed.append(((st.st_dev, st.st_ino), fd))
        for _, fd in sorted(keyed):
            fds.append(fd)
            _flock(fd)
        yield
    finally:
        for fd in fds:
            os.close(fd)


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT, SIGTERM and SIGHUP back (delivered afterwards) while the renames run: blocked in this
    thread, and their Python handlers only noting them meanwhile, so that one delivered to another thread
    cannot raise between two renames either (:func:`modalid.workers.signals_held`)."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        yield
        return
    from modalid.workers import signals_held
    with signals_held({signal.SIGINT, signal.SIGTERM, signal.SIGHUP}):
        yield


# --------------------------------------------------------------------------- the checks


def check_output(path, named: bool | None = None, register: _Register | None = None) -> Path:
    """Refuse an output path that must not be written (see the module docstring); return it.

    Parameters
    ----------
    path : str or Path
    named : bool, optional
        Whether the user named this file (default: asked of the running session).
    register : _Register, optional
        An open register (the commit holds one); opened here when needed.

    Raises
    ------
    OutputError
        One line naming the file and why it is refused.
    """
    path = Path(path)
    ses = current()
    if named is None:
        named = ses.is_named(path)
    if not path.name or path.name in (".", ".."):
        raise OutputError("is a folder; give a file name for the output", file=path)
    limit = _name_max(path.parent if str(path.parent) else Path("."))
    if len(path.name.encode()) > limit:
        raise OutputError(f"the file name is {len(path.name.encode())} bytes long; the file system allows "
                          f"{limit}: choose a shorter name", file=path)
    for parent in path.parents:
        try:
            st = os.stat(parent)
        except FileNotFoundError:
            continue
        except OSError as exc:
            raise OutputError(f"cannot write here: {parent}: {exc.strerror}", file=path) from None
        if not stat.S_ISDIR(st.st_mode):
            raise OutputError(f"cannot write here: {parent} is a file, not a folder", file=path)
        break
    try:
        lst = os.lstat(path)
    except FileNotFoundError:
        return path
    except OSError as exc:
        raise OutputError(f"cannot write here: {exc.strerror}", file=path) from None
    if stat.S_ISDIR(lst.st_mode):
        raise OutputError("is a folder; give a file name for the output", file=path)
    if stat.S_ISLNK(lst.st_mode):
        try:
            target = os.stat(path)
            who = ses.input_named_by(target)
        except OSError:
            who = None
        extra = f", the input {who}" if who else ""
        raise OutputError(f"is a symbolic link to {os.readlink(path)!r}{extra}; outputs never write through a "
                          f"link: name the file itself or remove the link", file=path)
    if not stat.S_ISREG(lst.st_mode):
        raise OutputError(f"is {kind_of(lst.st_mode)}, not a regular file; outputs replace only regular files: "
                          f"choose another output name", file=path)
    who = ses.input_named_by(lst)
    if who is not None:
        same = "" if absolute(who) == absolute(path) else f" (the same file as {who}{', a hard link' if lst.st_nlink > 1 else ''})"
        raise OutputError(f"is an input of this command{same}; writing it would destroy it: choose another "
                          f"output name", file=path)
    if not named:
        ours = False
        if register is not None:
            ours = register.ok and register.wrote(absolute(path), lst)
        else:
            with _Register() as reg:
                ours = reg.ok and reg.wrote(absolute(path), lst)
        if not ours:
            raise OutputError("exists and was not written by this toolkit (or was changed since); this command "
                              "writes it beside the output you named, and replaces only its own files: move the "
                              "file or choose another output name", file=path)
    return path


def check_outputs(paths) -> None:
    """:func:`check_output` on each path, before a command starts its work (the set checks again when it writes)."""
    for p in paths:
        check_output(p)


def _write_error(exc: Exception, target: Path) -> OutputError:
    """A one-line refusal for a failed write (disk full, quota, file too large, read-only, I/O error)."""
    words = getattr(exc, "strerror", None) or ""
    if not words:
        text = str(exc)
        for code in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EIO):
            if os.strerror(code) in text or f"errno = {code}," in text:
                words = os.strerror(code)
                break
        else:
            words = text.splitlines()[0] if text else type(exc).__name__
    if getattr(exc, "errno", None) in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG) or "space" in words.lower() \
            or os.strerror(errno.EFBIG) in words:
        words += "; nothing was written (the previous file, if any, is intact): free some space"
    return OutputError(f"cannot write: {words}", file=target)


# --------------------------------------------------------------------------- the set


class OutputSet:
    """Several output files written together: all appear, or none.

    Use as a context manager; ``path = outs.add("dir/plot.png")`` returns a
    temporary path to write to.  On a clean exit every temporary file is renamed
    to its target; on an exception all are removed and any folder the set
    created is removed if left empty.  A failed write (disk full, ...) becomes
    an :class:`OutputError` naming the output.
    """

    def __init__(self):
        self._pending: list[tuple[Path, Path, bool, Path]] = []    # (temporary, absolute final, named, as given)
        self._created_dirs: list[Path] = []
        self._noted_dirs: set[Path] = set()
        self._fds: dict[str, int] = {}       # temporary path /proc/self/fd/N -> N of an unnamed (O_TMPFILE) file

    def add(self, path, named: bool | None = None) -> Path:
        """Check ``path`` and return the temporary file to write it to.

        ``named``: whether the user typed this path (default: asked of the session).
        """
        path = Path(path)
        named = current().is_named(path) if named is None else bool(named)
        check_output(path, named)
        final = absolute(path)
        if any(f == final for _, f, _, _ in self._pending):
            raise OutputError("the command would write this file twice (two of its outputs have the same "
                              "name): choose other output names", file=path)
        folder = path.parent if str(path.parent) else Path(".")
        self._created_dirs += _make_dirs(folder)
        final = absolute(path)
        if final.parent not in self._noted_dirs:
            sweep_folder(final.parent)
            with _Register() as reg:
                if reg.ok:
                    reg.note_temp_dir(final.parent)
            self._noted_dirs.add(final.parent)
        unnamed = _unnamed_file(final.parent)
        if unnamed is not None:
            fd, tmp = unnamed
            self._fds[str(tmp)] = fd
        else:
            tmp = self._named_temporary(final, path)
        self._pending.append((tmp, final, named, path))
        _ACTIVE.add(str(tmp))
        return tmp

    def _named_temporary(self, final: Path, given: Path) -> Path:
        """Create the hidden temporary file ``.NAME.modalid-tmp-HOST-PID-RANDOM.SUFFIX.tmp`` beside ``final``."""
        for _ in range(100):
            tmp = final.parent / _tmp_name(final, given.suffix)
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            except FileExistsError:
                continue
            except OSError as exc:
                self.abort()
                raise _write_error(exc, given) from None
            os.close(fd)
            return tmp
        raise OutputError("cannot create a temporary file beside it", file=given)  # pragma: no cover

    def _link_unnamed(self) -> None:
        """Give every unnamed file of the set its temporary name (``linkat``), so that the renames can follow."""
        for k, (tmp, final, named, given) in enumerate(self._pending):
            fd = self._fds.get(str(tmp))
            if fd is None:
                continue
            for _ in range(100):
                name = final.parent / _tmp_name(final, given.suffix)
                try:
                    _link_fd(fd, name)
                except FileExistsError:
                    continue
                break
            self._pending[k] = (name, final, named, given)
            _ACTIVE.discard(str(tmp))
            _ACTIVE.add(str(name))
            del self._fds[str(tmp)]
            os.close(fd)

    @property
    def targets(self) -> list[Path]:
        return [g for _, _, _, g in self._pending]

    def commit(self) -> list[Path]:
        """Rename every temporary file over its target (all of them, under the locks); return the targets."""
        for tmp, _, _, final in self._pending:
            fd = self._fds.get(str(tmp))
            if fd is not None:
                os.fsync(fd)
                continue
            try:
                fd = os.open(tmp, os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
            except FileNotFoundError:
                self.abort()
                raise OutputError("the command did not write this output (internal error)", file=final) from None
        mode = _default_mode()
        folders = sorted({f.parent for _, f, _, _ in self._pending})
        done = []
        with _folder_locks(folders), _Register() as reg:
            try:
                for _, _, named, given in self._pending:    # authoritative check, under the locks
                    check_output(given, named, register=reg)
            except OutputError:
                self.abort()
                raise
            with _signals_held():
                self._link_unnamed()            # from here the files have names (swept if this process dies)
                pending = list(self._pending)
                if reg.ok and len(pending) > 1:
                    reg.data["journal"][f"{_HOST}-{os.getpid()}"] = [[str(t), str(f)] for t, f, _, _ in pending]
                    reg.changed = True
                    _flush_register(reg)
                for tmp, final, _, given in pending:
                    os.chmod(tmp, mode)
                    os.replace(tmp, final)
                    _ACTIVE.discard(str(tmp))
                    done.append(given)
                session = current()
                if session.protect:             # a command's run: said if it is interrupted later
                    session.written.extend(done)
                if reg.ok:
                    reg.data["journal"].pop(f"{_HOST}-{os.getpid()}", None)
                    for _, final, _, _ in pending:
                        reg.record(final)
            for folder in folders:
                with contextlib.suppress(OSError):
                    fd = os.open(folder, os.O_RDONLY)
                    try:
                        os.fsync(fd)
                    finally:
                        os.close(fd)
        self._pending.clear()
        return done

    def abort(self) -> None:
        """Remove every temporary file and the folders the set created (when left empty)."""
        for tmp, _, _, _ in self._pending:
            fd = self._fds.pop(str(tmp), None)
            if fd is not None:                  # an unnamed file: closing it frees it
                with contextlib.suppress(OSError):
                    os.close(fd)
            else:
                with contextlib.suppress(FileNotFoundError):
                    tmp.unlink()
            _ACTIVE.discard(str(tmp))
        self._pending.clear()
        _remove_dirs(self._created_dirs)
        self._created_dirs = []

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.commit()
            return False
        target = self._target_of(exc)
        self.abort()
        failed_write = isinstance(exc, OSError) and not isinstance(exc, (FileNotFoundError, IsADirectoryError)) \
            or isinstance(exc, RuntimeError) and "write failed" in str(exc)      # h5py's words for a failed write
        if failed_write and target is not None:
            raise _write_error(exc, target) from None
        return False

    def _target_of(self, exc) -> Path | None:
        """The output a failed write was writing (by the temporary file named in the error), else the first."""
        name = getattr(exc, "filename", None)
        for tmp, _, _, given in self._pending:
            if name and os.path.abspath(os.fspath(name)) == str(tmp):
                return given
            if str(tmp) in str(exc) or (str(tmp) not in self._fds and tmp.name in str(exc)):
                return given
        return self._pending[0][3] if self._pending else None


def _flush_register(reg: _Register) -> None:
    """Write the register now (the journal must be on disk before the first rename)."""
    tmp = reg.path.with_name(f"outputs.json.{os.getpid()}.tmp")
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(json.dumps(reg.data))
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, reg.path)
    except OSError:
        pass


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path beside ``path``; rename it to ``path`` on success (a set of one file).

    Parameters
    ----------
    path : str or Path
        The final file.  When ``path`` is itself a temporary file of an open
        :class:`OutputSet`, it is yielded as is (the set renames it).
    suffix : str, optional
        Ignored (kept for compatibility): the temporary file always ends in
        the final file's suffix + ``.tmp``.

    Notes
    -----
    ``os.replace`` is atomic on POSIX and Windows within one file system; the
    temporary file is in the same folder, hence on the same file system.
    """
    if str(Path(path)) in _ACTIVE or os.path.abspath(os.fspath(path)) in _ACTIVE:
        yield Path(path)
        return
    with OutputSet() as outs:
        yield outs.add(path)
