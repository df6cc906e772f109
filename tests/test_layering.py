"""The layering of the house: every import of the project's own modules (at module level or inside a
function) runs down the floors below, or stays in its own package; no module imports itself back
through others (no circle); ``modalid`` never imports ``impact``.

The floors, bottom first (a module belongs to the first pattern that matches its dotted name):
base (errors, units, inputs, outputs, hdf5, ranges, cliutil, workers), physics (laws and the shared contact
equations, FRF kinds and synthesis), data, io, model (the schema), the stages (frf, stringbed,
identify), simulate, pipeline, the commands; then impact: physics, the methods (approximate, time
domain), the chain with its registry, analysis, views, what-if and sweeps, the commands, and the
package's face (``impact.predict``...). An analysis result's ``plot()`` method may hand itself to its
view (python-control's ``response.plot()`` manner): an import inside a function named ``plot`` of
a module of ``impact.views`` is the one import allowed to run up.
"""
from __future__ import annotations

import ast
import fnmatch
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

# (floor, patterns); a pattern ending in ".*" matches a package and its modules
FLOORS = [
    ("base", ["modalid", "modalid.errors", "modalid.units", "modalid.inputs", "modalid.outputs", "modalid.hdf5",
              "modalid.ranges", "modalid.cliutil", "modalid.workers", "modalid.base", "modalid.base.*"]),
    ("physics", ["modalid.laws", "modalid.physics", "modalid.physics.*", "modalid.synth"]),
    ("data", ["modalid.data", "modalid.data.*", "modalid.settings", "modalid.settings.*"]),
    ("io", ["modalid.io", "modalid.io.*"]),
    ("model", ["modalid.model", "modalid.model.*"]),
    ("frf", ["modalid.frf", "modalid.frf.*"]),
    ("stringbed", ["modalid.stringbed", "modalid.stringbed.*"]),
    ("identify", ["modalid.identify", "modalid.identify.*"]),
    ("simulate", ["modalid.simulate"]),
    ("pipeline", ["modalid.pipeline", "modalid.pipeline.*"]),
    ("modalid commands", ["modalid.commands", "modalid.commands.*", "modalid.inspect", "modalid.cli",
                          "modalid.__main__"]),
    ("impact physics", ["impact.conditions", "impact.defaults", "impact.result", "impact.racket", "impact.points",
                        "impact.io", "impact.contact", "impact.massprops", "impact.swing", "impact.restitution",
                        "impact.vibration", "impact.stability", "impact.shape_error", "impact.shapes", "impact.mirror",
                        "impact.invariants", "impact.twist"]),
    ("impact methods", ["impact.approximate", "impact.timedomain", "impact.timedomain.*"]),
    ("impact chain", ["impact.chain", "impact.methods"]),
    ("impact analysis", ["impact.analysis", "impact.analysis.*"]),
    ("impact views", ["impact.views", "impact.views.*"]),
    ("impact whatif", ["impact.whatif", "impact.whatif.*"]),
    ("impact sweep", ["impact.sweep", "impact.sweep.*"]),
    ("impact commands", ["impact.commands", "impact.commands.*", "impact.cli", "impact.__main__"]),
    ("impact API", ["impact"]),       # the package's face: predict, load_racket, Conditions (lazy re-exports)
]


def floor_of(name: str) -> int:
    for i, (_, patterns) in enumerate(FLOORS):
        if any(fnmatch.fnmatchcase(name, p) for p in patterns):
            return i
    raise LookupError(name)


def modules() -> dict[str, Path]:
    out = {}
    for pkg in ("modalid", "impact"):
        for p in sorted((REPO / pkg).rglob("*.py")):
            rel = p.relative_to(REPO).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = p
    return out


def imports_of(name: str, path: Path, known) -> list[tuple[str, int]]:
    """The project's modules ``name`` imports, with line numbers (module level and inside functions)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    handoff = {id(n) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef) and f.name == "plot"
               for n in ast.walk(f) if isinstance(n, ast.ImportFrom) and (n.module or "").startswith("impact.views")}
    out = []
    for node in ast.walk(tree):
        if id(node) in handoff:         # a result's plot() hands itself to its view
            continue
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")
                up = up[:len(up) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in known:
                t = t.rpartition(".")[0]
            if t and t != name and t.split(".")[0] in ("modalid", "impact"):
                out.append((t, node.lineno))
    return out


def graph():
    known = modules()
    return known, {n: imports_of(n, p, known) for n, p in known.items()}


def _own_package(a: str, b: str) -> bool:
    """b is a or a's package, or a module of the same package (a stage may import its own modules)."""
    pa, pb = a.rpartition(".")[0], b.rpartition(".")[0]
    return floor_of(a) == floor_of(b) and (pa == pb or b == pa or a == pb)


def test_every_module_has_a_floor():
    known = modules()
    missing = []
    for n in known:
        try:
            floor_of(n)
        except LookupError:
            missing.append(n)
    assert not missing, f"modules with no floor in tests/test_layering.py: {missing}"


def test_no_import_runs_up():
    known, g = graph()
    up = []
    for a, targets in g.items():
        for b, line in targets:
            if floor_of(b) > floor_of(a):
                up.append(f"{known[a].relative_to(REPO)}:{line} {a} ({FLOORS[floor_of(a)][0]}) -> "
                          f"{b} ({FLOORS[floor_of(b)][0]})")
    assert not up, "imports running up the floors:\n" + "\n".join(up)


def test_floors_import_only_their_own_or_lower_and_peers_no_circle():
    known, g = graph()
    # a circle of modules through any imports (module level or inside functions)
    edges = {a: sorted({b for b, _ in t}) for a, t in g.items()}
    state, stack, circles = {}, [], []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in edges.get(n, ()):
            if state.get(m) == 1:
                circles.append(stack[stack.index(m):] + [m])
            elif m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(edges):
        if n not in state:
            visit(n)
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles[:20])


def test_modalid_never_imports_impact():
    known, g = graph()
    bad = [f"{a} -> {b}" for a, t in g.items() if a.startswith("modalid") for b, _ in t if b.startswith("impact")]
    assert not bad, bad


@pytest.mark.parametrize("floor", ["base", "physics", "data"])
def test_low_floors_import_no_stage(floor):
    known, g = graph()
    top = max(i for i, (f, _) in enumerate(FLOORS) if f == floor)
    bad = [f"{a} -> {b}" for a, t in g.items() if floor_of(a) <= top for b, _ in t if floor_of(b) > top]
    assert not bad, bad


def test_modules_and_functions_small_enough_to_read():
    """No module over 800 lines, no function over 100 (docs/layout.rst)."""
    big_modules, big_functions = [], []
    for name, path in modules().items():
        text = path.read_text()
        n = len(text.splitlines())
        if n > 800:
            big_modules.append(f"{path.relative_to(REPO)} ({n} lines)")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > 100:
                    big_functions.append(f"{path.relative_to(REPO)}:{node.lineno} {node.name} ({length} lines)")
    assert not big_modules and not big_functions, big_modules + big_functions


def test_tests_import_their_support_normally():
    """tests/ is a package: no test edits sys.path to reach its helpers."""
    edits = [f"{p.relative_to(REPO)}:{i}" for p in sorted((REPO / "tests").rglob("*.py"))
             if "data" not in p.relative_to(REPO).parts
             for i, line in enumerate(p.read_text().splitlines(), 1) if "sys.path" in line and "sys.path" != line.strip()
             and not line.lstrip().startswith("#") and p.name != "test_layering.py"]
    assert not edits, edits


def test_few_imports_hide_inside_library_functions():
    """Imports of the project's own modules go at the top of a module, where the layering shows them; inside a
    library function only where a module-level import would close a circle or slow a light module (the
    command layer imports its stages inside ``run`` so that ``--help`` stays light: tests/test_startup_imports.py).
    At most 40 (there were 199 at the start of this layout; docs/layout.rst)."""
    inside = []
    for name, path in modules().items():
        if name.split(".")[1:2] in (["commands"], ["cli"], ["__main__"]):
            continue
        tree = ast.parse(path.read_text())
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(fn):
                    if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in ("modalid", "impact"):
                        inside.append(f"{path.relative_to(REPO)}:{node.lineno}")
    inside = sorted(set(inside))
    assert len(inside) <= 40, f"{len(inside)} project imports inside library functions: {inside}"
