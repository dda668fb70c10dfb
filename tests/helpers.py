"""Helpers shared by several test modules (fixtures live in ``shared_fixtures.py``).

- the CLI: one :class:`CliRunner`, :func:`invoke`, :func:`invoke_main` (through the console
  entry point), :func:`ok_json`, :func:`one_line_error`;
- URDF text: :func:`link_xml`, :func:`joint_xml` (lengths in m, angles in rad, masses in
  kg, inertias in kg·m²);
- :func:`robot_fixture`: a fixture that runs a module's tests once per reference robot;
- :func:`random_configs`: seeded configurations within a robot's joint limits.

``conftest.py`` puts this folder on ``sys.path``, so test modules ``import helpers``.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from dataclasses import dataclass
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from click.testing import Result
from typer.testing import CliRunner

from amdesign.assessment import Assessment, AssessOptions
from amdesign.cli import main
from amdesign.cli.app import app
from amdesign.report.document import ReportDocument

runner = CliRunner()


def invoke(*args) -> Result:
    """Run ``amdesign ARGS...`` in-process; every argument is passed as ``str``."""
    return runner.invoke(app, [str(a) for a in args])


def invoke_main(args: list[str], entry=None) -> tuple[int, str, str]:
    """Run ``amdesign ARGS`` through the console entry point (or ``entry``, which exits
    or returns the code); (exit code, stdout, stderr)."""
    handlers = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    argv, environ = sys.argv, dict(os.environ)  # the entry point sets thread variables
    with runner.isolation() as (out, err, _):
        sys.argv = ["amdesign", *args]
        try:
            code = (entry or main)() or 0
        except SystemExit as exit_:
            code = exit_.code if isinstance(exit_.code, int) else 1
        finally:
            sys.argv = argv
            os.environ.clear()
            os.environ.update(environ)
            for s, h in handlers.items():
                signal.signal(s, h)
        return code, out.getvalue().decode(), err.getvalue().decode()


def ok_json(result: Result):
    """The command succeeded and its stdout is exactly one JSON document (json.loads
    rejects trailing data); returns the document."""
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def one_line_error(result: Result, *needles: str, stage_log: bool = False) -> str:
    """The command failed with exactly one ``error: ...`` line on stderr that contains
    every needle, and no traceback; returns the line. ``stage_log``: off a terminal the
    stage log (``amdesign: <step>`` lines) may precede the error; those are not counted."""
    assert result.exit_code != 0, result.output
    assert "Traceback" not in result.output
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()
             and not (stage_log and ln.startswith("amdesign: "))]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: "), lines[0]
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def _xyz(v) -> str:
    return v if isinstance(v, str) else " ".join(repr(float(x)) for x in v)


def link_xml(
    name: str,
    mass: float | None = 1.0,
    com="0.01 0.02 0.03",
    rpy="0 0 0",
    inertia=(0.01, 0.02, 0.015, 0.001, 0.0, 0.002),
) -> str:
    """A ``<link>`` with an inertial: mass (kg), CoM ``com`` and inertial axes ``rpy`` in
    the link frame, ``inertia`` = (ixx, iyy, izz, ixy, ixz, iyz) kg·m² about the CoM in
    the inertial axes. ``mass=None``: a link with no inertial (a frame)."""
    if mass is None:
        return f'<link name="{name}"/>'
    ixx, iyy, izz, ixy, ixz, iyz = (repr(float(v)) for v in inertia)
    return (f'<link name="{name}"><inertial><origin xyz="{_xyz(com)}" rpy="{_xyz(rpy)}"/>'
            f'<mass value="{float(mass)!r}"/><inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" '
            f'ixy="{ixy}" ixz="{ixz}" iyz="{iyz}"/></inertial></link>')


def joint_xml(name, kind, parent, child, xyz, rpy, axis="1 0 0", lo=-2.5, hi=2.5) -> str:
    """A ``<joint>`` of ``kind`` (revolute, continuous, prismatic or fixed) from ``parent``
    to ``child`` at ``xyz`` (m) / ``rpy`` (rad) with ``axis`` in the joint frame;
    ``lo``/``hi`` the limits (rad or m; a continuous joint has none)."""
    head = (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{_xyz(xyz)}" rpy="{_xyz(rpy)}"/>')
    if kind == "fixed":
        return head + "</joint>"
    limit = ('<limit effort="5" velocity="3"/>' if kind == "continuous" else
             f'<limit lower="{float(lo)!r}" upper="{float(hi)!r}" effort="5" velocity="3"/>')
    return f'{head}<axis xyz="{_xyz(axis)}"/>{limit}</joint>'


def robot_fixture(*names: str):
    """A module-scoped fixture, parametrized over the named reference robots
    (``"default"``: the default design, ``"borinot"``: example-robot-data's borinot).

    Use as ``robot = robot_fixture("default", "borinot")`` in a test module.
    """
    fixtures = {"default": "default_robot", "borinot": "borinot"}

    def _robot(request):
        return request.getfixturevalue(fixtures[request.param])

    # the fixture belongs to the module that makes it: `pytest --fixtures` lists each
    # module's under its own name (pytest sorts them by module, and several of one name
    # and one module stopped it with a TypeError comparing two FixtureDefs)
    _robot.__module__ = sys._getframe(1).f_globals.get("__name__", __name__)
    return pytest.fixture(scope="module", params=names)(_robot)


def random_configs(robot, n: int, seed: int) -> np.ndarray:
    """``n`` configurations (n, nq) uniform within ``robot``'s joint limits, rad or m,
    from ``numpy.random.default_rng(seed)``."""
    return np.random.default_rng(seed).uniform(robot.q_lower, robot.q_upper,
                                               size=(n, robot.nq))


def assessment(robot, task=None, **options):
    """The assessment of ``robot`` (its design's task unless ``task``) with ``options``
    (:class:`amdesign.assessment.AssessOptions` fields)."""
    from amdesign.assessment import AssessOptions, assess

    return assess(robot, task, AssessOptions(**options))


def task_of(robot, **changes):
    """The design's task of ``robot`` with ``changes`` (Task fields)."""
    return robot.design.task.replace(**changes)


def load_case(robot, force_N=None, friction_force_N=None, mu=None, wall_normal=None,
              attitude="contact"):
    """The load case of the design's task with another force (N), friction force (N) or
    ratio ``mu``, or wall normal: the task changed, then :func:`make_load_case`."""
    from amdesign.sizing.loads import make_load_case

    task = robot.design.task
    F = task.force_N if force_N is None else float(force_N)
    if friction_force_N is not None:
        mu = float(friction_force_N) / F
    task = task.replace(force_N=force_N, friction_coefficient=mu,
                        wall_normal=None if wall_normal is None else list(wall_normal))
    return make_load_case(robot, task, attitude)


_Q_CONTACT: dict = {}


def q_contact(robot):
    """The contact pose's configuration of ``robot`` (its design's task, the default
    assessment), remembered per robot: what the 3-D runs press at."""
    key = id(robot)
    if key not in _Q_CONTACT:
        _Q_CONTACT[key] = (robot, assessment(robot).contact_config)
    return _Q_CONTACT[key][1]


class _Images(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.src: list[str] = []
        self.ids: set[str] = set()
        self.hrefs: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.src.append(a["src"])
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and a.get("href", "").startswith("#"):
            self.hrefs.append(a["href"][1:])


def check_report_folder(folder: Path) -> _Images:
    """A report folder is whole: every image on its page is a file in it, every in-page
    link has its target, report.md shows the same images, and the URDF, mesh and JSON are
    there; returns the page's images, ids and links."""
    html = (folder / "index.html").read_text()
    parser = _Images()
    parser.feed(html)
    assert parser.src, "the report shows no figure"
    for src in parser.src:
        assert not src.startswith(("http:", "https:", "/")), src
        assert (folder / src).is_file(), f"missing image {src}"
    for ref in parser.hrefs:
        assert ref in parser.ids, f"dangling link #{ref}"
    md = (folder / "report.md").read_text()
    for src in parser.src:
        assert f"]({src})" in md, f"{src} missing from report.md"
    for name in ("robot.urdf", "workspace.stl", "report.json"):
        assert (folder / name).is_file()
    return parser


KILLED_RUN = ["--samples", "1000", "--grid", "5"]
"""The options of a report a test stops with a signal once its staging folder exists. The
staging folder is made after the assessment, so the assessment's samples only delay the
signal (300 000 samples cost seconds before it); from there the report still builds its
3-D runs and figures (seconds at any --samples), so the signal lands while the report is
being written, and the test asserts that it did (the process had not ended)."""


BORINOT_URDF = "borinot_description/urdf/borinot_flying_arm_2.urdf"
"""example-robot-data's borinot flying arm (the fixtures ``borinot_path`` and ``borinot``)."""
BORINOT_EE = "flying_arm_2__ee"
"""borinot's end-effector frame."""

QUICK = AssessOptions(samples=8_000, seed=1, sweep_grid=6, select=True)
"""The options of the shared quick report: few samples, a small feasibility map, the
servos chosen (every section of a default report is there)."""


@dataclass(frozen=True)
class QuickReport:
    """The default design's report at :data:`QUICK`: the assessment it views, its folder
    and its document. Shared by every test module that reads a default report (a report
    costs ~10 s of CPU, most of it the 3-D runs and the figures): tests read it, never
    write into its folder (a test that changes a report copies the folder first)."""

    assessment: Assessment
    folder: Path
    doc: ReportDocument


BARE_URDF_NAME = "../../[/]escaped"
"""The robot name the shared bare-URDF report's URDF is given (issue 28 items 1 and 6: a
name like a path, with a closing tag rich would take as markup)."""

BARE_URDF_RUN = ["--samples", "1000", "--grid", "5"]
"""The options of the shared bare-URDF report (besides ``-q``, ``--urdf`` and
``--ee-frame``): few samples, the smallest feasibility map."""


@dataclass(frozen=True)
class BareUrdfReport:
    """The report of example-robot-data's borinot URDF given alone (``report --urdf
    --ee-frame``, no design file), its ``<robot name>`` set to :data:`BARE_URDF_NAME`, run
    through the console entry point with ``-q`` and no ``--out`` from ``work``, a folder
    two levels below ``root`` (where the URDF is): one report for test_robot_source (a bare
    URDF's report names it and what it borrowed) and test_fuzz_names (a name like a path
    and markup stays one folder in ``work/reports``, printed as written). Tests read it,
    never write into its folders."""

    root: Path
    work: Path
    code: int
    stdout: str
    stderr: str


OPTIMIZE_SMALL = ["optimize", "--grid", "3", "--samples", "1500", "--verify-samples", "3000",
                  "--workers", "1"]
"""A small ``optimize`` run: a 3 x 3 grid over (l2, l3) at 1500 samples, the
recommendation re-assessed at 3000, evaluated in one process."""

OPTIMIZED_REPORT_RUN = ["--samples", "3000", "--grid", "5", "--strict", "--optimize",
                        "--optimize-grid", "3", "--json"]
"""The options of the shared optimised report (besides ``--design`` and ``-o``): at the
samples :data:`OPTIMIZE_SMALL` re-assessed its recommendation with, under ``--strict``,
with a 3 x 3 optimisation section."""


@dataclass(frozen=True)
class OptimizedReport:
    """``optimize`` (:data:`OPTIMIZE_SMALL`, ``--json -o optimize``) and the report of the
    design file it recommends (``report --design optimize/best_design.toml``
    :data:`OPTIMIZED_REPORT_RUN` ``-o report``): one report for test_cli_optimize (the
    recommended design passes ``--strict`` at the re-assessment's samples) and test_report
    (a report's optimisation section). ``optimize``/``report``: their CliRunner results and
    folders. Tests read them, never write into the folders."""

    optimize: Result
    optimize_folder: Path
    report: Result
    report_folder: Path
