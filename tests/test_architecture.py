"""The architecture holds: the import graph of ``src/amdesign`` (imports inside functions
counted, ``TYPE_CHECKING`` blocks not) has no circle and no arrow from a lower layer of
:data:`imports.LAYERS` to a higher one; no module outside ``cli/`` names a command's flag
in what it tells users; the project's own modules are imported at module top, except
where a comment ``# lazy: <why>`` on the import says why not (a heavy library behind it,
or the start-up of a command that does not need it)."""

from __future__ import annotations

import ast
import re

import imports
import pytest


@pytest.fixture(scope="module")
def arrows() -> list[imports.Arrow]:
    """The package's import graph, parsed once for the module's checks (each parse of
    every source file took ~2 s; the checks read the list, none changes it)."""
    return imports.arrows()


def test_no_import_circles(arrows) -> None:
    assert imports.circles(arrows) == []


def test_no_upward_imports(arrows) -> None:
    up = imports.upward(arrows)
    assert up == [], "\n".join(f"{a.source}:{a.line} -> {a.target}" for a in up)


def test_every_module_is_in_a_layer() -> None:
    """A new module is placed in a layer on purpose, not by falling into the top one."""
    prefixes = [p for layer in imports.LAYERS for p in layer]
    for name in set(imports.modules()) - {"amdesign"}:
        assert any(name == p or name.startswith(p + ".") for p in prefixes if p != "amdesign"), \
            name


LAZY = re.compile(r"#\s*lazy:\s*\S")
"""The comment that gives a function-level import of a project module its reason."""


def unexplained_local_imports(arrows: list[imports.Arrow]) -> list[str]:
    """``module:line`` of each import of a project module inside a function whose line has
    no ``# lazy: <why>`` comment."""
    mods = imports.modules()
    out = []
    for a in arrows:
        if not a.local:
            continue
        line = mods[a.source].read_text(encoding="utf-8").splitlines()[a.line - 1]
        if not LAZY.search(line):
            out.append(f"{a.source}:{a.line}: {line.strip()}")
    return sorted(set(out))


def test_project_modules_are_imported_at_module_top(arrows) -> None:
    left = unexplained_local_imports(arrows)
    assert left == [], "import these at module top, or say why not (# lazy: ...):\n" \
        + "\n".join(left)


def test_the_lazy_check_can_fail() -> None:
    """An import inside a function without the comment is named; with it, it is not."""
    name = "amdesign.robot"  # any module; its line 1 has no lazy comment
    assert unexplained_local_imports([imports.Arrow(name, "amdesign.io", 1, True)]) != []
    assert unexplained_local_imports([imports.Arrow(name, "amdesign.io", 1, False)]) == []


def test_the_checker_sees_a_circle_and_an_upward_arrow() -> None:
    """The checks can fail: a made-up graph with both is caught."""
    made_up = [imports.Arrow("amdesign.workspace.a", "amdesign.report.b", 1, False),
               imports.Arrow("amdesign.report.b", "amdesign.workspace.a", 2, True)]
    assert imports.circles(made_up) == [["amdesign.report.b", "amdesign.workspace.a"]]
    assert [a.target for a in imports.upward(made_up)] == ["amdesign.report.b"]


FLAG = re.compile(r"(?<![\w-])--(lengths|config|sweep|ranges|force|mu)\b")
"""Flags of the commands (the ones the library once named in its errors)."""


def _messages(tree: ast.AST) -> list[tuple[int, str]]:
    """The string literals of a module that are not docstrings, with their lines (an
    f-string's literal parts joined); a string quoting a whole command line for the
    reader (``amdesign simulate --model 3d``) is documentation and left out."""
    docstrings = set()  # and attribute docstrings: every string standing as a statement
    for node in ast.walk(tree):
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            docstrings.add(id(node.value))
        if isinstance(node, ast.JoinedStr):  # its parts are read with it
            docstrings.update(id(v) for v in node.values)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and id(node) not in docstrings:
            out.append((node.lineno, node.value))
        elif isinstance(node, ast.JoinedStr):
            out.append((node.lineno, "".join(v.value for v in node.values
                                             if isinstance(v, ast.Constant))))
    return [(line, text) for line, text in out if "amdesign " not in text]


QUOTING = {
    "amdesign.report.chromium": "Chromium's own command line",
    "amdesign.assumptions": "quotes the overrides the user typed, as the CLI gives them "
                            "(an assumption's source: 'the command line (--force 6)')",
}
"""Modules allowed to hold flag names, and why."""


def test_no_flag_names_in_the_library_s_messages() -> None:
    """The library's errors and labels name fields; the command line names its flags
    (``cli/``): a flag in a library message is wrong for every other caller."""
    offenders = []
    for name, path in imports.modules().items():
        if name.startswith("amdesign.cli") or name in QUOTING:
            continue
        for line, text in _messages(ast.parse(path.read_text(encoding="utf-8"))):
            if FLAG.search(text):
                offenders.append(f"{name}:{line}: {text[:80]}")
    assert offenders == []


def test_the_flag_check_can_fail() -> None:
    tree = ast.parse('"""--config in a docstring"""\nraise ValueError(f"--config {q}: bad")\n')
    assert [t for _, t in _messages(tree) if FLAG.search(t)] == ["--config : bad"]


RUNNERS = {"run_scenario", "run_touchdown", "run_envelope", "gentlest_approach",
           "friction_study", "rest_equilibrium", "simulate", "run_sweep",
           "free_flight_to_contact", "size_robot", "solve_statics", "analyse_workspace",
           "application_space", "contact_pose", "select_servos", "contact_equilibrium"}
"""The analyses' entry points: the assessment's stages run them, views read the stages."""

VIEW_EXCEPTIONS = {
    "amdesign.report.live": "the live viewer answers each slider move with the contact "
                            "equilibrium of the pose shown (no assessment stage is per pose)",
}
"""Views allowed to run an analysis, and why."""


def views_running_analyses() -> list[str]:
    """``module: name`` for each analysis entry point a view (``cli/``, ``report/``)
    imports, outside :data:`VIEW_EXCEPTIONS`."""
    mods = imports.modules()
    out = []
    for name, path in mods.items():
        if not name.startswith(("amdesign.cli", "amdesign.report")) or name in VIEW_EXCEPTIONS:
            continue
        out += [f"{name}: {r}" for r in analyses_used(ast.parse(path.read_text("utf-8")),
                                                      set(mods))]
    return sorted(out)


def analyses_used(tree: ast.AST, modules: set[str]) -> list[str]:
    """The :data:`RUNNERS` a module's code reaches: imported by name from a project
    module, or read as an attribute of a project module it imported (``import
    amdesign.x as m`` or ``from amdesign import x``, then ``m.run_envelope``)."""
    found, bound = [], set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("amdesign"):
            found += [a.name for a in node.names if a.name in RUNNERS]
            bound |= {a.asname or a.name for a in node.names
                      if f"{node.module}.{a.name}" in modules}
        elif isinstance(node, ast.Import):
            bound |= {a.asname or a.name.split(".")[0] for a in node.names
                      if a.name.startswith("amdesign")}
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr in RUNNERS:
            base = node.value
            while isinstance(base, ast.Attribute):
                base = base.value
            if isinstance(base, ast.Name) and base.id in bound:
                found.append(node.attr)
    return found


def test_views_read_the_assessment_and_run_no_analysis() -> None:
    """Every command and report section is a view of one Assessment (issue 23): none
    imports an analysis's entry point to run it itself."""
    assert views_running_analyses() == []


def test_the_view_check_can_fail() -> None:
    """Each way of reaching an entry point is seen; a stage read off the assessment is not."""
    mods = set(imports.modules())
    for code in ("from amdesign.fullsystem.wholebody.envelope import run_envelope",
                 "import amdesign.fullsystem.wholebody.envelope as e\ne.run_envelope(r)",
                 "from amdesign.fullsystem.wholebody import envelope\nenvelope.run_envelope(r)",
                 "import amdesign\namdesign.fullsystem.wholebody.envelope.run_envelope(r)"):
        assert analyses_used(ast.parse(code), mods) == ["run_envelope"], code
    assert analyses_used(ast.parse("a.envelope_3d(grid)"), mods) == []
