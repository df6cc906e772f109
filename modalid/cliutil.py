"""One CLI wrapper for every command of both packages.

Every refusal is one line on stderr, ``PROG: error: FILE: PLACE: PROBLEM``,
exit status 2, no traceback; the commands write through
:mod:`modalid.outputs`, so nothing is left behind on refusal.  Warnings
(:class:`modalid.errors.PhysicsWarning` and others) are printed as one line
each, ``PROG: warning: ...``, once the command has succeeded (a refusal prints
its one line only).  Set ``MODALID_DEBUG=1`` to get tracebacks.

Each command runs in a session of :mod:`modalid.inputs`: the file arguments are
its inputs (a FIFO, device or socket among them is refused before anything
reads it), the output options the user typed (``-o``, ``--plots``,
``--history``) are its named outputs, checked before the command starts
(an input, a folder for a file, a FIFO, a device: refused).  SIGTERM and
SIGHUP become an exception, so that the open output sets remove their
temporary files (exit status 128 + the signal); what killed runs left behind
is removed when a command starts (:func:`modalid.outputs.clean_up_after_killed_runs`).
An option given twice is refused unless it adds up (``action="append"`` or
``"extend"``): argparse would keep only the last.  A refusal that names a
settings field (``fit.edge_margin``, :mod:`modalid.settings`) is printed with its flag
(``option --edge-margin``): ``modalid``'s ``translate``.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import warnings

from modalid.errors import InputError, ToolkitError

#: argparse destinations that name outputs; a metavar ending in DIR marks a folder
OUTPUT_DESTS = ("output", "plots", "history")


class _StoreOnce(argparse._StoreAction):
    """``store`` that refuses a second value (argparse would silently keep the last one)."""

    def __call__(self, parser, namespace, values, option_string=None):
        seen = namespace.__dict__.setdefault("_given_once", {})
        if option_string is not None and self.dest in seen:
            raise InputError(f"given twice ({seen[self.dest]} {_show(getattr(namespace, self.dest))} and "
                             f"{option_string} {_show(values)}); give it once", place=f"option {option_string}")
        if option_string is not None:
            seen[self.dest] = option_string
        super().__call__(parser, namespace, values, option_string)


def _show(v):
    return " ".join(map(str, v)) if isinstance(v, (list, tuple)) else str(v)


class OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are :class:`InputError` (one line, exit 2); an option given twice is refused."""

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.register("action", None, _StoreOnce)
        self.register("action", "store", _StoreOnce)

    def error(self, message):  # noqa: D401 - argparse API
        raise InputError(f"{message} (see '{self.prog} --help')", place="arguments")


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived: unwind (the output sets remove their temporary files)."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


def _raise_terminated(signum, frame):
    raise Terminated(signum)


@contextlib.contextmanager
def _terminate_as_exception():
    """SIGTERM / SIGHUP raise :class:`Terminated` in the main thread while a command runs."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {}
    for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is not None:
            old[sig] = signal.signal(sig, _raise_terminated)
    try:
        yield
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


def _paths_of(args):
    """(inputs, named outputs (path, is_folder)) of parsed arguments."""
    parser_actions = getattr(args, "_actions", {})
    inputs, outputs = [], []
    for dest, value in vars(args).items():
        if dest.startswith("_") or value is None or isinstance(value, bool):
            continue
        values = value if isinstance(value, list) else [value]
        if dest in OUTPUT_DESTS:
            folder = dest != "output" or str(parser_actions.get(dest, "")).endswith("DIR")
            outputs += [(str(v), folder) for v in values if isinstance(v, str)]
        else:
            inputs += [v for v in values if isinstance(v, str) and v and os.path.lexists(v)]
    return inputs, outputs


def _with_file(exc: ToolkitError, args) -> ToolkitError:
    """Name the command's one input file in a refusal that names no file (and is not about an option)."""
    if exc.file or args is None or (exc.place or "").startswith(("option", "arguments")):
        return exc
    positional = [a for a in getattr(args, "_positional", ()) if isinstance(a, str) and os.path.lexists(a)]
    return exc.at(file=positional[0]) if len(positional) == 1 else exc


def _check_paths(inputs, outputs):
    """Refuse, before the command starts, a non-regular input and a named output that must not be written."""
    from modalid.inputs import input_file
    from modalid.outputs import OutputError, check_output
    for p in inputs:
        input_file(p, folder_ok=True)
    for p, folder in outputs:
        if folder:
            if os.path.lexists(p) and not os.path.isdir(p):
                raise OutputError("exists and is not a folder (this option names an output folder)", file=p)
            continue
        check_output(p, named=True)


def _warning_collector(prog, pending: list):
    def show(message, category, filename, lineno, file=None, line=None):
        text = f"{prog}: warning: {message}".replace("\n", " ")
        if text not in pending:         # the same words from two places of a command are said once
            pending.append(text)
    return show


def _chosen_command(argv, commands) -> str | None:
    """The command named on the command line (its first word not an option), if it is registered."""
    for a in argv:
        if a == "--":
            return None
        if not a.startswith("-"):
            return a if a in commands else None
    return None


def build_parser(prog: str, description: str, commands: dict[str, tuple[str, str]], argv=None):
    """Build the top-level parser from a registry ``name -> (module, help)``.

    Each module defines ``configure(parser)`` (adds its arguments) and
    ``run(args) -> int | None``; heavy imports stay inside ``run``.  Only the
    module of the command named in ``argv`` is imported and configured (the
    others are listed by their registry help), so ``PROG --help`` imports no
    command and ``PROG CMD --help`` imports ``CMD``'s module only
    (``tests/test_startup_imports.py``).  ``argv=None`` configures every
    command (the documentation's command reference).
    """
    chosen = None if argv is None else _chosen_command(list(argv), commands)
    parser = OneLineParser(prog=prog, description=description)
    from modalid import __version__
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for name, (module, help_text) in commands.items():
        if argv is not None and name != chosen:
            sub.add_parser(name, help=help_text, description=help_text)
            continue
        mod = importlib.import_module(module)
        p = sub.add_parser(name, help=help_text, description=(mod.__doc__ or help_text).strip().splitlines()[0])
        mod.configure(p)
        positional = [a.dest for a in p._actions if not a.option_strings and a.dest != "help"]
        p.set_defaults(_run=mod.run, _actions={a.dest: a.metavar for a in p._actions if a.dest in OUTPUT_DESTS},
                       _positional_dests=positional)
    return parser


def _left_words(session) -> str:
    """What an interrupted command leaves: the outputs it had completed (all or none of each set), if any."""
    written = [] if session is None else [str(p) for p in session.written]
    if not written:
        return "no partial output is left"
    return f"{', '.join(written)} had been written, complete; no partial output is left"


def run_cli(prog: str, description: str, commands: dict[str, tuple[str, str]], argv=None,
            translate=None) -> int:
    """Parse ``argv``, run the command, turn every refusal into one line + exit 2.

    ``translate`` (a refusal -> a refusal) renames its place before it is printed: ``modalid``
    names a settings field as its flag (:func:`modalid.settings.as_option`).
    """
    from modalid import inputs
    from modalid.outputs import clean_up_after_killed_runs
    debug = bool(os.environ.get("MODALID_DEBUG"))
    old_show = warnings.showwarning
    pending: list[str] = []      # warnings are printed when the command succeeds: a refusal is one line
    try:
        with warnings.catch_warnings(), _terminate_as_exception():
            warnings.simplefilter("default")
            warnings.showwarning = _warning_collector(prog, pending)
            parser = build_parser(prog, description, commands, sys.argv[1:] if argv is None else argv)
            args = parser.parse_args(argv)
            if getattr(args, "_run", None) is None:
                parser.print_help(sys.stderr)
                return 2
            clean_up_after_killed_runs()
            ins, outs = _paths_of(args)
            args._positional = [v for d in args._positional_dests for v in
                                (getattr(args, d) if isinstance(getattr(args, d), list) else [getattr(args, d)])]
            with inputs.session(inputs=ins, named=[p for p, _ in outs]) as sess:
                _check_paths(ins, outs)
                rc = args._run(args)
        for w in pending:
            print(w, file=sys.stderr)
        return 0 if rc is None else int(rc)
    except ToolkitError as exc:
        if debug:
            raise
        if translate is not None:                 # e.g. a settings field ("fit.edge_margin") named as its flag
            exc = translate(exc)
        print(f"{prog}: error: {_with_file(exc, locals().get('args')).message}", file=sys.stderr)
        return 2
    except BrokenPipeError:      # the reader went away (``modalid inspect X | head``): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except OSError as exc:       # a file the library opened directly, a full disk, a file-system limit
        if debug:
            raise
        where = exc.filename or ""
        text = exc.strerror or (str(exc).splitlines() or [type(exc).__name__])[0]
        print(f"{prog}: error: {where + ': ' if where else ''}{text}".replace("\n", " "), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; {_left_words(locals().get('sess'))}", file=sys.stderr)
        return 130
    except Terminated as exc:
        print(f"{prog}: terminated by signal {exc.signum}; {_left_words(locals().get('sess'))}", file=sys.stderr)
        return 128 + int(exc.signum)
    except MemoryError:
        if debug:
            raise
        print(f"{prog}: error: out of memory; nothing was written (a smaller grid or fewer points?)", file=sys.stderr)
        return 2
    except Exception as exc:     # a bug: one line that says so, not a traceback (MODALID_DEBUG=1 shows it)
        if debug:
            raise
        print(f"{prog}: internal error: {type(exc).__name__}: {exc}".replace("\n", " ")
              + "; nothing was written. Please report it (MODALID_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1
    finally:
        warnings.showwarning = old_show
