"""The documentation: what the code cites exists, and the command reference covers every option.

The code cites pages of docs/ as ``docs/NAME.rst``, steps as ``docs/equations.rst §N``
(back half) and ``docs/identification.rst §N`` (front half), ranges as ``§1-11``.  A clone
has nothing outside the repository, so nothing may cite the design, references or worked-example
documents kept beside it.  ``make docs`` builds the pages themselves (Sphinx, warnings as errors);
these tests check the citations and the generators without Sphinx.
"""
from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
CITING = ("modalid", "impact", "tests", "benchmarks", "sample_data")
SUFFIXES = {".py", ".toml", ".csv", ".md", ".txt", ".json", ".rst", ".cfg"}

PAGE = re.compile(r"docs/([A-Za-z0-9_]+)\.rst")
STEP = re.compile(r"docs/(equations|identification)\.rst,? §\s*(\d+)(?:\s*[-–]\s*(\d+))?")
OUTSIDE = re.compile(r"\b(DESIGN\.md|REFERENCES\.md|WORKED_EXAMPLE\.md|DESIGN\s+§?\s*\d|shared/(seed|real_data))")
HEADING = re.compile(r"^§(\d+)[.:]?\s+\S")


def _docs_extension(name):
    """A module of docs/_ext (Sphinx loads them from there; they are not a package of the toolkit)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(f"docs_ext_{name}", DOCS / "_ext" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _citing_files():
    for top in CITING:
        for p in sorted((ROOT / top).rglob("*")):
            if (p.is_file() and p.suffix in SUFFIXES and "__pycache__" not in p.parts
                    and p.resolve() != Path(__file__).resolve()):        # this file names the patterns
                yield p


def _citations():
    out = []
    for p in _citing_files():
        text = p.read_text(encoding="utf-8", errors="replace")
        for n, line in enumerate(text.splitlines(), 1):
            out.append((p.relative_to(ROOT), n, line))
    return out


CITATIONS = _citations()


def steps_of(page: str) -> set[int]:
    """The step numbers of a docs page: its section titles ``§N. Title``."""
    lines = (DOCS / f"{page}.rst").read_text(encoding="utf-8").splitlines()
    found = set()
    for title, under in zip(lines, lines[1:]):
        m = HEADING.match(title)
        if m and under and set(under.strip()) <= set("=-~^\"'`#*+") and len(under.strip()) >= len(title.strip()):
            found.add(int(m.group(1)))
    return found


def test_every_cited_page_exists():
    cited = {}
    for path, n, line in CITATIONS:
        for name in PAGE.findall(line):
            cited.setdefault(name, f"{path}:{n}")
    assert {"equations", "identification", "formats", "conventions", "defaults", "schemas"} <= set(cited)
    missing = {name: where for name, where in cited.items() if not (DOCS / f"{name}.rst").is_file()}
    assert not missing, f"cited docs pages that do not exist: {missing}"


def test_the_pages_number_the_steps():
    assert steps_of("equations") == set(range(1, 14))      # the back half's §1-§13
    assert steps_of("identification") == set(range(1, 8))  # the front half's steps 1-7


def test_every_cited_step_exists():
    steps = {page: steps_of(page) for page in ("equations", "identification")}
    bad, n_cited = [], 0
    for path, n, line in CITATIONS:
        for page, first, last in STEP.findall(line):
            first, last = int(first), int(last or first)
            n_cited += 1
            wanted = set(range(first, last + 1))
            if last < first or not wanted <= steps[page]:
                bad.append(f"{path}:{n}: docs/{page}.rst §{first}{'-' + str(last) if last != first else ''}")
    assert n_cited > 30          # the code does cite steps (the pattern matches them)
    assert not bad, "citations of steps the page does not have:\n" + "\n".join(bad)


def test_the_step_pattern_reads_ranges():
    assert STEP.findall("docs/equations.rst §9-10, seed eq. 5") == [("equations", "9", "10")]
    assert STEP.findall("(docs/identification.rst §6)") == [("identification", "6", "")]


def test_nothing_cites_documents_outside_the_repository():
    bad = [f"{path}:{n}: {line.strip()}" for path, n, line in CITATIONS if OUTSIDE.search(line)]
    assert not bad, "citations of documents a clone does not have:\n" + "\n".join(bad)


def test_the_docs_cite_nothing_outside_the_repository():
    bad = []
    for p in sorted(DOCS.rglob("*.rst")):
        if "_build" in p.parts or "api" in p.relative_to(DOCS).parts[:1]:
            continue
        for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            if OUTSIDE.search(line):
                bad.append(f"{p.relative_to(ROOT)}:{n}")
    assert not bad, bad


def test_the_predictions_page_lists_the_columns_in_order():
    from impact.result import COLUMNS
    text = (DOCS / "formats.rst").read_text(encoding="utf-8")
    assert re.search(r"^Predictions\n[=\-~^]+\n", text, re.M), "docs/formats.rst needs a section 'Predictions'"
    section = text.split("\nPredictions\n", 1)[1]
    positions = [section.find(f"``{c}``") for c in COLUMNS]
    assert -1 not in positions, [c for c, p in zip(COLUMNS, positions) if p < 0]
    assert positions == sorted(positions)


# --------------------------------------------------------------------------- the command reference

@pytest.mark.parametrize("prog", ["modalid", "impact"])
def test_command_reference_covers_every_option(prog):
    """docs/commands.rst is generated from the parsers; every option string of every
    subcommand must appear in what the directive renders, under that command's section."""
    cliref = _docs_extension("cliref")
    text = cliref.reference_text(prog)
    subs = cliref.subparsers(prog)
    from importlib import import_module
    registry = import_module(f"{prog}.cli").available_commands()
    assert list(subs) == list(registry)
    sections = re.split(rf"^{prog} (\S+)\n-+\n", text, flags=re.M)
    by_name = dict(zip(sections[1::2], sections[2::2]))
    assert list(by_name) == list(subs)
    for name, parser in subs.items():
        body = by_name[name]
        for action in parser._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            for opt in action.option_strings:
                assert opt in body, f"{prog} {name}: option {opt} missing from the reference"
            if action.choices is not None and not isinstance(action.choices, dict):
                for c in action.choices:
                    assert f"``{c}``" in body, f"{prog} {name}: choice {c!r} missing"
        assert "::\n\n   " + prog + " " + name in body       # the usage line


def test_campaign_page_lists_every_settings_field():
    """docs/formats.rst renders the campaign.toml fields from the settings types: every key and flag
    of every section, under its section, and the page uses the directive."""
    settingsref = _docs_extension("settingsref")
    from modalid.settings import SECTIONS
    text = settingsref.reference_text()
    parts = re.split(r"^\[(\w+)\]\n~+\n", text, flags=re.M)
    by_section = dict(zip(parts[1::2], parts[2::2]))
    assert list(by_section) == list(SECTIONS)
    for section, t in SECTIONS.items():
        for spec in t.specs():
            assert f"``{spec.key}``" in by_section[section] and f"``{spec.flag}``" in by_section[section], spec.key
            for c in spec.choices or ():
                assert f'"{c}"' in by_section[section], (spec.key, c)
    assert ".. settings-reference::" in (DOCS / "formats.rst").read_text(encoding="utf-8")


def test_commands_page_uses_the_generator_for_both_programs():
    text = (DOCS / "commands.rst").read_text(encoding="utf-8")
    assert ".. cli-reference:: modalid" in text and ".. cli-reference:: impact" in text


# --------------------------------------------------------------------------- the docstring hook

def test_plaindoc_escapes_bars_but_not_literals_math_or_tables():
    plain_lines = _docs_extension("plaindoc").plain_lines
    src = ["Spectrum |S(f)| [N s], ``|x|`` and :math:`|y|`.",
           "",
           ".. math::",
           "",
           "   |a| = b",
           "",
           "Back |z|.",
           "+---+---+",
           "| a | b |"]
    out = plain_lines(src)
    assert out[0] == r"Spectrum \|S(f)\| [N s], ``|x|`` and :math:`|y|`."
    assert out[4] == "   |a| = b"
    assert out[6] == r"Back \|z\|."
    assert out[7:] == src[7:]


def test_plaindoc_column_tables_and_underlines():
    plain_lines = _docs_extension("plaindoc").plain_lines
    src = ["Columns", "---", "``time_s``   from contact [s]",
           "             continued", "``f`` force [N]", "After."]
    out = plain_lines(src)
    assert out[:2] == ["Columns", "-------"]
    assert out[2:8] == ["``time_s``", "    from contact [s]", "    continued", "``f``", "    force [N]", ""]
    assert out[8] == "After."
