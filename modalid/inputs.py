"""Input files: checked before anything opens them, and remembered so that no output replaces them.

Every reader of the toolkit opens a user's file through :func:`input_file`,
which refuses, in one line naming the file, what is not a regular file: a
missing path, a folder, a broken symbolic link or a loop of links, and a FIFO,
a device or a socket (opening a FIFO for reading blocks until someone writes
to it: the command would hang).  The file is then noted as an *input* of the
running command, and :mod:`modalid.outputs` refuses any output that is the same
file (same device and inode: a hard link or a symbolic link to an input is the
input).

A *session* (:func:`session`) is one run of a command: ``modalid.cliutil``
opens one for every command, notes the file arguments as inputs and the
output options the user typed as *named* outputs.  Outside a session (the
library used from Python) inputs are still checked, and every output counts as
named by its caller.  docs/safety.rst describes the rules.
"""
from __future__ import annotations

import contextlib
import contextvars
import errno
import hashlib
import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

from modalid.errors import InputError

#: words for the kinds of file that are not regular files
KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
         (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISLNK, "a symbolic link"))


def kind_of(mode: int) -> str:
    """Words for the file type of ``st_mode`` ("a regular file", "a FIFO (named pipe)", ...)."""
    if stat.S_ISREG(mode):
        return "a regular file"
    for test, words in KINDS:
        if test(mode):
            return words
    return "not a regular file"


def absolute(path) -> Path:
    """``path`` made absolute with its folder's symbolic links resolved (the last component kept as is)."""
    p = Path(os.path.abspath(os.fspath(path)))
    return Path(os.path.realpath(p.parent)) / p.name


@dataclass
class Session:
    """What one run of a command has read and what the user named as its outputs."""

    inputs: dict = field(default_factory=dict)      # (st_dev, st_ino) -> path as given
    named: set = field(default_factory=set)         # absolute paths of the outputs the user typed
    protect: bool = True                            # False: the library outside a command (every output named)
    written: list = field(default_factory=list)     # the outputs this run has completed (OutputSet.commit)

    def note_input(self, path, st=None) -> None:
        try:
            st = st or os.stat(path)
        except OSError:
            return
        self.inputs.setdefault((st.st_dev, st.st_ino), os.fspath(path))

    def input_named_by(self, st) -> str | None:
        """The input path that is the same file as ``st`` (a stat result), or None."""
        return self.inputs.get((st.st_dev, st.st_ino))

    def is_named(self, path) -> bool:
        return not self.protect or absolute(path) in self.named


_LIBRARY = Session(protect=False)
_CURRENT: contextvars.ContextVar = contextvars.ContextVar("modalid_session", default=None)


def current() -> Session:
    """The session of the running command (the permissive library session outside a command)."""
    s = _CURRENT.get()
    return _LIBRARY if s is None else s


@contextlib.contextmanager
def session(inputs=(), named=()):
    """Open a command's session: ``inputs`` are noted, ``named`` are the outputs the user typed."""
    s = Session()
    for p in inputs:
        s.note_input(p)
    s.named = {absolute(p) for p in named}
    token = _CURRENT.set(s)
    try:
        yield s
    finally:
        _CURRENT.reset(token)


def note_input(path) -> None:
    """Remember ``path`` (an existing file or folder) as an input of the running command."""
    current().note_input(path)


def input_file(path, what: str = "file", folder_ok: bool = False) -> Path:
    """Check that ``path`` is a readable regular file (or a folder with ``folder_ok``) and note it as an input.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file should be, for the messages ("CSV file", "HDF5 file", ...).
    folder_ok : bool
        Accept a folder (a campaign folder).

    Returns
    -------
    Path

    Raises
    ------
    InputError
        One line naming the file: no such file, a broken or looping symbolic
        link, a folder, a FIFO / device / socket, no permission to read.
    """
    p = Path(path)
    try:
        st = os.stat(p)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise InputError("a loop of symbolic links, not a file", file=p) from None
        if exc.errno == errno.ENAMETOOLONG:
            raise InputError("file name too long for the file system", file=p) from None
        if os.path.islink(p):
            raise InputError(f"a broken symbolic link (to {os.readlink(p)!r}, which does not exist)", file=p) from None
        if exc.errno == errno.ENOTDIR:
            raise InputError("no such file (a part of the path is a file, not a folder)", file=p) from None
        if exc.errno in (errno.EACCES, errno.EPERM):
            raise InputError("permission denied", file=p) from None
        raise InputError("no such file", file=p) from None
    if stat.S_ISDIR(st.st_mode):
        if not folder_ok:
            raise InputError(f"is a folder, not a {what}", file=p)
    elif not stat.S_ISREG(st.st_mode):
        raise InputError(f"is {kind_of(st.st_mode)}, not a regular file: give a {what} (a FIFO or device would "
                         f"block or never end)", file=p)
    elif not os.access(p, os.R_OK):
        raise InputError("permission denied (not readable)", file=p)
    current().note_input(p, st)
    return p


def sha256_of(path) -> str:
    """SHA-256 hex digest of a file (read in 1 MiB chunks)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()
