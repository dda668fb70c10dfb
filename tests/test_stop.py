"""A stop asked for by a signal whose interrupt a finaliser swallowed still stops the
command before it commits output, and the swallowed interrupt prints no traceback."""

import gc
import io
import sys

import pytest

from amdesign import stop
from amdesign.io import atomic_write_text, write_file_set


@pytest.fixture(autouse=True)
def _no_stop_left():
    stop.clear()
    yield
    stop.clear()


def test_a_lost_stop_is_raised_before_output_is_committed(tmp_path):
    stop.request("SIGTERM")
    with pytest.raises(KeyboardInterrupt, match="SIGTERM"):
        atomic_write_text(tmp_path / "out.json", "{}")
    with pytest.raises(KeyboardInterrupt):
        write_file_set(tmp_path / "set", lambda d: [atomic_write_text(d / "a.txt", "a")])
    assert list(tmp_path.iterdir()) == []
    stop.clear()
    assert atomic_write_text(tmp_path / "out.json", "{}").read_text() == "{}"


def test_a_lost_stop_ends_the_command_at_its_next_stage():
    from amdesign.cli.progress import Progress, StageLog

    Progress().stage("one")
    stop.request("SIGHUP")
    for shown in (Progress(), StageLog("report", 3, counts=False)):
        with pytest.raises(KeyboardInterrupt, match="SIGHUP"):
            shown.stage("two")


def test_an_interrupt_swallowed_by_a_finaliser_prints_nothing(monkeypatch):
    class Finalised:
        def __del__(self):
            raise KeyboardInterrupt("SIGTERM")

    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    monkeypatch.setattr(sys, "unraisablehook", sys.__unraisablehook__)
    stop.quiet_lost_interrupts()
    stop.quiet_lost_interrupts()  # once only: a second call keeps the one hook
    assert getattr(sys.unraisablehook, "_amdesign_stop", False)
    stop.request("SIGTERM")
    Finalised()
    gc.collect()
    assert err.getvalue() == ""
    stop.clear()  # without a stop asked for, the report is the usual one
    Finalised()
    gc.collect()
    assert "KeyboardInterrupt" in err.getvalue()
