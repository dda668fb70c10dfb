"""The suite's shared fixtures: the default robot, example-robot-data's borinot and the
reports several modules read (each built once per test process).

A plugin, not ``conftest.py`` itself: ``conftest.py`` loads it on each pytest-xdist worker
and in a run without workers (``pytest -n 0``), not in the controller of a distributed run,
which runs no test: importing the analyses, the report and the CLI there cost ~2.3 s of CPU
before the workers started.

``robot`` is the default design's robot, the one most modules test; a module that tests
other robots defines its own ``robot`` (e.g. ``robot = helpers.robot_fixture("default",
"borinot")``).
"""

from functools import partial
from importlib import resources
from pathlib import Path

import pytest
from helpers import (
    BARE_URDF_NAME,
    BARE_URDF_RUN,
    BORINOT_EE,
    BORINOT_URDF,
    OPTIMIZE_SMALL,
    OPTIMIZED_REPORT_RUN,
    QUICK,
    BareUrdfReport,
    OptimizedReport,
    QuickReport,
    invoke_main,
    runner,
)

from amdesign.assessment import assess
from amdesign.cli.app import app
from amdesign.design import default_design
from amdesign.optimize.execution import run_optimize
from amdesign.report.build import build_report
from amdesign.report.writer import write_report_folder
from amdesign.robot import example_robot_urdf, load_robot, robot_from_design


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
