"""The import graph of ``src/amdesign``, read from the source with :mod:`ast`.

Every ``import`` and ``from ... import`` statement counts, at module top or inside a
function, so an import hidden in a function is still an arrow. Used by
``test_architecture.py``; run as a script it prints the graph's circles, its upward arrows
(against :data:`LAYERS`) and the project imports made inside functions.
"""

from __future__ import annotations

import ast
import sys
from dataclasses import dataclass
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"
PACKAGE = "amdesign"

LAYERS: tuple[tuple[str, ...], ...] = (
    # foundations: no physics, no model
    ("amdesign._lazy", "amdesign.errors", "amdesign.results", "amdesign.numbers",
     "amdesign.formatting", "amdesign.data", "amdesign.threads", "amdesign.stop",
     "amdesign.io", "amdesign.gravity", "amdesign.figfiles"),
    # what a user writes: the catalogue, the task, the design file
    ("amdesign.servos", "amdesign.task", "amdesign.urdf_tree", "amdesign.urdf_read",
     "amdesign.robot_source", "amdesign.optimize_ranges", "amdesign.platform", "amdesign.design"),
    # the vehicle: layout, model, URDF, Robot
    ("amdesign.inertia", "amdesign.layout", "amdesign.model", "amdesign.urdf",
     "amdesign.compose", "amdesign.urdf_cache", "amdesign.meshes", "amdesign.robot",
     "amdesign.sampling"),
    ("amdesign.kinematics",),
    ("amdesign.equilibrium", "amdesign.statics"),
    ("amdesign.workspace",),
    ("amdesign.contact",),
    ("amdesign.sizing",),
    ("amdesign.fullsystem",),
    ("amdesign.verdict", "amdesign.assumptions"),
    ("amdesign.assess_options", "amdesign.assessment_3d", "amdesign.assessment"),
    ("amdesign.optimize",),
    ("amdesign.report",),
    ("amdesign.cli", "amdesign"),
)
"""Layers from the bottom up: a module may import its own layer and those below it (a
package's modules each other, in any order but without circles), never one above."""


@dataclass(frozen=True)
class Arrow:
    """``source`` imports ``target`` (module names) at ``line``; ``local``: inside a def."""

    source: str
    target: str
    line: int
    local: bool


def module_name(path: Path) -> str:
    """``src/amdesign/a/b.py`` -> ``amdesign.a.b`` (a package's ``__init__`` -> the package)."""
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    """Every module of the package, by name."""
    return {module_name(p): p for p in sorted((SRC / PACKAGE).rglob("*.py"))}


def _resolve(name: str, known: set[str]) -> str | None:
    """The longest known module that ``name`` is or lies in (``a.b.c`` -> ``a.b`` when
    ``c`` is a name defined in module ``a.b``)."""
    while name:
        if name in known:
            return name
        name = name.rpartition(".")[0]
    return None


def arrows() -> list[Arrow]:
    """Every import of a project module by a project module."""
    mods = modules()
    known = set(mods)
    out: list[Arrow] = []
    for name, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        local_nodes, typing_only = set(), set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                local_nodes.update(id(n) for n in ast.walk(node) if n is not node)
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                # for annotations only, never imported when the program runs
                typing_only.update(id(n) for n in ast.walk(node) if n is not node)
        for node in ast.walk(tree):
            if id(node) in typing_only:
                continue
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")
                    up = up[: len(up) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets = [f"{base}.{a.name}" for a in node.names] or [base]
            for t in targets:
                if not t.startswith(PACKAGE):
                    continue
                r = _resolve(t, known)
                if r is not None and r != name:
                    out.append(Arrow(name, r, node.lineno, id(node) in local_nodes))
    return out


def layer_of(module: str) -> int:
    """Index in :data:`LAYERS` of the layer that holds ``module`` (longest prefix)."""
    best, best_len = len(LAYERS) - 1, -1
    for i, layer in enumerate(LAYERS):
        for prefix in layer:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best_len:
                best, best_len = i, len(prefix)
    return best


def upward(items: list[Arrow]) -> list[Arrow]:
    """The arrows from a lower layer to a higher one."""
    return [a for a in items if layer_of(a.target) > layer_of(a.source)]


def circles(items: list[Arrow]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), sorted."""
    graph: dict[str, set[str]] = {}
    for a in items:
        # a package's __init__ re-exporting its modules is not a circle with them
        if a.target.startswith(a.source + "."):
            continue
        graph.setdefault(a.source, set()).add(a.target)
        graph.setdefault(a.target, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]
    sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def main() -> None:
    items = arrows()
    cyc = circles(items)
    up = upward(items)
    local = [a for a in items if a.local]
    print(f"{len(modules())} modules, {len(items)} project imports, {len(local)} inside functions")
    print(f"{len(cyc)} circles:")
    for c in cyc:
        print("  " + " <-> ".join(c))
    print(f"{len(up)} upward arrows:")
    for a in up:
        print(f"  {a.source}:{a.line} -> {a.target}")


if __name__ == "__main__":
    main()
