"""`amdesign report --pdf`: index.html printed by headless Chromium into the report folder;
without Chromium a one-line error before any work, and a failed print leaves nothing."""

from __future__ import annotations

import os
import re
import stat
import tempfile

import helpers
import pytest
from typer.testing import CliRunner

from amdesign.cli.app import app
from amdesign.cli.report_cmd import _pdf_step
from amdesign.errors import AmdesignError
from amdesign.report.chromium import find_chromium
from amdesign.report.document import ReportDocument
from amdesign.report.writer import write_report_folder


def _report(*args: str):
    return CliRunner().invoke(app, ["report", "--samples", "2000", "--grid", "5", *args])


def test_pdf_without_chromium_is_a_one_line_error(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    out = tmp_path / "rep"
    res = _report("-o", str(out), "--pdf")
    assert res.exit_code == 1
    assert "--pdf needs Chromium" in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) <= 2  # one message (wrapped at most once)
    assert not out.exists()


def test_a_failed_print_leaves_no_report(tmp_path, monkeypatch):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "chromium"
    fake.write_text("#!/bin/sh\nexit 3\n")  # a browser that dies at once
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    temp = tmp_path / "temp"  # where the browser's profile is made (and must be removed)
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    out = tmp_path / "rep"

    def fill(folder):
        return ReportDocument(title="amdesign report: t", design="t", sections=[],
                              findings=[], data={}, files=[])

    with pytest.raises(AmdesignError, match="could not print"):
        write_report_folder(out, fill, _pdf_step())
    assert not out.exists()
    assert sorted(tmp_path.iterdir()) == [bin_dir, temp]  # no temporary folder left either
    assert list(temp.iterdir()) == []  # nor the profile of the browser that died


def test_report_pdf_is_printed_into_the_folder(tmp_path, default_robot):
    """The --pdf step inside write_report_folder: report.pdf lands in the finished folder,
    printed after the page's 3-D view has drawn (a one-section report keeps it quick)."""
    if find_chromium() is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed; .ci/run installs Debian's chromium")
        pytest.skip("chromium is not installed")
    from amdesign.report.scene import SceneInputs
    from amdesign.report.viewer import viewer_section
    from amdesign.workspace.analysis import analyse_workspace

    ws = analyse_workspace(default_robot, default_robot.design.task, samples=2000, seed=0)
    inputs = SceneInputs(helpers.assessment(default_robot).contact_config, ws.mesh,
                         ws.P[ws.app_mask], ws.com,
                         ws.app_section)

    def fill(folder):
        section, files, _ = viewer_section(default_robot, inputs, folder)
        return ReportDocument(title="amdesign report: pdf", design=default_robot.name,
                              sections=[section], findings=[], data={}, files=files)

    out = tmp_path / "rep"
    write_report_folder(out, fill, _pdf_step())
    data = (out / "report.pdf").read_bytes()
    assert data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")
    assert len(re.findall(rb"/Type\s*/Page[^s]", data)) >= 1
    assert re.search(rb"/Subtype\s*/Image", data)  # the 3-D view's canvas, the only picture
    assert (out / "index.html").is_file() and (out / "viewer" / "scene.js").is_file()
