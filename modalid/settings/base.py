"""The machinery of the settings types: one field, one option, one ``campaign.toml`` key.

Every field of a settings dataclass is declared with :func:`option`, which
stores in its metadata what the command line and ``campaign.toml`` need: the
help text, the metavar, the flag (``--edge-margin``), the unit and the kind of
value.  From the same metadata

* :func:`add_settings_arguments` writes the argparse options of a command,
  and :meth:`Settings.from_args` reads them back;
* :meth:`Settings.from_mapping` reads a ``campaign.toml`` section, refusing
  an unknown key;
* :meth:`Settings.to_dict` gives the JSON-ready dict the provenance records;
* a refusal whose place is a field (``"fit.edge_margin"``, as the settings
  and the library raise it) is named as the flag on the command line
  (:func:`as_option`: ``option --edge-margin``) and as the field in a campaign
  (:func:`as_field`: ``campaign.toml: [fit] edge_margin``).

A settings type may hold another (``FitSettings.tolerances``); its fields are
flattened into the section under their own keys (``tol_frequency``).  The key
of a field in its campaign section is the flag's name (``--edge-margin`` ->
``edge_margin``; ``--no-refine`` -> ``refine``), less a section prefix
(``--bootstrap-seed`` -> ``[bootstrap] seed``).
"""
from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass
from typing import Any, ClassVar

from modalid.errors import InputError, ToolkitError

#: value kinds a field may hold (see :func:`_from_toml` and :func:`_from_cli`)
KINDS = ("float", "int", "bool", "choice", "optional_float", "band", "modes", "names", "levels", "replicas")


def option(default=dataclasses.MISSING, *, help: str, flag: str | None = None, metavar=None, unit: str | None = None,
           kind: str | None = None, key: str | None = None, cli_value=None, nested: bool = False,
           default_text: str | None = None):
    """A settings field with the metadata of its command-line option and ``campaign.toml`` key.

    Parameters
    ----------
    default : the default value (absent: the field is required)
    help : str              what the option does (the default is appended unless ``help`` says it)
    flag : str, optional    the command-line flag (default ``--`` + the key with dashes)
    metavar : str or tuple, optional
    unit : str, optional    SI unit of the value ("Hz", "s", "kg"), shown in the docs
    kind : str, optional    one of :data:`KINDS` (default from the annotation)
    key : str, optional     the key in the campaign section (default: the field's name)
    cli_value : optional    a flag without a value sets the field to this (``--no-refine``: False)
    nested : bool           the field is another settings type, flattened into the section
    default_text : str, optional  how the default reads in the help ("the libraries' default")
    """
    meta = {"help": help, "flag": flag, "metavar": metavar, "unit": unit, "kind": kind, "key": key,
            "cli_value": cli_value, "nested": nested, "default_text": default_text}
    if isinstance(default, (list, dict, set)):
        raise TypeError("settings defaults must be immutable")
    if nested:
        return dataclasses.field(default_factory=default, metadata={"settings": meta})
    return dataclasses.field(default=default, metadata={"settings": meta})


@dataclass(frozen=True)
class Spec:
    """One leaf field of a settings type, flattened (what a section key and an option need).

    Attributes
    ----------
    section : str           campaign section ("fit")
    key : str               key in the section and in :meth:`Settings.to_dict` ("tol_frequency")
    path : tuple of str     attribute path from the top settings object (("tolerances", "frequency"))
    flag : str              command-line flag ("--tol-frequency")
    kind : str              one of :data:`KINDS`
    choices : tuple or None allowed values of a "choice"
    default : Any           the default (``dataclasses.MISSING``: required)
    help, metavar, unit, cli_value, default_text : from :func:`option`
    """

    section: str
    key: str
    path: tuple
    flag: str
    kind: str
    choices: tuple | None
    default: Any
    help: str
    metavar: Any
    unit: str | None
    cli_value: Any
    default_text: str | None

    @property
    def place(self) -> str:
        """The place a refusal of this field names: ``"fit.edge_margin"``."""
        return f"{self.section}.{self.key}"

    @property
    def dest(self) -> str:
        """argparse destination: the flag's name with underscores."""
        return self.flag.lstrip("-").replace("-", "_")

    @property
    def required(self) -> bool:
        return self.default is dataclasses.MISSING

    def help_text(self) -> str:
        text = self.help
        if self.required or self.cli_value is not None or "default" in text:
            return text
        return f"{text} (default {self.default_text or _show_default(self.default)})"


def _show_default(v) -> str:
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, tuple):
        return ",".join(str(x) for x in v)
    if v is None:
        return "none"
    return f"{v:g}" if isinstance(v, float) else str(v)


def _kind_of(hint) -> tuple[str, tuple | None]:
    origin = typing.get_origin(hint)
    if origin is typing.Literal:
        return "choice", tuple(typing.get_args(hint))
    if hint is bool:
        return "bool", None
    if hint is int:
        return "int", None
    if hint is float:
        return "float", None
    raise TypeError(f"no kind for annotation {hint!r}: give kind=")


class Settings:
    """Base of the settings dataclasses: building from options and sections, the provenance dict."""

    #: the campaign.toml section and the prefix of the places of the refusals
    SECTION: ClassVar[str] = ""
    #: a flag prefix dropped from the campaign key ("bootstrap-": --bootstrap-seed -> seed)
    FLAG_PREFIX: ClassVar[str] = ""
    #: campaign section -> the settings type of that section (``class X(Settings, section="fit")``)
    registry: ClassVar[dict] = {}

    def __init_subclass__(cls, section: str | None = None, **kw):
        super().__init_subclass__(**kw)
        if section is not None:
            Settings.registry[section] = cls

    @classmethod
    def specs(cls) -> tuple[Spec, ...]:
        """Every leaf field, flattened (nested settings types included), in declaration order."""
        cached = cls.__dict__.get("_specs_cache")
        if cached is None:
            cached = tuple(_specs(cls, cls.SECTION, cls.FLAG_PREFIX, ()))
            cls._specs_cache = cached
        return cached

    @classmethod
    def spec(cls, key: str) -> Spec:
        for s in cls.specs():
            if s.key == key:
                return s
        raise KeyError(key)

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        """The keys of the campaign section (and of :meth:`to_dict`)."""
        return tuple(s.key for s in cls.specs())

    @classmethod
    def from_values(cls, values: dict):
        """Build from ``key -> value`` (values already of their kind); the others take their default."""
        return _build(cls, values, ())

    @classmethod
    def from_mapping(cls, mapping, *, ignore=()):
        """Build from a ``campaign.toml`` section (``key -> TOML value``).

        ``ignore`` names keys of the section that are not settings (the lab files).
        Raises :class:`InputError` with place ``"section.key"`` for an unknown key
        (place ``"section"``), a value of the wrong type, a value out of range.
        """
        if not isinstance(mapping, dict):
            raise InputError(f"must be a table ([{cls.SECTION}])", place=cls.SECTION)
        by_key = {s.key: s for s in cls.specs()}
        values = {}
        for k, v in mapping.items():
            if k in ignore:
                continue
            s = by_key.get(k)
            if s is None:
                known = ", ".join(sorted(set(by_key) | set(ignore)))
                raise InputError(f"unknown field; known in [{cls.SECTION}]: {known}", place=f"{cls.SECTION}.{k}")
            values[k] = _from_toml(s, v)
        missing = [s for s in cls.specs() if s.required and s.key not in values]
        if missing:
            s = missing[0]
            raise InputError(f"missing required field: {s.help}", place=s.place)
        return cls.from_values(values)

    @classmethod
    def from_args(cls, args, **overrides):
        """Build from parsed arguments of :func:`add_settings_arguments` (an option not given: its default)."""
        values = {}
        for s in cls.specs():
            v = getattr(args, s.dest, None)
            if v is not None:
                values[s.key] = _from_cli(s, v)
        values.update(overrides)
        return cls.from_values(values)

    def get(self, key: str):
        """The value of the leaf field ``key``."""
        obj = self
        for name in type(self).spec(key).path:
            obj = getattr(obj, name)
        return obj

    def to_dict(self) -> dict:
        """``key -> value`` of every leaf field, JSON-ready (tuples as lists): the provenance."""
        return {s.key: _jsonable(self.get(s.key)) for s in type(self).specs()}

    def replace(self, **changes):
        """A copy with the leaf fields ``key=value`` changed (nested fields by their keys too)."""
        values = {s.key: self.get(s.key) for s in type(self).specs()}
        unknown = set(changes) - set(values)
        if unknown:
            raise TypeError(f"unknown settings field(s): {', '.join(sorted(unknown))}")
        values.update(changes)
        return type(self).from_values(values)


def _specs(cls, section, prefix, path):
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        meta = f.metadata.get("settings")
        if meta is None:
            continue
        if meta["nested"]:
            yield from _specs(hints[f.name], section, prefix, path + (f.name,))
            continue
        key = meta["key"] or f.name
        flag = meta["flag"] or "--" + prefix + key.replace("_", "-")
        if meta["kind"] is not None:
            kind, choices = meta["kind"], None
            if typing.get_origin(hints[f.name]) is typing.Literal:
                choices = tuple(typing.get_args(hints[f.name]))
        else:
            kind, choices = _kind_of(hints[f.name])
        if kind not in KINDS:
            raise TypeError(f"unknown kind {kind!r} of {cls.__name__}.{f.name}")
        yield Spec(section=section, key=key, path=path + (f.name,), flag=flag, kind=kind, choices=choices,
                   default=f.default, help=meta["help"], metavar=meta["metavar"], unit=meta["unit"],
                   cli_value=meta["cli_value"], default_text=meta["default_text"])


def _build(cls, values, path):
    """``cls(...)`` from flattened values, constructing the nested settings types first."""
    hints = typing.get_type_hints(cls)
    kw = {}
    for f in dataclasses.fields(cls):
        meta = f.metadata.get("settings")
        if meta is None:
            continue
        if meta["nested"]:
            sub = {k: v for k, v in values.items() if k in {s.key for s in _specs(hints[f.name], "", "", ())}}
            kw[f.name] = _build(hints[f.name], sub, path + (f.name,))
            continue
        key = meta["key"] or f.name
        if key in values:
            kw[f.name] = values[key]
    return cls(**kw)


def _jsonable(v):
    if isinstance(v, tuple):
        return [_jsonable(x) for x in v]
    return v


# --- values from campaign.toml -----------------------------------------------------------------------------------

def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _from_toml(s: Spec, v):
    """A TOML value checked against the kind of its field (the ranges are the settings' own checks)."""
    def bad(what):
        return InputError(f"must be {what}, got {v!r}", place=s.place)
    k = s.kind
    if k == "bool":
        if not isinstance(v, bool):
            raise bad("true or false")
        return v
    if k in ("int", "replicas"):
        if isinstance(v, bool) or not isinstance(v, int):
            raise bad("an integer")
        return int(v)
    if k in ("float", "optional_float"):
        if not _is_number(v) or not math.isfinite(v):
            raise bad("a finite number")
        return float(v)
    if k == "choice":
        if v not in s.choices:
            raise bad("one of " + ", ".join(s.choices))
        return v
    if k == "band":
        if not isinstance(v, list) or len(v) != 2 or not all(_is_number(x) for x in v):
            raise bad("two numbers [FMIN, FMAX] in Hz")
        return (float(v[0]), float(v[1]))
    if k == "modes":
        if v == "auto":
            return "auto"
        if isinstance(v, list) and v and all(_is_number(x) for x in v):
            return tuple(float(x) for x in v)
        raise bad('"auto" or a list of frequencies in Hz')
    if k == "names":
        if isinstance(v, str) and v.strip():
            return (v.strip(),)
        if isinstance(v, list) and v and all(isinstance(x, (str, int)) and not isinstance(x, bool) for x in v):
            return tuple(str(x).strip() for x in v)
        raise bad("a point name or a list of point names")
    if k == "levels":
        if isinstance(v, list) and v and all(isinstance(x, str) for x in v):
            return tuple(v)
        raise bad("a list of diagram statuses, e.g. [\"s\", \"v\"]")
    raise AssertionError(k)      # pragma: no cover - KINDS is closed


# --- values from the command line --------------------------------------------------------------------------------

def _from_cli(s: Spec, v):
    """An argparse value (already of its type) in the form of the field."""
    k = s.kind
    if k == "band":
        return (float(v[0]), float(v[1]))
    if k == "modes":
        return parse_modes(",".join(v), s.place)
    if k == "names":
        return tuple(v)
    if k == "levels":
        return tuple(x.strip() for x in v.split(",") if x.strip())
    return v


def parse_modes(text: str, place: str = "fit.modes"):
    """``"auto"`` or comma-separated frequencies [Hz] -> ``"auto"`` or a tuple of float."""
    if text.strip().lower() == "auto":
        return "auto"
    if "auto" in text.lower():
        raise InputError(f"'auto' cannot be mixed with frequencies, got {text!r}", place=place)
    try:
        vals = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise InputError(f"expected 'auto' or frequencies like 150,420, got {text!r}", place=place) from None
    if not vals:
        raise InputError(f"expected 'auto' or frequencies like 150,420, got {text!r}", place=place)
    return vals


def add_settings_arguments(parser, settings_type, *, only=None, title: str | None = None):
    """Add the options of ``settings_type``'s fields (or of the keys in ``only``) to ``parser``.

    Every option defaults to None (not given): :meth:`Settings.from_args` then
    keeps the field's default, printed in the help.  A flag without a value
    (``--no-refine``) stores the field's ``cli_value``.
    """
    target = parser.add_argument_group(title) if title else parser
    for s in settings_type.specs():
        if only is not None and s.key not in only:
            continue
        kw: dict[str, Any] = {"dest": s.dest, "default": None, "help": s.help_text().replace("%", "%%")}
        if s.cli_value is not None:
            kw.update(action="store_const", const=s.cli_value)
        else:
            kw["metavar"] = s.metavar
            if s.kind in ("float", "optional_float"):
                kw["type"] = float
            elif s.kind in ("int", "replicas"):
                kw["type"] = int
            elif s.kind == "choice":
                kw["choices"] = s.choices
                kw.pop("metavar")
            elif s.kind == "band":
                kw.update(nargs=2, type=float)
            elif s.kind in ("modes", "names"):
                kw["action"] = "append"
            if s.required:
                kw["required"] = True
        target.add_argument(s.flag, **kw)
    return parser


# --- places: the field in a campaign, the flag on the command line -----------------------------------------------

def _all_specs():
    return [s for t in Settings.registry.values() for s in t.specs()]


def spec_of_place(place: str | None) -> Spec | None:
    """The field a refusal's place names: ``"fit.edge_margin"`` or (older library text) ``"option --edge-margin"``."""
    if not place:
        return None
    for s in _all_specs():
        if place in (s.place, f"option {s.flag}", s.flag):
            return s
    return None


def _renamed(exc: ToolkitError, *, file=None, place: str, problem: str | None = None) -> ToolkitError:
    new = type(exc).__new__(type(exc))
    new.problem = exc.problem if problem is None else problem
    new.file = exc.file if file is None else str(file)
    new.place = place
    Exception.__init__(new, new.message)
    return new


def as_option(exc: ToolkitError) -> ToolkitError:
    """A refusal naming a settings field, named as its command-line flag (``option --edge-margin``)."""
    s = spec_of_place(exc.place)
    return exc if s is None or exc.place == f"option {s.flag}" else _renamed(exc, place=f"option {s.flag}")


def as_field(exc: ToolkitError, config_file, while_reading=None) -> ToolkitError | None:
    """A refusal naming a settings field, named as the ``campaign.toml`` field (``[fit] edge_margin``);
    None when it names no field."""
    s = spec_of_place(exc.place)
    if s is not None:
        place = field_place(s.section, s.key)
    else:                              # a key of a section that is no field (unknown)
        section, _, key = (exc.place or "").partition(".")
        if section not in Settings.registry or not key:
            return None
        place = field_place(section, key)
    problem = exc.problem
    source = exc.file or while_reading
    if source is not None and str(source) != str(config_file):
        problem = f"{problem} (while reading {source})"
    return _renamed(exc, file=config_file, place=place, problem=problem)


def field_place(section: str, key: str) -> str:
    """How a refusal names a ``campaign.toml`` field: ``[fit] edge_margin``."""
    return f"[{section}] {key}"
