"""The lazily loaded command table: every command listed, each summary its docstring's."""

from __future__ import annotations

import inspect
import subprocess
import sys

from amdesign.cli.app import app
from amdesign.cli.lazy import COMMANDS, load_command


def test_summaries_are_the_docstrings() -> None:
    for name, (module, summary) in COMMANDS.items():
        command = load_command(name)
        assert command.callback.__module__ == module
        infos = [i for i in app.lazy_commands if i.name == name]
        assert inspect.getdoc(infos[0].callback).split("\n\n")[0] == summary, name


def test_every_registered_command_is_listed() -> None:
    from amdesign.cli.lazy import load_all

    load_all()
    assert {i.name for i in app.lazy_commands} == set(COMMANDS)


def test_help_imports_no_analysis() -> None:
    code = ("import sys; sys.argv = ['amdesign', '--help']\n"
            "from amdesign.cli import main\n"
            "try:\n    main()\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in ('numpy', 'pinocchio', 'pydantic', 'amdesign.design', 'scipy')"
            " if m in sys.modules]\nprint('HEAVY', heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert "HEAVY []" in out, out
    assert "workspace" in out and "optimize" in out


def test_a_call_builds_only_the_command_it_runs(monkeypatch) -> None:
    """With every command imported (a process that has run several), a call builds the
    click command of the one it runs, not of all twelve (amdesign.cli.lazy's docstring)."""
    import typer.main
    from helpers import runner

    from amdesign.cli.lazy import load_all

    load_all()
    built = []
    build = typer.main.get_command_from_info

    def counted(*args, **kwargs):
        built.append((args[0] if args else kwargs["command_info"]).name)
        return build(*args, **kwargs)

    monkeypatch.setattr(typer.main, "get_command_from_info", counted)
    res = runner.invoke(app, ["dh", "--json"])
    assert res.exit_code == 0, res.output
    assert built == ["dh"]


def test_a_mistyped_command_is_answered_with_the_close_ones() -> None:
    """A name close to a command's gets click's "Did you mean" over every command (typer
    draws on the commands built, which with lazy loading is none); a name close to none
    gets the plain error; both one line, exit 2."""
    from helpers import invoke_main

    for typo, meant in (("repot", "'report'"), ("worksapce", "'workspace'"),
                        ("simulat", "'simulate'"), ("f", "'fk'"), ("xyz", None)):
        code, _, err = invoke_main([typo])
        lines = [ln for ln in err.splitlines() if ln.strip()]
        said = f" Did you mean {meant}?" if meant else ""
        assert code == 2 and len(lines) == 1, (typo, err)
        assert lines[0].startswith(f"error: No such command {typo!r}.{said} (see '"), lines


def test_completion_after_a_mistyped_command_completes_nothing_and_says_nothing() -> None:
    """Shell completion parses resiliently: after an unknown command it offers nothing,
    exit 0, no error on the terminal (the suggestion is for a run, not a tab)."""
    import os

    env = {**os.environ, "_AMDESIGN_COMPLETE": "complete_bash", "COMP_CWORD": "2"}
    done = {}
    for words in ("amdesign repot --sa", "amdesign report --sa"):
        proc = subprocess.run([sys.executable, "-c", "import sys; from amdesign.cli import "
                               "main; sys.argv = ['amdesign']; main()"],
                              env={**env, "COMP_WORDS": words}, capture_output=True,
                              text=True, timeout=60)
        assert proc.returncode == 0 and proc.stderr == "", (words, proc.stderr)
        done[words] = proc.stdout.split()
    assert done == {"amdesign repot --sa": [], "amdesign report --sa": ["--samples"]}
