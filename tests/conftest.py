"""The suite's hooks: the package compiled once, the shared fixtures loaded where tests
run, and pytest-xdist's work units.

The fixtures (the default robot, example-robot-data's borinot, the reports several modules
read) are in ``shared_fixtures.py``, a plugin :func:`pytest_configure` loads on each worker and in
a run without workers. This file imports nothing heavy, because the controller of a
distributed run, which runs no test, loads it before it starts the workers. The tests
folder is put on the path so ``shared_fixtures.py``, ``helpers.py`` (shared helpers: CLI runner,
URDF writers) and ``browser.py`` import.
"""

import compileall
import sys
from importlib.util import find_spec
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

SHARED_REPORT_UNIT = "quick_report"
"""The work unit of every test module that reads the shared quick report (the fixture
``quick_report``): they run on one worker, so the report is built once per run, not once
per worker (a report costs ~10 s of CPU)."""

BARE_URDF_UNIT = "bare_urdf_report"
"""The work unit of every test module that reads the shared bare-URDF report (the fixture
``bare_urdf_report``), for the same reason."""

OPTIMIZED_UNIT = "optimized_report"
"""The work unit of every test module that reads the shared optimise-then-report run (the
fixture ``optimized_report``), for the same reason."""

SHARED_FIXTURES = {"quick_report": SHARED_REPORT_UNIT, "bare_urdf_report": BARE_URDF_UNIT,
                   "optimized_report": OPTIMIZED_UNIT}
"""Session fixtures built once per run: the modules that use one share its work unit (a
module using two joins their units into one)."""

LONGEST_FIRST = (
    SHARED_REPORT_UNIT, BARE_URDF_UNIT, "test_compare.py", "test_verdict.py",
    "test_batch_structure_props.py", "test_cli_habits.py", "test_fuzz_memory.py",
    "test_any_chain.py", "test_cli_fast.py", "test_cli_property.py", "test_viewer.py",
    "test_cli_statics_simulate.py", "test_safety_input.py", "test_safety_output.py",
    "test_viewer_live.py", "test_optimize.py", "test_golden_json.py",
)
"""The work units handed out first, longest first (``--durations=0`` summed per unit,
2026-12-21, load ~2: 60 s the quick-report unit, which the optimised report's modules
joined, 33 s the bare-URDF unit, then 6-23 s each, of a 2-core run's ~358 s): a long unit
handed out last would run alone at the end while the other worker waits. Only the order
changes; every other module follows in collection order."""


def pytest_configure(config: pytest.Config) -> None:
    """Compile the package under test once, in the controller, before the workers start;
    load the shared fixtures (``shared_fixtures.py``) wherever tests run.

    With ``PYTHONDONTWRITEBYTECODE=1`` set and the package installed editable (or run
    from ``src`` on ``PYTHONPATH``) no process writes bytecode, so each of the suite's
    ~30 processes that import amdesign (the pytest-xdist workers and the subprocesses
    the tests start) compiled what it imports of the ~180 sources again (measured
    2026-12-21: ~0.1 s of CPU for a command's imports, ~0.3 s for every module; the
    compile here 0.35-0.4 s once, 0.03 s when up to date). Python reads existing ``.pyc``
    files whatever that variable says, so this writes them once:
    ``__pycache__/*.pyc`` beside the sources of the ``amdesign`` package
    (git-ignored: ``.gitignore``'s ``__pycache__/``), what ``pip install .`` writes at
    install. Files whose ``.pyc`` is up to date are only stat'ed. Skipped on a worker
    (its controller did it) and where the folder cannot be written (a read-only install
    keeps its own bytecode or none).

    The fixtures' plugin imports the analyses, the report and the CLI (~2.3 s of CPU), so
    the controller of a distributed run (pytest-xdist's own test: a distribution mode and
    workers to start, and not collecting itself as ``--collect-only`` and ``--fixtures``
    do) does not load it; a worker and a run without workers (``-n 0``) do."""
    worker = hasattr(config, "workerinput")
    if not worker:
        compileall.compile_dir(find_spec("amdesign").submodule_search_locations[0], quiet=2)
    collects_here = any(config.getoption(name, False) for name in (
        "collectonly", "showfixtures", "show_fixtures_per_test"))
    controller = (not worker and config.getoption("dist", "no") != "no"
                  and bool(config.getoption("tx", None)) and not collects_here)
    if not controller:
        config.pluginmanager.import_plugin("shared_fixtures")


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """The suite's work units for pytest-xdist (``--dist loadgroup`` in pyproject): each
    test module is one unit (one worker runs it, so its module fixtures are built once),
    except that the modules reading a shared report are one unit together
    (:data:`SHARED_FIXTURES`). On a worker the units are ordered as
    :data:`LONGEST_FIRST` says (the scheduler hands them out in collection order,
    ``--no-loadscope-reorder``); ``pytest -n 0`` runs the tests in collection order."""
    shared: dict[Path, str] = {}  # module -> its shared unit
    for fixture, name in SHARED_FIXTURES.items():
        users = {item.path for item in items if fixture in item.fixturenames}
        joined = {shared[path] for path in users if path in shared}
        name = min(joined) if joined else name  # a module in two: one unit for both
        for path, u in shared.items():
            if u in joined:
                shared[path] = name
        shared.update(dict.fromkeys(users, name))
    unit = {}
    for item in items:
        unit[item] = shared.get(item.path, item.nodeid.split("::")[0])
        item.add_marker(pytest.mark.xdist_group(unit[item]))
    if hasattr(config, "workerinput"):  # a pytest-xdist worker; sorted() is stable
        rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
        items[:] = sorted(items, key=lambda item: rank.get(Path(unit[item]).name, len(rank)))
