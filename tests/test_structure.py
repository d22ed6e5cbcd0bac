"""The house is one-way: no import circle between modules and no import up the layers,
function-local imports counted (read from the source, nothing imported); files a reader can
hold in mind; folders of a few modules.

Layers, lowest first: ``mdp`` (and ``io``, ``placement``) <- ``game`` <- ``task`` (any finite
task, the recycling game one of them) <- ``lor`` <- ``sim`` /
``perception`` / ``render`` (and ``recording``) <- ``experiments`` <- ``options`` <- ``api`` <-
``cli`` (and the package's ``__init__``).  Inside ``experiments``: ``core`` <- ``episodes`` and
``reports`` <- ``tables`` <- ``perception`` (learning from what the camera saw) <- ``commands``
(and ``studio``, which composes the robot, the learners and the watcher live, above them);
a report takes a result and computes nothing, so it imports no experiment that computes.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "lor_sim"

LAYERS = {
    "lor_sim.io": 0, "lor_sim.mdp": 0, "lor_sim.placement": 0,
    "lor_sim.game": 1,
    "lor_sim.task": 1.5,
    "lor_sim.lor": 2,
    "lor_sim.sim": 3, "lor_sim.perception": 3, "lor_sim.render": 3, "lor_sim.recording": 3,
    "lor_sim.envs": 3,
    "lor_sim.experiments.core": 4.0, "lor_sim.experiments.episodes": 4.1, "lor_sim.experiments.reports": 4.1,
    "lor_sim.experiments.tables": 4.2, "lor_sim.experiments.perception": 4.25,
    "lor_sim.experiments.commands": 4.3, "lor_sim.studio": 4.4,
    "lor_sim.options": 4.9, "lor_sim.api": 5,
    "lor_sim.cli": 6, "lor_sim": 6,
}
"""The rank of each room; a module may import its own room and the rooms ranked below it."""

SIBLINGS_APART = {("lor_sim.perception", "lor_sim.sim"),
                  ("lor_sim.perception", "lor_sim.render"), ("lor_sim.render", "lor_sim.perception"),
                  ("lor_sim.experiments.reports", "lor_sim.experiments.episodes"),
                  ("lor_sim.experiments.episodes", "lor_sim.experiments.reports")}
"""Rooms of one rank that must not import these siblings: perception sees pixels and a
calibration, never the scene or the renderer (the scene's calibration writes perception's
calibration format, so ``sim`` may name it); a report never films."""

MAX_LINES = 600
MAX_MODULES = 12
MAX_FUNCTION_LINES = 80
"""The most lines a function may run to, from its ``def`` to its last line, docstring included."""


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")}


def imports(name: str) -> set[str]:
    """The package's modules ``name`` imports anywhere in its source (function-local too)."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            targets = [f"{base}.{alias.name}" for alias in node.names] + [base]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


GRAPH = {name: imports(name) for name in MODULES}


def room(name: str) -> str:
    return max((r for r in LAYERS if name == r or name.startswith(r + ".")), key=len)


def test_every_module_has_a_room():
    assert all(room(name) for name in MODULES)


def test_no_import_runs_up_the_layers():
    up = [f"{a} -> {b}" for a, targets in GRAPH.items() for b in targets
          if LAYERS[room(b)] > LAYERS[room(a)] and not b == "lor_sim"]
    up += [f"{a} -> {b}" for a, targets in GRAPH.items() for b in targets if (room(a), room(b)) in SIBLINGS_APART]
    up += [f"{a} -> lor_sim (the package, which imports the API)" for a, targets in GRAPH.items()
           if "lor_sim" in targets and LAYERS[room(a)] < LAYERS["lor_sim.api"]]
    assert not up, "imports up the layers:\n" + "\n".join(sorted(up))


def circles() -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    return out


def test_no_import_circles():
    assert not circles(), "import circles: " + "; ".join(" <-> ".join(c) for c in circles())


def test_the_circle_finder_finds_a_circle():
    GRAPH["lor_sim.game.spec"].add("lor_sim.game.env")
    try:
        assert any({"lor_sim.game.spec", "lor_sim.game.env"} <= set(c) for c in circles())
    finally:
        GRAPH["lor_sim.game.spec"].discard("lor_sim.game.env")
        GRAPH.update({n: imports(n) for n in ("lor_sim.game.spec",)})


def test_files_and_folders_a_reader_can_hold_in_mind():
    long = {str(p.relative_to(PACKAGE.parent)): n for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"files over {MAX_LINES} lines: {long}"
    crowded = {str(d.relative_to(PACKAGE.parent)): n for d in [PACKAGE, *PACKAGE.rglob("*/")] if d.is_dir()
               and (n := len([p for p in d.glob("*.py") if p.name != "__init__.py"])) > MAX_MODULES}
    assert not crowded, f"folders of more than {MAX_MODULES} modules: {crowded}"


def test_functions_a_reader_can_hold_in_mind():
    import ast

    long = {}
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                if (n := node.end_lineno - node.lineno + 1) > MAX_FUNCTION_LINES:
                    long[f"{path.relative_to(PACKAGE.parent)}:{node.lineno} {node.name}"] = n
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines: {long}"
