"""Issue 13, outputs: nothing lost, nothing half-written (cases 1-5, 9, 10, 14).

Each test names the numbered case of the issue it checks.
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import helpers
import pytest
from typer.testing import CliRunner

import amdesign.report.writer as writer
from amdesign.cli.app import app
from amdesign.errors import AmdesignError
from amdesign.io import (
    atomic_write_text,
    clear_inputs,
    note_input,
    write_file_set,
    write_files,
)
from amdesign.report.document import Finding, ReportDocument, Section
from amdesign.report.writer import MARKER, render_markdown, write_report_folder

runner = CliRunner()
MAIN = [sys.executable, "-c", "import sys; from amdesign.cli import main; "
        "sys.argv = ['amdesign', *sys.argv[1:]]; main()"]


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def one_line_error(res, *needles):
    """One error line; off a terminal the stage log ("amdesign: <step>") may precede it."""
    return helpers.one_line_error(res, *needles, stage_log=True)


def _doc(description: str = "") -> ReportDocument:
    return ReportDocument(
        title="t", design="d", data={"description": description}, files=[],
        sections=[Section(id="s", title="S", paragraphs=[description])],
        findings=[Finding("OK", "test", "s", None, None, "", "s", description or "fine")])


def _fill(tmp: Path) -> ReportDocument:
    (tmp / "figure.png").write_bytes(b"png")
    return _doc()


@pytest.fixture(autouse=True)
def _no_inputs():
    clear_inputs()
    yield
    clear_inputs()


def _leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


# --- case 1: the report target is checked again at the swap ---------------------------------


def test_case1_folder_created_during_the_report_is_kept(tmp_path):
    target = tmp_path / "T"

    def fill(tmp: Path) -> ReportDocument:
        target.mkdir()  # the user makes the folder while the report runs
        (target / "keep").write_text("x")
        return _fill(tmp)

    with pytest.raises(AmdesignError, match="not an amdesign report"):
        write_report_folder(target, fill)
    assert (target / "keep").read_text() == "x"
    assert sorted(p.name for p in target.iterdir()) == ["keep"]
    assert _leftovers(tmp_path) == []


def test_case1_an_earlier_report_is_replaced_whole(tmp_path):
    """The earlier report's own files go, also one the new report does not write; what the
    user added is kept (issue 28, item 4: tests/test_fuzz_outputs.py)."""
    target = tmp_path / "T"

    def fill_more(tmp: Path) -> ReportDocument:
        (tmp / "stale.png").write_bytes(b"old run")
        return _fill(tmp)

    write_report_folder(target, fill_more)
    write_report_folder(target, _fill)
    assert not (target / "stale.png").exists() and (target / MARKER).is_file()
    assert (target / "figure.png").read_bytes() == b"png"
    assert _leftovers(tmp_path) == []


# --- case 2: a design name is never "." or ".." ----------------------------------------------


@pytest.mark.parametrize("name", [".", "..", ".hidden", "a/b", ""])
def test_case2_dot_names_are_refused(default_toml, tmp_path, name):
    path = tmp_path / "d.toml"
    path.write_text(default_toml.replace('name = "m100-rrr"', f'name = "{name}"', 1))
    one_line_error(run("dh", "--design", path), "name")


# --- case 3: only regular files are replaced ----------------------------------------------


def test_case3_fifo_and_device_are_never_replaced(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    one_line_error(run("urdf", "-o", fifo), "not a regular file")
    assert fifo.is_fifo()
    with pytest.raises(AmdesignError, match="not a regular file"):
        atomic_write_text(Path("/dev/null"), "x")
    assert Path("/dev/null").is_char_device()


def test_case3_a_symlink_is_followed_not_replaced(tmp_path):
    real = tmp_path / "real.urdf"
    real.write_text("old")
    link = tmp_path / "link.urdf"
    link.symlink_to(real)
    atomic_write_text(link, "new")
    assert link.is_symlink() and real.read_text() == "new"


# --- case 4: never delete or replace an input ---------------------------------------------


def test_case4_report_never_replaces_a_folder_holding_its_input(tmp_path):
    target = tmp_path / "reports" / "m100-rrr"
    write_report_folder(target, _fill)
    design = target / "recommended.toml"
    design.write_text("name = 'x'\n")
    note_input(design)
    with pytest.raises(AmdesignError, match="which this command reads"):
        write_report_folder(target, _fill)
    assert design.read_text() == "name = 'x'\n"


def test_case4_report_cli_on_a_design_inside_its_own_folder(tmp_path, default_toml,
                                                            monkeypatch):
    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "reports" / "m100-rrr"
    folder.mkdir(parents=True)
    (folder / MARKER).write_text("written by amdesign report\n")
    design = folder / "best_design.toml"
    design.write_text(default_toml)
    one_line_error(run("report", "--design", design, "--samples", "1000"),
                   "inside the report folder")
    assert design.read_text() == default_toml


def test_case4_an_output_set_never_replaces_an_input(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "best_design.toml").write_text("input")
    note_input(out / "best_design.toml")
    with pytest.raises(AmdesignError, match="reads"):
        write_files(out, {"a.csv": "1\n", "best_design.toml": "new"})
    assert sorted(p.name for p in out.iterdir()) == ["best_design.toml"]
    assert (out / "best_design.toml").read_text() == "input"


# --- case 5: a failed write leaves the target as it was, and one line ----------------------


def _enospc(*_a, **_k):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_case5_a_set_that_fails_part_way_leaves_nothing(tmp_path):
    out = tmp_path / "new"

    def fill(tmp: Path) -> list[Path]:
        (tmp / "first.png").write_bytes(b"1")
        _enospc()

    with pytest.raises(AmdesignError, match="No space left"):
        write_file_set(out, fill)
    assert not out.exists() and _leftovers(tmp_path) == []


def test_case5_an_existing_folder_is_untouched_or_whole(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("user")
    (out / "a.csv").write_text("old")
    with pytest.raises(AmdesignError, match="No space left"):
        write_file_set(out, lambda tmp: [(tmp / "a.csv").write_text("new"), _enospc()])
    assert (out / "a.csv").read_text() == "old"
    written = write_files(out, {"a.csv": "new", "b.png": b"png"})
    assert written == [out / "a.csv", out / "b.png"]
    assert (out / "a.csv").read_text() == "new" and (out / "mine.txt").read_text() == "user"
    assert _leftovers(tmp_path) == []


def test_case5_cli_enospc_in_an_output_set_is_one_line(tmp_path, monkeypatch):
    import amdesign.workspace.figures as figures

    monkeypatch.setattr(figures, "write_samples", _enospc)
    out = tmp_path / "ws"
    one_line_error(run("workspace", "--samples", "2000", "-o", out), "No space left")
    assert not out.exists() and _leftovers(tmp_path) == []


def test_case5_stdout_to_dev_full_is_one_line():
    with open("/dev/full", "w") as full:
        res = subprocess.run([*MAIN, "dh"], stdout=full, stderr=subprocess.PIPE, text=True,
                             timeout=120)
    assert res.returncode == 1, res.stderr
    assert res.stderr.strip().splitlines() == ["error: cannot write the output: No space left "
                                               "on device"]


# --- case 9: long names, folders as -o, a file where the cache folder goes ---------------


def test_case9_a_name_too_long_is_refused(default_toml, tmp_path):
    path = tmp_path / "d.toml"
    path.write_text(default_toml.replace('name = "m100-rrr"', f'name = "{"n" * 300}"', 1))
    one_line_error(run("urdf", "--design", path), "name", "at most 64")


def test_case9_urdf_into_a_folder(tmp_path):
    existing = tmp_path / "existing"
    existing.mkdir()
    assert run("urdf", "-o", existing).exit_code == 0
    assert (existing / "m100-rrr.urdf").is_file()
    res = run("urdf", "-o", f"{tmp_path / 'newdir'}/")
    assert res.exit_code == 0, res.output
    assert (tmp_path / "newdir" / "m100-rrr.urdf").is_file()


def test_case9_a_file_where_the_cache_folder_goes(tmp_path, monkeypatch):
    import tempfile

    from amdesign.design import default_design
    from amdesign.errors import UrdfError
    from amdesign.robot import design_urdf_file

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    (tmp_path / f"amdesign-urdf-{os.getuid()}").write_text("not a folder")
    with pytest.raises(UrdfError, match="URDF cache .* is not a folder of this user"):
        design_urdf_file(default_design())  # where a design's URDF file is written


# --- case 10: signals clean up; a symlinked target keeps its link -------------------------


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP])
def test_case10_a_signal_during_report_leaves_nothing(tmp_path, signum):
    proc = subprocess.Popen([*MAIN, "report", *helpers.KILLED_RUN, "-o", "T"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not _leftovers(tmp_path) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the report ended before the signal"
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("error: ")
    assert list(tmp_path.iterdir()) == []


def test_case10_a_signal_held_while_the_staging_folder_is_made_leaves_nothing(tmp_path,
                                                                              monkeypatch):
    """A signal that arrives while the staging folder is made is held, then raised as the
    mask is restored on leaving that block: the cleanup must already cover it (it did not:
    the folder stayed, seen once under load as test_case10's SIGHUP run)."""
    real_held = writer.held_signals
    calls = []

    @contextmanager
    def raised_on_leaving():
        with real_held():
            yield
        calls.append(1)
        if len(calls) == 1:  # the first block: the staging folder's
            raise KeyboardInterrupt

    monkeypatch.setattr(writer, "held_signals", raised_on_leaving)
    with pytest.raises(KeyboardInterrupt):
        write_report_folder(tmp_path / "rep", _fill)
    assert calls == [1] and list(tmp_path.iterdir()) == []


def test_case10_a_symlinked_report_target_keeps_its_link(tmp_path):
    real = tmp_path / "real"
    write_report_folder(real, _fill)
    link = tmp_path / "link"
    link.symlink_to(real)
    write_report_folder(link, _fill)
    assert link.is_symlink() and (real / MARKER).is_file()
    assert _leftovers(tmp_path) == []


def test_case10_the_worker_pool_stops_at_once():
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from amdesign.optimize.execution import _stop_pool

    pool = ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn"))
    futures = [pool.submit(time.sleep, 30) for _ in range(6)]
    time.sleep(0.5)
    processes = list(pool._processes.values())
    started = time.monotonic()
    _stop_pool(pool)
    # _stop_pool terminates and joins; on a loaded machine a worker still starting up may
    # take a moment longer to be reaped: allow 10 s, far below the 30 s the tasks sleep
    while any(p.is_alive() for p in processes) and time.monotonic() - started < 10.0:
        time.sleep(0.05)
    assert all(not p.is_alive() for p in processes)
    assert time.monotonic() - started < 10.0
    # no task ran to its end: each is cancelled (queued) or failed (its worker ended). The
    # pool's manager thread settles them after the stop, cancelling or failing a queued one
    # depending on whether it sees the shutdown or the ended workers first: wait for it.
    while not all(f.done() for f in futures) and time.monotonic() - started < 10.0:
        time.sleep(0.05)
    assert all(f.done() and (f.cancelled() or f.exception() is not None) for f in futures)


# --- case 14: the Markdown report shows raw HTML, never runs it ---------------------------


def test_case14_markdown_escapes_a_script_in_the_description():
    md = render_markdown(_doc("<script>alert(1)</script> & more"))
    assert "<script>" not in md
    assert "&lt;script>alert(1)&lt;/script> & more" in md


def test_case14_markdown_escapes_what_opens_html_and_nothing_else():
    """Only what a renderer reads as raw HTML or an entity is escaped: a comparison reads
    as written in plain text (before: 'T1 &gt; T_max', '&lt; the task's 8.5 N')."""
    md = render_markdown(_doc("T1 > T_max; 2.12 N < the task's 8.5 N; a<b; x & y; "
                              "<!-- c --> </i> &amp; &#60;"))
    assert ("T1 > T_max; 2.12 N < the task's 8.5 N; a&lt;b; x & y; &lt;!-- c --> &lt;/i> "
            "&amp;amp; &amp;#60;") in md
    # a '>' opening a line would start a block quote (review): escaped there only
    quoted = render_markdown(_doc("first line\n> not a quote\n  > nor this; a > b"))
    assert "\n\\> not a quote\n  \\> nor this; a > b" in quoted


@pytest.mark.parametrize("text", [
    "# big", "- x", "+ x", "* x", "1. one", "2) two", "---", "***", "___", "```", "~~~",
    "line\n===", "line\n---", "*mine*", "_mine_", "**bold**", "a*b*c", "__init__",
])
def test_case14_markdown_shows_markup_in_a_description_as_written(text):
    """A design's name or description is text: what CommonMark would read as a heading, a
    list, a rule, a fence or emphasis is escaped (review: '# big' became a heading, '*x*'
    italics). Read back through a CommonMark renderer (markdown-it-py, rich's): the
    paragraph is the text as written and no element comes of it."""
    from markdown_it import MarkdownIt

    html = MarkdownIt("commonmark").render(render_markdown(_doc(f"{text}\nend")))
    section = html.split("<h2>S</h2>")[1].split("<p><a id=")[0]
    assert section.strip() == f"<p>{text}\nend</p>", section
    for tag in ("<h1", "<h3", "<ul", "<ol", "<hr", "<em", "<strong", "<pre", "<code"):
        assert tag not in section, (text, section)


def test_case14_markdown_keeps_plain_text_plain():
    """What no renderer reads as markup stays as written in report.md: an intraword '_'
    ('T_max', 'joint_units', a URDF's 'arm_2__j_link1'), a '*' between spaces, a number
    that opens no list."""
    text = "T_max and joint_units; arm_2__j_link1; Stall Torque * 0.20; 0.06 m; 3.5"
    assert text in render_markdown(_doc(text))


def test_case14_markdown_keeps_identifiers_and_paths_as_they_are():
    """An anchor, a link's target and a file name in a code span get no Markdown escape
    (review: a joint 'joint1_' gave the anchor 'fig-torque_map_joint1\\_' that its link
    missed, and a compare folder '_draft' showed as '\\_draft' in code): read back through
    CommonMark, each anchor is the id its link names and the code span the path."""
    from markdown_it import MarkdownIt

    from amdesign.report.document import Figure

    fig = Figure("fig-torque_map_joint1_", "_draft/figures/torque_map_joint1_.png", "*cap*")
    doc = ReportDocument(
        title="t", design="d", data={}, files=["_draft/data/sim_case_a_force.csv"],
        sections=[Section(id="_s_", title="S", paragraphs=["p"], figures=[fig])],
        findings=[Finding("OK", "test", "s", None, None, "", fig.id, "fine")])
    html = MarkdownIt("commonmark").render(render_markdown(doc))
    assert '<a id="_s_"></a>' in html and '<a id="fig-torque_map_joint1_"></a>' in html
    assert 'href="#fig-torque_map_joint1_"' in html
    assert 'src="_draft/figures/torque_map_joint1_.png"' in html
    assert "<code>_draft/data/sim_case_a_force.csv</code>" in html
    assert "<em>*cap*</em>" in html  # the caption as written, in the template's italics
    assert "\\" not in html  # every escape read as one


def test_case14_json_error_document_and_one_line(tmp_path):
    res = run("fk", "--config", "0,0", "--json")
    line = one_line_error(res, "--config")
    assert json.loads(res.stdout) == {"error": line.removeprefix("error: ")}
