"""Issue 28, items 4 and 11 (outputs): a report re-run keeps the user's files; a killed
run's staging folder is removed by the next; an overlong folder name is refused first.

Item 4: a re-run deleted ``my_notes.txt`` and ``figures/annotated.png`` that a user had
added to an earlier report folder. The marker now lists the files the report wrote; a
new report replaces those and moves everything else into the new folder (the choice:
keep, rather than refuse and ask for ``--force``).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import helpers
import pytest

from amdesign.errors import AmdesignError
from amdesign.io import (
    ABANDONED_AFTER_S,
    MAKING_LOCK,
    STAGING_LOCK,
    clear_inputs,
    make_staging_folder,
    remove_stale_staging,
    write_files,
)
from amdesign.report.document import Finding, ReportDocument, Section
from amdesign.report.writer import MARKER, write_report_folder

MAIN = [sys.executable, "-c", "import sys; from amdesign.cli import main; "
        "sys.argv = ['amdesign', *sys.argv[1:]]; main()"]


@pytest.fixture(autouse=True)
def _no_inputs():
    clear_inputs()
    yield
    clear_inputs()


def _doc() -> ReportDocument:
    return ReportDocument(title="t", design="d", data={}, files=[],
                          sections=[Section(id="s", title="S", paragraphs=["p"])],
                          findings=[Finding("OK", "test", "s", None, None, "", "s", "fine")])


def _filler(*files: str, content: bytes = b"new"):
    def fill(tmp: Path) -> ReportDocument:
        for rel in files:
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp / rel).write_bytes(content)
        return _doc()
    return fill


def _dot_entries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def _locked_staging(folder: Path) -> bool:
    """Whether a staging folder in ``folder`` holds its lock file (make_staging_folder has
    returned: the run is writing its report)."""
    return any((folder / name / STAGING_LOCK).is_file() for name in _dot_entries(folder))


# --- item 4: the user's files in a report folder are kept ---------------------------------


def test_item4_a_rerun_keeps_what_the_user_added(tmp_path):
    target = tmp_path / "rep"
    write_report_folder(target, _filler("figures/torque.png", "data/sim.csv", "old.png",
                                        content=b"old"))
    (target / "my_notes.txt").write_text("mine")
    (target / "figures" / "annotated.png").write_bytes(b"my figure")
    (target / "drafts").mkdir()
    (target / "drafts" / "a.md").write_text("draft")
    write_report_folder(target, _filler("figures/torque.png", "data/sim.csv"))
    assert (target / "my_notes.txt").read_text() == "mine"
    assert (target / "figures" / "annotated.png").read_bytes() == b"my figure"
    assert (target / "drafts" / "a.md").read_text() == "draft"
    assert (target / "figures" / "torque.png").read_bytes() == b"new"
    assert not (target / "old.png").exists()  # the earlier report's, not written again
    listed = (target / MARKER).read_text().splitlines()[1:]
    assert "figures/torque.png" in listed and "my_notes.txt" not in listed
    assert _dot_entries(tmp_path) == []
    write_report_folder(target, _filler("figures/torque.png"))  # and again: still kept
    assert (target / "my_notes.txt").read_text() == "mine"


def test_item4_a_user_file_where_the_new_report_writes_is_refused(tmp_path):
    target = tmp_path / "rep"
    write_report_folder(target, _filler("a.png", content=b"old"))
    (target / "report.pdf").write_bytes(b"the user's pdf")
    with pytest.raises(AmdesignError, match="holds 'report.pdf', which the earlier report "
                                            "did not write"):
        write_report_folder(target, _filler("a.png", "report.pdf"))
    assert (target / "report.pdf").read_bytes() == b"the user's pdf"
    assert (target / "a.png").read_bytes() == b"old"
    assert _dot_entries(tmp_path) == []


def test_item4_an_earlier_marker_without_a_list(tmp_path):
    """A report written before the list: the files the new report writes are replaced,
    every other file is kept."""
    target = tmp_path / "rep"
    target.mkdir()
    (target / MARKER).write_text("written by amdesign report\n")
    (target / "index.html").write_text("old page")
    (target / "notes.txt").write_text("mine")
    write_report_folder(target, _filler("figure.png"))
    assert (target / "notes.txt").read_text() == "mine"
    assert (target / "index.html").read_text() != "old page"


# --- item 11: stale staging folders, overlong names ----------------------------------------


def test_item11_a_stale_staging_folder_is_removed_a_live_one_kept(tmp_path):
    stale = tmp_path / ".rep.abc123"
    stale.mkdir()
    (stale / STAGING_LOCK).write_text("")  # its process is gone: no one holds the lock
    (stale / "half.png").write_bytes(b"x")
    foreign = tmp_path / ".rep.mine"  # no lock file: not ours, never touched
    foreign.mkdir()
    live, fd = make_staging_folder(tmp_path, "other")
    try:
        write_report_folder(tmp_path / "rep", _filler("a.png"))
        assert not stale.exists() and foreign.is_dir()
        remove_stale_staging(tmp_path, "other")
        assert (live / STAGING_LOCK).is_file()  # held by this process: kept
    finally:
        os.close(fd)


def test_item11_a_folder_left_by_a_kill_before_its_lock_goes_once_it_is_old(tmp_path):
    """A run killed between making its staging folder and locking it leaves the folder
    empty, or with only the lock file being made: the next run removes it once it has
    not changed for ABANDONED_AFTER_S. A fresh one may be a run about to lock it, one with
    anything else in it may hold a user's files, a lock file held is a live run, and a
    folder not named as mkdtemp names one is a user's: those stay."""
    import fcntl

    def folder(name: str, files=(), age_s: float = ABANDONED_AFTER_S + 60.0) -> Path:
        path = tmp_path / name
        path.mkdir()
        for f in files:
            (path / f).write_bytes(b"")
        then = time.time() - age_s
        os.utime(path, (then, then))
        return path

    empty, making = folder(".rep.k1abcdef"), folder(".rep.k2abcdef", [MAKING_LOCK])
    fresh = folder(".rep.k3abcdef", age_s=ABANDONED_AFTER_S - 60.0)
    mine = folder(".rep.k4abcdef", ["notes.txt"])
    held = folder(".rep.k5abcdef", [MAKING_LOCK])
    users = [folder(".rep.old"), folder(".rep.d"), folder(".rep.k6abcdefg")]  # not mkdtemp's
    fd = os.open(held / MAKING_LOCK, os.O_RDWR)
    fcntl.flock(fd, fcntl.LOCK_EX)
    os.utime(held, (time.time() - 2 * ABANDONED_AFTER_S,) * 2)
    try:
        write_report_folder(tmp_path / "rep", _filler("a.png"))
    finally:
        os.close(fd)
    assert not empty.exists() and not making.exists()
    assert fresh.is_dir() and (mine / "notes.txt").is_file() and (held / MAKING_LOCK).is_file()
    assert all(u.is_dir() for u in users)  # a user's empty folders of such names stay
    assert (tmp_path / "rep" / "a.png").is_file()


def test_item11_output_sets_clean_up_after_a_killed_run_too(tmp_path):
    stale = tmp_path / ".out.x1"
    stale.mkdir()
    (stale / STAGING_LOCK).write_text("")
    write_files(tmp_path / "out", {"a.txt": "a"})
    assert _dot_entries(tmp_path) == [] and (tmp_path / "out" / "a.txt").is_file()


def test_item11_an_overlong_report_folder_name_is_refused_before_the_work(tmp_path):
    called = []
    with pytest.raises(AmdesignError, match="folder name is 300 bytes; at most 255"):
        write_report_folder(tmp_path / ("a" * 300), lambda tmp: called.append(tmp))
    assert called == [] and list(tmp_path.iterdir()) == []


def test_item4_11_cli_rerun_after_a_sigkill(tmp_path, quick_report):
    """The issue's sequence: a report, the user's notes, a run killed with SIGKILL, a run
    again: the notes are there, no staging folder is left. (The first report is the shared
    quick report's folder, copied: what an earlier run leaves is a report folder.)

    The folder is ``x[/]/rep[v2]`` (issue 28 item 6, test_fuzz_names: a closing tag and a
    tag rich took as a style): the run again also checks that the path it prints is the
    path as given, so that check costs no report of its own."""
    out = tmp_path / "x[/]" / "rep[v2]"
    work = out.parent  # where the staging folder is made
    shutil.copytree(quick_report.folder, out)
    (out / "my_notes.txt").write_text("mine")
    (out / "figures" / "annotated.png").write_bytes(b"my figure")
    proc = subprocess.Popen([*MAIN, "-q", "report", "-o", out.name, *helpers.KILLED_RUN],
                            cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    # killed while it writes: once its staging folder holds the lock (a kill between
    # mkdtemp and the lock, microseconds that a loaded machine can stretch to a time
    # slice, leaves an empty folder that a run removes only once it is old: the test
    # before this one)
    while not _locked_staging(work) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the report ended before the kill"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    assert _dot_entries(work), "the killed run left its staging folder"
    code, stdout, err = helpers.invoke_main(["-q", "report", "-o", str(out),
                                             "--samples", "1000", "--grid", "5"])
    assert code == 0, err
    assert _dot_entries(work) == []
    assert (out / "my_notes.txt").read_text() == "mine"
    assert (out / "figures" / "annotated.png").read_bytes() == b"my figure"
    assert (out / "index.html").is_file()
    assert f"{out}/index.html" in stdout.replace("\n", ""), \
        f"item 6: the printed path is not the folder as given: {stdout!r}"


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
@pytest.mark.parametrize(("command", "needle"), [
    (["workspace", "--samples", "300"], "nothing can be written in '/proc'"),
    (["size", "--samples", "300"], "nothing can be written in '/proc'"),
    (["report"], "cannot write the report into"),
])
def test_an_output_nothing_can_be_written_to_is_refused_before_the_work(command, needle):
    """/proc takes no new files: the command says so in one line before it analyses
    anything (no progress line; before: workspace and size did the whole analysis, then
    failed)."""
    code, out, err = helpers.invoke_main([*command, "-o", "/proc/amdesign-test-out"])
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 1 and len(lines) == 1, err
    assert lines[0].startswith("error: ") and needle in lines[0], lines
