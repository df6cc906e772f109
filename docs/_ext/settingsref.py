"""Sphinx directive ``.. settings-reference::``: every field of every ``campaign.toml`` section.

Generated from the settings types themselves (:data:`modalid.settings.SECTIONS`), the same
metadata that writes the command-line options, so the page cannot drift from what
``modalid campaign`` and the stage commands accept: one table a section, one row a field
(key, command-line flag, value, default, help).

:func:`reference_text` returns the reStructuredText the directive parses (tested in
``tests/test_docs.py`` against the settings types).
"""
from __future__ import annotations

import dataclasses

_VALUE = {"float": "number", "int": "integer", "bool": "true | false", "optional_float": "number",
          "band": "[FMIN, FMAX]", "modes": '"auto" | [F1, F2, ...]', "names": '["POINT", ...]',
          "levels": '["s", "v", ...]', "replicas": "integer (0: none, else >= 2)"}


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace("*", r"\*").replace("`", r"\`").replace("|", r"\|")


def _value(s) -> str:
    if s.kind == "choice":
        return " | ".join(f'"{c}"' for c in s.choices)
    return _VALUE[s.kind]


def _default(s) -> str:
    if s.default is dataclasses.MISSING:
        return "required"
    if s.default_text:
        return s.default_text
    v = s.default
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, tuple):
        return "[" + ", ".join(f'"{x}"' if isinstance(x, str) else str(x) for x in v) + "]"
    return "none" if v is None else f"{v:g}" if isinstance(v, float) else str(v)


def reference_text() -> str:
    """reStructuredText: one list-table a campaign.toml section."""
    from modalid.pipeline.campaign import LAB_FILES
    from modalid.settings import SECTIONS
    out = []
    for section, t in SECTIONS.items():
        title = f"[{section}]"
        out += [title, "~" * len(title), "",
                f"{t.__doc__.strip().splitlines()[0].rstrip('.')} (:class:`modalid.settings.{t.__name__}`)."
                + (f"  Lab files: {', '.join(f'``{k}``' for k in LAB_FILES[section])}." if LAB_FILES[section]
                   else ""), "",
                ".. list-table::", "   :header-rows: 1", "   :widths: 18 20 18 14 40", "",
                "   * - key", "     - option", "     - value", "     - default", "     - meaning"]
        for s in t.specs():
            unit = f" [{s.unit}]" if s.unit and f"[{s.unit}]" not in s.help else ""
            meaning = s.help
            if s.cli_value is not None:          # the flag sets the field to this value
                shown = ("true" if s.cli_value else "false") if isinstance(s.cli_value, bool) else f'"{s.cli_value}"'
                meaning = f"{shown} (``{s.flag}``): {meaning}"
            out += [f"   * - ``{s.key}``", f"     - ``{s.flag}``", f"     - ``{_value(s)}``",
                    f"     - {_escape(_default(s))}", f"     - {_escape(meaning)}{unit}"]
        out.append("")
    return "\n".join(out)


def setup(app):
    from docutils import nodes
    from docutils.parsers.rst import Directive
    from docutils.statemachine import StringList
    from sphinx.util.nodes import nested_parse_with_titles

    class SettingsReference(Directive):
        has_content = False

        def run(self):
            node = nodes.section()
            node.document = self.state.document
            nested_parse_with_titles(self.state, StringList(reference_text().splitlines(), source="<settings>"), node)
            return node.children

    app.add_directive("settings-reference", SettingsReference)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
