"""Layers as docs/ARCHITECTURE.md draws them, read from the import statements of every
module (module level and inside functions alike):

- the command line is the top: no library module imports ``pengu.cli`` (the file
  guards they share are ``pengu.files``); only command modules do;
- the host package's parts import each other without a cycle;
- so do the simulation package's (``pengu_sim``): the column registry sits beside
  the runner (pengu_sim.columns), the seeded noise below the sensor models
  (pengu_sim.seeded), the GPU bench with the other benches (pengu_sim.bench).
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HOST = ROOT / "host" / "pengu"
SIM = ROOT / "sim" / "pengu_sim"

#: simulation modules that are commands (click), beside the ones named cli*.py
SIM_COMMAND_MODULES = {"bench/warp.py"}
#: import edges that close a cycle today, each with the reason it is still there; the set is exact
#: (an edge that no longer exists fails the test, so that it is taken off)
KNOWN_SIM_CYCLE_EDGES: set[tuple[str, str]] = set()


def module_name(path: Path) -> str:
    base = HOST.parent if path.is_relative_to(HOST) else SIM.parent
    parts = list(path.relative_to(base).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported(path: Path) -> set[str]:
    """Every module name an import statement in path names (relative ones resolved)."""
    package = module_name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    return imports_in(path.read_text(encoding="utf-8"), package)


def imports_in(source: str, package: list[str]) -> set[str]:
    """The module names the import statements of source name, relative to package."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
    return out


def _modules() -> dict[str, Path]:
    return {module_name(p): p for p in [*HOST.rglob("*.py"), *SIM.rglob("*.py")] if "__pycache__" not in p.parts}


def is_command_module(path: Path) -> bool:
    if path.is_relative_to(HOST):
        return path.relative_to(HOST).parts[0] == "cli"
    rel = path.relative_to(SIM).as_posix()
    return path.name == "cli.py" or path.name.startswith("cli_") or rel in SIM_COMMAND_MODULES


def test_no_library_module_imports_the_command_line():
    bad = {}
    for name, path in _modules().items():
        if is_command_module(path):
            continue
        uses = sorted(m for m in imported(path) if m == "pengu.cli" or m.startswith("pengu.cli."))
        if uses:
            bad[name] = uses
    assert not bad, f"library modules importing the CLI (use pengu.files / move the code down): {bad}"


def _part(name: str) -> str:
    return ".".join(name.split(".")[:2])


def _graph(prefix: str) -> dict[str, set[str]]:
    mods = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        if not name.startswith(prefix + "."):
            continue
        for target in imported(path):
            while target and target not in mods:
                target = target.rpartition(".")[0]
            if target.startswith(prefix + ".") and _part(target) != _part(name):
                graph.setdefault(_part(name), set()).add(_part(target))
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one member (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_host_package_has_no_import_cycle():
    assert cycles(_graph("pengu")) == []


def test_the_simulation_package_has_no_import_cycle():
    graph = _graph("pengu_sim")
    present = {(a, b) for a, b in KNOWN_SIM_CYCLE_EDGES if b in graph.get(a, set())}
    assert present == KNOWN_SIM_CYCLE_EDGES, f"known cycle edges gone, take them off: {KNOWN_SIM_CYCLE_EDGES - present}"
    for a, b in KNOWN_SIM_CYCLE_EDGES:
        graph[a].discard(b)
    assert cycles(graph) == []
    # the old registry's place: the runner's parts importing the sweep again closes a cycle
    graph.setdefault("pengu_sim.gait_check", set()).add("pengu_sim.sweep")
    assert any("pengu_sim.sweep" in c and "pengu_sim.runner" in c for c in cycles(graph))


def test_the_cycle_finder_finds_a_planted_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_a_planted_cli_import_in_a_library_module_is_seen():
    assert not is_command_module(HOST / "telemetry" / "export.py")
    assert is_command_module(HOST / "cli" / "telemetry.py") and is_command_module(SIM / "sweep" / "cli.py")
    src = "import os\ndef f():\n    from pengu.cli.checks import Number\n    from ..cli import main\n"
    names = imports_in(src, ["pengu", "telemetry"])
    assert {"pengu.cli.checks", "pengu.cli", "pengu.cli.main"} <= names and "os" in names
