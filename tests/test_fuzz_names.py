"""Issue 28, items 1 and 6: a name from an input is never a path, and user text is never
rich markup.

Item 1: a URDF's ``<robot name>`` became the report folder ``reports/<name>`` unchecked
(``../../escaped`` wrote outside ``reports/``). Item 6: ``report -o 'x[/]'`` wrote the
report and then failed with rich's MarkupError, ``-o 'rep[v2]'`` printed
``…/rep/index.html``, and a robot name ``x[/]y`` crashed ``size``.
"""

from __future__ import annotations

import helpers
import pytest
from chains import chain_urdf
from helpers import BARE_URDF_NAME

from amdesign.cli.report_cmd import folder_name
from amdesign.io import safe_file_name

YAW_PITCH_PITCH = [("revolute", "0 0 1"), ("revolute", "0 1 0"), ("revolute", "0 1 0")]


def _urdf(tmp_path, name: str, tip: str = "tip"):
    path = tmp_path / "robot.urdf"
    path.write_text(chain_urdf(YAW_PITCH_PITCH, name=name, tip_name=tip))
    return path


# --- item 1: names become safe folder names ------------------------------------------------


@pytest.mark.parametrize("name", ["../../escaped", "/tmp/abs", "a/../../b", "..", ".", "",
                                  ".hidden", "-rf", "x\x00y", "C:\\win", "名前", "a" * 300])
def test_item1_any_name_becomes_one_safe_folder_name(name):
    for safe in (safe_file_name(name), folder_name(name, ["--force 6"])):
        assert safe and "/" not in safe and "\\" not in safe and "\x00" not in safe
        assert not safe.startswith((".", "-")) and safe.isascii()
        assert len(safe) <= 128


def test_item1_names_that_are_safe_stay_as_they_are():
    assert folder_name("m100-rrr", ["--lengths 0.06,0.3,0.2", "--force -6"]) == \
        "m100-rrr__lengths-0.06,0.3,0.2__force--6"
    assert safe_file_name("borinot_2.v1") == "borinot_2.v1"


def test_item1_long_names_stay_distinct():
    a, b = safe_file_name("x" * 300 + "a"), safe_file_name("x" * 300 + "b")
    assert a != b and len(a) == len(b) == 64


def test_item1_the_cache_file_name_is_safe(tmp_path, monkeypatch):
    import tempfile

    from amdesign.urdf_cache import cached_urdf

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    path = cached_urdf("../../../x[/]", "<robot name='x'/>")
    assert path.parent == tmp_path / path.parent.name and path.read_text() == "<robot name='x'/>"


def test_item1_6_report_of_a_urdf_named_like_a_path_and_markup(bare_urdf_report):
    """``<robot name="../../[/]escaped">``: the report lands in reports/, the name is
    printed as written. The report is the shared bare-URDF report (shared_fixtures.py:
    borinot's URDF so named, ``-q report --urdf ... --ee-frame ...`` from ``root/a/b``
    with no ``--out``), which test_robot_source reads for what a bare URDF's page says."""
    r = bare_urdf_report
    assert r.code == 0, r.stderr
    assert f"report for {BARE_URDF_NAME} in" in r.stdout, r.stdout
    assert sorted(p.name for p in r.root.iterdir()) == ["a", "robot.urdf"]
    assert [p.name for p in (r.root / "a").iterdir()] == ["b"]
    safe = folder_name(BARE_URDF_NAME, [])
    assert safe == "_.._escaped"  # one folder name; ".." inside a name is no path
    assert [p.name for p in (r.work / "reports").iterdir()] == [safe]
    assert (r.work / "reports" / safe / "index.html").is_file()


# --- item 6: user text printed through rich is escaped ----------------------------------


# ``report -o 'x[/]/rep[v2]'`` (a closing tag, and a tag rich took as a style): the report
# is written and its path printed as given; checked by test_fuzz_outputs'
# test_item4_11_cli_rerun_after_a_sigkill, whose run again is that command (one report for
# both checks).


@pytest.mark.parametrize("args", [
    ["dh"], ["fk", "--config", "0,0.5,0.5"], ["size", "--samples", "2000"],
    ["statics", "--points", "20"], ["simulate", "--duration", "0.2"],
    ["workspace", "--samples", "1000"],
])
def test_item6_robot_and_frame_names_with_markup(tmp_path, args):
    urdf = _urdf(tmp_path, "x[/]y[bold]", tip="t[/]ip")
    code, out, err = helpers.invoke_main(["-q", *args, "--urdf", str(urdf),
                                          "--ee-frame", "t[/]ip"])
    assert code == 0, err
    assert "x[/]y[bold]" in out.replace("\n", "") or "t[/]ip" in out.replace("\n", "")


def test_item6_output_paths_with_markup(tmp_path):
    for args, target in ((["workspace", "--samples", "1000"], tmp_path / "w[/]"),
                         (["urdf"], tmp_path / "u[red].urdf")):
        code, out, err = helpers.invoke_main(["-q", *args, "-o", str(target)])
        assert code == 0, err
        assert str(target) in out.replace("\n", "")
