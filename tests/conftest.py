"""Shared fixtures: the default robot, example-robot-data's borinot and the default design's
quick report (each built once per test process).

``robot`` is the default design's robot, the one most modules test; a module that tests
other robots defines its own ``robot`` (e.g. ``robot = helpers.robot_fixture("default",
"borinot")``). The tests folder is put on the path so ``helpers.py`` (shared helpers:
CLI runner, URDF writers) and ``browser.py`` import.
"""

import compileall
import sys
from functools import partial
from importlib import resources
from pathlib import Path

import pytest
from _pytest.assertion import rewrite as assertion_rewrite
from _pytest.pathlib import fnmatch_ex

import amdesign
from amdesign.assessment import assess
from amdesign.cli.app import app
from amdesign.design import default_design
from amdesign.optimize.execution import run_optimize
from amdesign.report.build import build_report
from amdesign.report.writer import write_report_folder
from amdesign.robot import example_robot_urdf, load_robot, robot_from_design

sys.path.insert(0, str(Path(__file__).parent))

from helpers import (  # noqa: E402 (the tests folder is on the path now)
    BARE_URDF_NAME,
    BARE_URDF_RUN,
    OPTIMIZE_SMALL,
    OPTIMIZED_REPORT_RUN,
    QUICK,
    BareUrdfReport,
    OptimizedReport,
    QuickReport,
    invoke_main,
    runner,
)

BORINOT_URDF = "borinot_description/urdf/borinot_flying_arm_2.urdf"
BORINOT_EE = "flying_arm_2__ee"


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
    """Compile the package under test once, in the controller, before the workers start
    (and write the test modules' rewritten bytecode: :func:`_rewrite_test_modules`).

    With ``PYTHONDONTWRITEBYTECODE=1`` set and the package installed editable (or run
    from ``src`` on ``PYTHONPATH``) no process writes bytecode, so each of the suite's
    ~30 processes that import amdesign (the pytest-xdist workers and the subprocesses
    the tests start) compiled what it imports of the ~180 sources again (measured
    2026-12-21: ~0.1 s of CPU for a command's imports, ~0.3 s for every module; the
    compile here 0.35-0.4 s once, 0.03 s when up to date). Python reads existing ``.pyc``
    files whatever that variable says, so this writes them once:
    ``__pycache__/*.pyc`` beside the sources of the imported ``amdesign`` package
    (git-ignored: ``.gitignore``'s ``__pycache__/``), what ``pip install .`` writes at
    install. Files whose ``.pyc`` is up to date are only stat'ed. Skipped on a worker
    (its controller did it) and where the folder cannot be written (a read-only install
    keeps its own bytecode or none)."""
    if hasattr(config, "workerinput"):
        return
    compileall.compile_dir(Path(amdesign.__file__).parent, quiet=2)
    _rewrite_test_modules(config)


def _rewrite_test_modules(config: pytest.Config) -> None:
    """Write pytest's rewritten bytecode of the test modules once, in the controller.

    pytest rewrites the asserts of every test module it imports (parse, rewrite, compile:
    2-3.4 s of CPU for this folder's modules, measured 2026-12-21) and caches the result
    in ``__pycache__`` (``*.pytest-*.pyc``, git-ignored) only when bytecode may be written;
    with
    ``PYTHONDONTWRITEBYTECODE=1`` each worker did it again on every run. A worker reads a
    cached file whatever that variable says (pytest checks it against the source's hash),
    so this writes them: a fresh clone's run pays once instead of once per worker, a later
    run not at all. It uses pytest's own rewrite functions (``_pytest.assertion.rewrite``,
    internal): if they change, or the assert mode is not ``rewrite``, it does nothing and
    each worker rewrites as before."""
    try:
        if config.getoption("assertmode") != "rewrite":
            return
        state = config.stash[assertion_rewrite.assertstate_key]
        patterns = config.getini("python_files")
        tail = assertion_rewrite.PYC_TAIL
        for folder in config.getini("testpaths") or ["."]:
            for fn in sorted((config.rootpath / folder).rglob("*.py")):
                if fn.name != "conftest.py" and not any(fnmatch_ex(p, fn) for p in patterns):
                    continue
                pyc = assertion_rewrite.get_cache_dir(fn) / (fn.name[:-3] + tail)
                if assertion_rewrite._read_pyc(fn, pyc) is not None:
                    continue  # up to date
                if not assertion_rewrite.try_makedirs(pyc.parent):
                    return  # a read-only folder
                source_hash, co = assertion_rewrite._rewrite_test(fn, config)
                assertion_rewrite._write_pyc(state, co, source_hash, pyc)
    except Exception:  # noqa: BLE001 (a speed-up only: the workers rewrite as they did)
        return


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


@pytest.fixture(scope="session")
def default_robot():
    return robot_from_design(default_design())


@pytest.fixture(scope="session")
def robot(default_robot):
    """The default design's robot (shared: analyses must not modify it)."""
    return default_robot


@pytest.fixture(scope="session")
def borinot_path():
    return example_robot_urdf(BORINOT_URDF)


@pytest.fixture(scope="session")
def borinot(borinot_path):
    return load_robot(borinot_path, BORINOT_EE)


@pytest.fixture(scope="session")
def default_toml() -> str:
    """The embedded default design file's text."""
    return resources.files("amdesign.data").joinpath("default_design.toml").read_text()


@pytest.fixture(scope="session")
def params(default_robot):
    """The planar contact model of the default design at the paper's contact pose,
    (0, 35, -35)° (tool horizontal in the body, as ``--config`` would give it): the paper's
    statements about its model hold there."""
    from amdesign.contact import horizontal_tool_config
    from amdesign.fullsystem.planar.params import planar_params

    return planar_params(default_robot, default_robot.design.task,
                         horizontal_tool_config(default_robot), True)


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory, default_robot) -> QuickReport:
    a = assess(default_robot, options=QUICK)
    folder = tmp_path_factory.mktemp("quick") / "m100"
    doc = write_report_folder(folder, lambda tmp: build_report(a, tmp))
    return QuickReport(a, folder, doc)


@pytest.fixture(scope="session")
def bare_urdf_report(tmp_path_factory, borinot_path) -> BareUrdfReport:
    """The report of borinot's URDF given alone and named like a path with markup
    (:class:`helpers.BareUrdfReport`: what it is and who reads it)."""
    root = tmp_path_factory.mktemp("bare")
    text = Path(borinot_path).read_text()
    head = '<robot name="borinot_flynig_arm_2">'
    assert text.count(head) == 1, f"borinot's URDF no longer opens with {head}"
    (root / "robot.urdf").write_text(text.replace(head, f'<robot name="{BARE_URDF_NAME}">'))
    work = root / "a" / "b"
    work.mkdir(parents=True)
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(work)
        code, out, err = invoke_main(["-q", "report", "--urdf", str(root / "robot.urdf"),
                                      "--ee-frame", BORINOT_EE, *BARE_URDF_RUN])
    return BareUrdfReport(root, work, code, out, err)


@pytest.fixture(scope="session")
def optimized_report(tmp_path_factory) -> OptimizedReport:
    """``optimize`` then the report of its recommended design file
    (:class:`helpers.OptimizedReport`: what it is and who reads it). Both runs evaluate
    their designs in this process, as :func:`optimiser_in_process` makes ``optimize`` do
    (and the report's optimisation section with ``workers=1``, which ``report --optimize``
    leaves at all cores): a pool's workers cost ~3 s of CPU to start and import, and where
    an evaluation runs does not change what it returns (measured: the section's JSON equal
    but for executor, workers and wall time; the pool itself: test_golden_json's optimize,
    test_safety_output's pool stop)."""
    root = tmp_path_factory.mktemp("optimized")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("amdesign.optimize.execution.single_threaded_here", lambda: True)
        opt = runner.invoke(app, [*OPTIMIZE_SMALL, "--json", "-o", str(root / "optimize")])
        mp.setattr("amdesign.cli.report_cmd.run_optimize", partial(run_optimize, workers=1))
        report = runner.invoke(app, ["report", "--design", str(root / "optimize" /
                                                               "best_design.toml"),
                                     *OPTIMIZED_REPORT_RUN, "-o", str(root / "report")])
    return OptimizedReport(opt, root / "optimize", report, root / "report")


@pytest.fixture(scope="module")
def optimiser_in_process():
    """The optimiser's evaluations in this process (no worker start-up per run): its
    "single-threaded here" test answers yes for the module. Use with
    ``pytestmark = pytest.mark.usefixtures("optimiser_in_process")``."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("amdesign.optimize.execution.single_threaded_here", lambda: True)
        yield
