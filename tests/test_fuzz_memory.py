"""Issue 28, item 2 (and 8): the workspace's memory is bounded for any joint count.

A 4-joint planar chain of 0.08 m links took all the machine's memory (a pitch-band grid
of 193³ x 13 corners); 20 or more joints ended in numpy's dimension limits. The bound
(:data:`WORKSPACE_GROWTH_MB`) is the peak resident memory the analysis adds to a process
that has already imported amdesign and built the robot, measured with ``getrusage`` in
a subprocess whose address space is capped, so that a regression fails quickly instead
of taking the machine.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from chains import chain_urdf

WORKSPACE_GROWTH_MB = 512
"""The stated bound: ``analyse_workspace`` grows the process (and each forked sweep
worker) by at most this many MB, whatever the joint count (measured: 40-160 MB for 4 to
50 joints at 20,000 to 1,000,000 samples)."""

_CHILD = r"""
import json, resource, sys, time
resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
from amdesign.robot import load_robot
from amdesign.workspace.analysis import analyse_workspace
robot = load_robot(sys.argv[1], "tip")
analyse_workspace(robot, robot.design.task, samples=1000)  # imports, compiled plans
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
started = time.perf_counter()
res = analyse_workspace(robot, robot.design.task, samples=int(sys.argv[2]))
print(json.dumps({
    "growth_MB": (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024,
    "children_MB": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024,
    "time_s": time.perf_counter() - started,
    "method": res.summary.application_space.section_method,
}))
"""


def planar_chain(n: int) -> str:
    """``n`` revolute joints about y, 0.08 m apart: a planar arm in the body's X-Z plane."""
    return chain_urdf([("revolute", "0 1 0")] * n, step=0.08, name=f"planar{n}")


@pytest.mark.parametrize("joints", [4, 8, 20])
def test_item2_workspace_memory_is_bounded_for_any_joint_count(tmp_path, joints):
    path = tmp_path / f"planar{joints}.urdf"
    path.write_text(planar_chain(joints))
    run = subprocess.run([sys.executable, "-c", _CHILD, str(path), "20000"],
                         capture_output=True, text=True, timeout=180)
    assert run.returncode == 0, run.stderr[-2000:]
    got = json.loads(run.stdout.splitlines()[-1])
    assert got["growth_MB"] <= WORKSPACE_GROWTH_MB, got
    assert got["children_MB"] <= WORKSPACE_GROWTH_MB, got
    if joints > 3:  # more free joints than a pitch-band grid resolves: from the samples
        assert got["method"].startswith("sampled configurations only"), got


def test_item2_the_band_grid_keeps_its_resolution_where_it_applies():
    """Two free joints keep the 193 x 193 x 13 corners they had (results unchanged)."""
    from amdesign.workspace.region import BAND_CORNERS

    assert 193 * 193 * 13 <= BAND_CORNERS


# --- item 8: long runs state their expected time, and the time left ------------------------


def _clock(monkeypatch) -> list[float]:
    from amdesign.cli import progress as progress_module

    now = [0.0]
    monkeypatch.setattr(progress_module.time, "perf_counter", lambda: now[0])
    return now


def test_item8_a_long_stage_states_its_expected_time_then_the_time_left(monkeypatch, capsys):
    from amdesign.cli.progress import StageLog

    now = _clock(monkeypatch)
    log = StageLog("workspace", 6, counts=False)
    log.stage("sweep")
    now[0] = 2.0
    log.part(0.01)  # 1 % in 2 s: 200 s in all
    now[0] = 20.0
    log.part(0.1)
    now[0] = 40.0
    log.part(0.2)
    lines = capsys.readouterr().err.splitlines()
    assert lines == ["amdesign: workspace [1/6] sweep: expected to take about 3 min "
                     "(3 min left)",
                     "amdesign: workspace [1/6] sweep 10 %, about 3 min left",
                     "amdesign: workspace [1/6] sweep 20 %, about 3 min left"]


def test_item8_a_counted_task_states_it_too(monkeypatch, capsys):
    from amdesign.cli.progress import StageLog

    now = _clock(monkeypatch)
    log = StageLog("designs", 1000, counts=True)
    now[0] = 3.0
    log.done(10)  # the first report: the rate is measured from here (start-up left out)
    now[0] = 30.0
    log.done(100)  # 90 more in 27 s: 270 s left, 5 min in all
    assert capsys.readouterr().err.splitlines() == [
        "amdesign: designs expected to take about 5 min (4 min left)",
        "amdesign: designs 100/1000, about 4 min left"]


def test_item8_a_short_stage_states_nothing(monkeypatch, capsys):
    from amdesign.cli.progress import StageLog

    now = _clock(monkeypatch)
    log = StageLog("workspace", 6, counts=False)
    log.stage("sweep")
    now[0] = 1.5
    log.part(0.5)  # 3 s in all: below the 10 s after which an estimate is stated
    assert "expected" not in capsys.readouterr().err


def test_item8_the_workspace_sweep_reports_its_progress(default_robot):
    from amdesign.workspace.analysis import analyse_workspace

    seen: list[float] = []
    analyse_workspace(default_robot, default_robot.design.task, samples=40_000, chunk=4096,
                      sweep_progress=seen.append)
    assert len(seen) > 3 and seen == sorted(seen) and seen[-1] == 1.0


def test_item8_the_workspace_command_gives_the_sweep_its_progress(monkeypatch):
    import helpers

    import amdesign.assessment as cmd

    got = {}
    real = cmd.analyse_workspace

    def spy(robot, task, **kwargs):
        got.update(kwargs)
        return real(robot, task, **kwargs)

    monkeypatch.setattr(cmd, "analyse_workspace", spy)
    code, _, err = helpers.invoke_main(["workspace", "--samples", "2000"])
    assert code == 0, err
    assert callable(got.get("sweep_progress"))
