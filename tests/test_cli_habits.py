"""Command-line habits: help, flags, --version, completion, --quiet, the stage log,
80-column tables, the --degrees hint and the counts a summary prints."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import pytest
from helpers import invoke as run
from helpers import invoke_main

from amdesign.cli import optimize_cmd
from amdesign.cli.progress import StageLog

ENTRY = ("import sys; from amdesign.cli import main; "
         "sys.argv = ['amdesign', *sys.argv[1:]]; main()")


def entry(*args):
    """The installed entry point (cli.main) in a subprocess: stdout and stderr are pipes."""
    return subprocess.run([sys.executable, "-c", ENTRY, *map(str, args)], capture_output=True,
                          text=True, timeout=300)


def entry_here(*args) -> tuple[int, str]:
    """The entry point (cli.main) in this process, as :func:`entry` runs it but with no
    interpreter start-up (~0.7-1 s a run): (exit code, stderr). For the tests of an error's
    code and line; that the process exits with the code :func:`main` gives, and prints
    nothing more at exit, is test_cli_fast's console-script test (codes 0, 1 and 2) and
    test_a_failed_stage_logs_only_the_error here (a refused value on typer's path, 1)."""
    code, _, err = invoke_main([str(a) for a in args])
    return code, err


def test_bare_amdesign_prints_help_once_and_exits_2():
    """In a process: click names the program in its usage line after the process's
    ``__main__`` (in pytest's process it would be pytest's)."""
    res = entry()
    assert res.returncode == 2
    text = res.stdout + res.stderr
    assert text.count("Usage: amdesign") == 1, text
    assert "Commands:" in text and "workspace" in text


def test_flags_show_no_bool_metavar_and_take_no_value():
    for cmd in ("size", "workspace", "report", "simulate", "dh", "optimize"):
        res = run(cmd, "--help")
        assert res.exit_code == 0, res.output
        assert "<bool>" not in res.stdout and "--json" in res.stdout
    top = run("--help")
    assert "<bool>" not in top.stdout
    code, out, err = invoke_main(["dh", "--json", "true"])  # through the entry point
    assert code == 2 and "true" in err
    assert "true" in json.loads(out)["error"]  # --json: the error as a document


def test_version():
    res = run("--version")
    assert res.exit_code == 0
    assert re.fullmatch(r"amdesign \S+\n", res.stdout), res.stdout


def test_shell_completion_script():
    """typer finds the shell from the process tree (``--show-completion`` takes no value),
    so the entry point runs as a child of bash, as a user's would (``; exit $?`` keeps bash
    from replacing itself with the command)."""
    res = subprocess.run(["bash", "-c", '"$0" -c "$1" --show-completion; exit $?', sys.executable,
                          ENTRY], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "complete" in res.stdout and "amdesign" in res.stdout.lower()


def test_stage_log_off_a_terminal_one_line_per_stage():
    res = run("workspace", "--samples", "2000")
    assert res.exit_code == 0, res.output
    lines = res.stderr.strip().splitlines()
    stages = [ln for ln in lines if re.match(r"amdesign: workspace \[\d/6\] ", ln)]
    assert len(stages) == 6, res.stderr
    assert lines[-1].startswith("amdesign: workspace done in ")
    assert "amdesign:" not in res.stdout  # the log is on stderr only


def test_quiet_and_json_print_nothing_on_stderr():
    res = run("--quiet", "workspace", "--samples", "2000")
    assert res.exit_code == 0 and res.stderr == "" and "reach max" in res.stdout
    res = run("workspace", "--samples", "2000", "--json")
    assert res.exit_code == 0 and res.stderr == ""
    json.loads(res.stdout)
    res = run("-q", "workspace", "--samples", "2000", "--json")
    assert res.exit_code == 0 and res.stderr == ""


def test_quiet_is_reset_per_invocation():
    run("-q", "dh")
    res = run("workspace", "--samples", "1000")
    assert "amdesign: workspace" in res.stderr


def test_stage_log_counts_every_tenth(capsys):
    log = StageLog("designs", 20, counts=True)
    for k in range(1, 21):
        log.done(k, 20)
    log.finish()
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "amdesign: designs 2/20" and err[-2] == "amdesign: designs 18/20"
    assert len(err) == 10 and err[-1].startswith("amdesign: designs done in ")


def test_a_failed_stage_logs_only_the_error():
    """In a process (stderr a pipe): a refused value on typer's path exits 1 with one line
    and nothing more at the interpreter's exit (the other codes: test_cli_fast)."""
    res = entry("workspace", "--samples", "100", "--seed", "-1")
    assert res.returncode == 1
    assert res.stderr.strip().splitlines() == [res.stderr.strip()]


# --- 80 columns -----------------------------------------------------------------------


TABLE_COMMANDS = [
    ["workspace", "--samples", "2000"],
    ["size", "--samples", "1500", "--select"],
    ["size", "--config", "0,35,-15", "--degrees", "--samples", "1000"],
    ["statics"],
    ["simulate", "--duration", "0.5"],
    ["simulate", "--sweep", "theta0,thetadot0", "--grid", "3", "--duration", "0.3"],
    ["dh"],
    ["fk", "--config", "0,0.5,-0.2"],
    ["ik", "--target", "0.4,0,0.2"],
]  # optimize: test_optimize_summary_counts_what_the_progress_counts


@pytest.mark.parametrize("args", TABLE_COMMANDS, ids=lambda a: " ".join(a[:2]))
def test_tables_fit_80_columns_uncut(args):
    """CliRunner's output is not a terminal: rich renders at 80 columns."""
    res = run(*args)
    assert res.exit_code == 0, res.output
    assert "…" not in res.stdout, res.stdout
    assert max(len(ln) for ln in res.stdout.splitlines()) <= 80


@pytest.mark.parametrize("cmd", [["dh"], ["fk", "--config", "0.2,-0.3"],
                                 ["size", "--samples", "1000"]])
def test_long_joint_names_fit_80_columns(cmd, borinot_path):
    res = run(*cmd, "--urdf", borinot_path, "--ee-frame", "flying_arm_2__ee")
    assert res.exit_code == 0, res.output
    assert "…" not in res.stdout
    assert max(len(ln) for ln in res.stdout.splitlines()) <= 80


# --- small habits ---------------------------------------------------------------------


def test_optimize_summary_counts_what_the_progress_counts():
    res = run("optimize", "--grid", "2", "--samples", "800", "--workers", "1",
              "--verify-samples", "0")
    assert res.exit_code == 0, res.output
    total = int(re.findall(r"amdesign: designs (?:\d+)/(\d+)", res.stderr)[-1])
    evaluated = int(re.search(r"\((\d+) evaluated", " ".join(res.stdout.split())).group(1))
    assert total == evaluated >= 5  # the grid and the default design, then the checks
    assert "…" not in res.stdout and max(map(len, res.stdout.splitlines())) <= 80


def test_size_out_prints_wrote_lines(tmp_path):
    res = run("size", "--samples", "800", "-o", tmp_path / "maps")
    assert res.exit_code == 0, res.output
    wrote = [ln for ln in res.stdout.splitlines() if ln.startswith("wrote ")]
    assert len(wrote) == 3 and all((tmp_path / "maps").name in w for w in wrote)


def test_config_in_degrees_without_the_flag_names_it():
    code, err = entry_here("size", "--config", "0,35,-15", "--samples", "500")
    assert code == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--degrees" in lines[0] and "35 rad" in lines[0]
    ok = run("size", "--config", "0,0.6,-0.26", "--samples", "500")
    assert ok.exit_code == 0 and "--degrees" not in ok.stderr


def test_simulate_theta0_in_degrees():
    deg = json.loads(run("simulate", "--theta0", "5.729578", "--thetadot0", "0", "--degrees",
                         "--duration", "0.3", "--json").stdout)
    rad = json.loads(run("simulate", "--theta0", "0.1", "--thetadot0", "0", "--duration",
                         "0.3", "--json").stdout)
    assert deg["initial_state"]["theta0"] == pytest.approx(0.1, rel=1e-6)
    assert deg["max_thrust_demand_N"] == pytest.approx(rad["max_thrust_demand_N"], rel=1e-5)
    default = json.loads(run("simulate", "--degrees", "--duration", "0.3", "--json").stdout)
    assert default["initial_state"]["theta0"] == pytest.approx(0.1)  # defaults stay SI


def test_cog_worst_pose_says_what_it_does_not_depend_on():
    res = run("workspace", "--samples", "2000")
    assert res.exit_code == 0
    line = next(ln for ln in res.stdout.splitlines() if "at configuration" in ln)
    assert "(any, " in line and "e-0" not in line and "-0.0" not in line
    assert "does not depend on joint1" in res.stdout


def test_progress_picks_bar_log_or_nothing(monkeypatch):
    import io

    from amdesign.cli import progress as p

    class Tty(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(sys, "stderr", Tty())
    p.set_quiet(False)
    with p.progress(False, "work", 2) as bar:
        assert bar._bar is not None  # a rich bar on a terminal
    with p.progress(True, "work", 2) as bar:
        assert bar._bar is None and not isinstance(bar, StageLog)  # --json: nothing
    p.set_quiet(True)
    with p.progress(False, "work", 2) as bar:
        assert bar._bar is None and not isinstance(bar, StageLog)  # --quiet: nothing
    p.set_quiet(False)
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    with p.progress(False, "work", 2) as bar:
        assert isinstance(bar, StageLog)  # off a terminal: the stage log


# --- issue 27: trailing spaces, whole summaries, the time left, angles, exit codes -------


@pytest.mark.parametrize("args", [["dh"], ["size", "--samples", "1500"],
                                  ["workspace", "--samples", "2000"], ["--help"]],
                         ids=lambda a: a[0])
def test_piped_output_has_no_trailing_spaces(args):
    """Through the entry point in this process (:func:`helpers.invoke_main`): stdout and
    stderr are captured streams that are no terminal, as a pipe is (rich's is_terminal
    reads the stream it writes to), so the text checked is what a pipe receives (--help's
    usage line names the program after pytest's ``__main__`` here, ``amdesign`` in a
    process: the line's text, not its padding)."""
    code, out, err = invoke_main(list(args))
    assert code == 0, err
    for stream in (out, err):
        padded = [ln for ln in stream.splitlines() if ln != ln.rstrip()]
        assert not padded, padded[:3]


def test_root_help_summaries_are_whole():
    from amdesign.cli.lazy import COMMANDS

    res = run("--help")
    commands = res.stdout.split("Commands:")[1]
    assert "..." not in commands
    flat = " ".join(res.stdout.split())
    for _, summary in COMMANDS.values():
        assert " ".join(summary.split()) in flat


def test_time_left_counts_down_and_scales_with_the_run():
    from amdesign.cli.progress import time_left

    assert time_left(10.0, 0.0, 0.0, 0.0) == 10.0
    assert time_left(10.0, 0.0, 3.0, 3.0) == 7.0  # counted down within the first stage
    assert time_left(10.0, 2.0, 4.0, 0.0) == 16.0  # the first stage took twice its weight
    assert time_left(10.0, 2.0, 5.0, 1.0) == 15.0
    assert time_left(10.0, 2.0, 40.0, 38.0) == 0.0


def test_weighted_stages_advance_the_bar_by_their_weights(monkeypatch):
    import io

    from amdesign.cli import progress as p

    class Tty(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(sys, "stderr", Tty())
    p.set_quiet(False)
    with p.progress(False, "work", 3, weights={"a": 1.0, "b": 3.0, "c": 6.0}) as bar:
        task = bar._bar.tasks[0]
        assert task.total == 10.0
        bar.stage("a")
        bar.stage("b")
        assert task.completed == 1.0 and task.description == "b"
        bar.stage("c")
        assert task.completed == 4.0
        left = [c for c in bar._bar.columns if type(c).__name__ == "TimeLeft"][0]
        assert left.render(task).plain.endswith(" left")


def test_orientation_tolerance_is_radians_unless_degrees():
    rad = json.loads(run("workspace", "--samples", "1000", "--orientation-tolerance", "0.1",
                         "--json").stdout)
    deg = json.loads(run("workspace", "--samples", "1000", "--orientation-tolerance", "6",
                         "--degrees", "--json").stdout)
    assert rad["task"]["orientation_tolerance_rad"] == 0.1
    assert deg["task"]["orientation_tolerance_rad"] == pytest.approx(0.10471975511965977)
    code, err = entry_here("size", "--orientation-tolerance", "6")
    assert code == 1 and "add --degrees" in err
    for cmd in ("workspace", "size", "statics", "simulate", "report", "optimize"):
        text = " ".join(run(cmd, "--help").stdout.split())
        assert "--orientation-tolerance FLOAT Task: tool axis within this angle of the wall " \
               "normal [rad] ([deg] with --degrees" in text, cmd
        assert "--degrees" in text


@pytest.mark.parametrize("args, code", [
    (["size", "--force", "abc"], 2), (["size", "--bogus"], 2),
    (["size", "--config", "1,2"], 2), (["size", "--config", "a,b,c"], 2),
    (["size", "--wall-normal", "1,2"], 2), (["simulate", "--model", "foo"], 2),
    (["workspace", "--sampler", "x"], 2), (["dh", "--lengths", "0.1,0.2"], 2),
    (["dh", "--lengths", "a,b,c"], 2), (["dh", "--lengths", "0.1,-0.2,0.3"], 1),
    (["compare", "examples/borinot.toml"], 2),
    (["size", "--force", "-1"], 1), (["size", "--wall-normal", "0,0,0"], 1),
    (["workspace", "--samples", "0"], 1), (["report", "--grid", "3"], 1)])
def test_usage_errors_exit_2_and_refused_values_1(args, code):
    got, err = entry_here(*args)
    assert got == code, (got, err)
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("command", ["workspace", "size", "statics", "simulate", "optimize"])
def test_an_output_folder_that_is_a_file_is_refused_before_the_work(command, tmp_path,
                                                                    monkeypatch):
    """``-o`` naming a file: one line, exit 1, the file as it was, and no analysis run
    first (the work would only be refused at the end: seconds to minutes lost)."""
    import amdesign.assessment

    def no_work(*args, **kwargs):
        raise AssertionError("the analysis ran before the -o check")

    monkeypatch.setattr(amdesign.assessment, "Assessment", no_work)
    monkeypatch.setattr(optimize_cmd, "run_optimize", no_work)  # its pool's processes
    target = tmp_path / "notes.txt"
    target.write_text("mine")
    code, err = entry_here(command, "-o", target)
    assert code == 1 and err.strip() == f"error: output '{target}' exists and is not a folder"
    code, err = entry_here(command, "-o", target / "sub")  # a folder to make in the file
    assert code == 1 and err.strip() == (f"error: output '{target / 'sub'}': '{target}' is a "
                                         "file, not a folder")
    assert target.read_text() == "mine"


def test_a_wrapped_verdict_line_stays_under_its_item():
    """The blocking findings, their fixes and the assumptions wrap under themselves: no
    continuation line falls back to column 0 (the headline's own wrap aside)."""
    res = run("size", "--samples", "2000")
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("  joint1:"))
    end = next(i for i, line in enumerate(lines) if line.startswith("Assumptions"))
    block = lines[start:end]
    assert any(line.startswith("    FAIL ") for line in block)
    assert all(line.startswith("  ") for line in block), [x for x in block if x[:2] != "  "]
    stop = next(i for i in range(end + 1, len(lines)) if lines[i].startswith("Findings"))
    assumptions = lines[end + 1:stop]
    assert len(assumptions) >= 5 and all(line.startswith("  ") for line in assumptions)


def test_simulate_help_states_the_3d_sweep_and_its_grid():
    """The 3-D envelope sweeps three variables on its own default grid: the help says so
    (it said 'two of ...', default 50, for every model)."""
    from amdesign.fullsystem.wholebody.envelope import DEFAULT_GRID, ENVELOPE_VARIABLES

    res = run("simulate", "--help")
    text = " ".join(res.stdout.split())
    *head, last = (str(n) for n in DEFAULT_GRID)
    assert f"--model 3d: {', '.join(head)} and {last})" in text
    assert f"all three of {','.join(ENVELOPE_VARIABLES)}" in text


@pytest.mark.parametrize("args", [
    ["ik", "--target", "0.4,0,0", "--method", "magic"],
    ["simulate", "--model", "3d", "--start", "sideways"],
    ["simulate", "--sweep", "theta0,foo"],
    ["simulate", "--model", "3d", "--sweep", "a,b"],
    ["optimize", "--objective", "speed"],
    ["simulate", "--model", "3d", "--controller", "foo"],
    ["simulate", "--sweep", "theta0,thetadot0", "--ranges", "foo"],
])
def test_a_value_not_among_the_choices_is_a_usage_error(args):
    """README: 2 for a value that is not one of the choices, as --model 4d."""
    res = run(*args)
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), lines
    assert any(w in lines[0] for w in ("allowed", "choose", "sweeps", "expected")), lines


def test_the_estimate_leaves_the_start_up_out(monkeypatch):
    """The time left is extrapolated from the first progress report on: a start-up of 5 s
    before the first of 8 points (a worker pool) is not spread over the other 7 (it said
    'about 38 s' for a sweep that took 6 s)."""
    from amdesign.cli import progress as bar

    clock = [100.0]
    monkeypatch.setattr(bar.time, "perf_counter", lambda: clock[0])
    est = bar._Estimate()
    clock[0] += 5.0  # start-up, then the first point
    assert est.left(1 / 8) is None  # the first report: no rate yet
    clock[0] += 0.5
    assert est.left(2 / 8) is None  # under a second since it
    clock[0] += 0.5  # two more points in 1 s after the first: 0.5 s a point
    assert est.left(3 / 8) == pytest.approx(5 * 0.5)
    assert est.left(3 / 8 - 1e-12) is not None and est.left(1 / 8) is None


def test_a_printed_pose_on_a_joint_limit_is_read_back():
    """borinot's contact pose prints as (1.671, 0.074) rad, its first joint on the limit
    1.6708 rad (pi/2 + 0.1): given back to --config it is read as that limit, with a hint
    (within half the printed last digit, 0.0005); past that it is outside the limits, and
    the error names the joint and the limit (helper-31's new-user pass: it was refused,
    suggesting --degrees)."""
    from pathlib import Path

    design = str(Path(__file__).parents[1] / "examples" / "borinot.toml")
    code, out, err = invoke_main(["fk", "--design", design, "--config", "1.671,0.074",
                                  "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert doc["q"][0] == pytest.approx(math.pi / 2 + 0.1, abs=1e-12) and doc["within_limits"]
    assert "as its limit 1.6708 rad" in " ".join(err.split())
    code, _, err = invoke_main(["fk", "--design", design, "--config", "1.672,0.074"])
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 1 and len(lines) == 1, err
    assert "flying_arm_2__j_bl_link1 = 1.672 rad > its upper limit 1.6708" in lines[0]
