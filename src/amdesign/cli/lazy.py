"""Commands loaded on first use: ``amdesign --help`` imports no analysis.

Each command module imports its analysis (Pinocchio, numpy, scipy, shapely, cvxpy, …) at
its top, as usual. The root group knows the commands by name, module and one-line help
(:data:`COMMANDS`) and imports a command's module only when that command runs or shows
its own ``--help``; the root ``--help`` lists the commands from the table. A test holds
each summary equal to the first paragraph of the command's docstring.

The application is a :class:`LazyTyper`: the commands its modules register are kept
aside, so that typer builds the root group without them at every call and the group
builds only the command a call runs. typer builds a click command from every registered
command whenever the application is called (each option's type hints evaluated): with
all twelve imported, as in a process that has run several (a test worker, a notebook),
that was ~30 ms a call against ~3 ms for the one command run (measured 2026-12-21; the
suite's 900 calls spent ~30 s of CPU on it).
"""

from __future__ import annotations

import importlib
from difflib import get_close_matches
from typing import Any

import typer
from typer.core import TyperCommand, TyperGroup

COMMANDS: dict[str, tuple[str, str]] = {
    "compare": ("amdesign.cli.compare_cmd",
                "Report on each design and write one page comparing them: key numbers, every\n"
                "finding, each figure side by side (index.html, report.md, report.json)."),
    "dh": ("amdesign.cli.kinematics_cmd",
           "Standard DH table (theta = q + offset) with the base and tool transforms."),
    "fk": ("amdesign.cli.kinematics_cmd",
           "End-effector pose in the body frame and its Jacobian (LOCAL_WORLD_ALIGNED)."),
    "ik": ("amdesign.cli.kinematics_cmd",
           "Every joint configuration that puts the tool tip on --target (within the limits)."),
    "optimize": ("amdesign.cli.optimize_cmd",
                 "Find the lightest build that does the task (servos chosen per design) over "
                 "the arm's\nmount, link lengths and tool, beside this design (--design's, or "
                 "the default), with its\nchecks."),
    "report": ("amdesign.cli.report_cmd",
               "Write the design report: index.html, report.md, report.json, figures, URDF, "
               "mesh."),
    "simulate": ("amdesign.cli.simulate_cmd",
                 "Simulate the contact controller from a touch-down state (default: paper "
                 "case A)."),
    "size": ("amdesign.cli.size_cmd",
             "Servo torques from contact loads: per joint contact, gravity, total, margin; "
             "capacity."),
    "statics": ("amdesign.cli.statics_cmd",
                "Static equilibrium in contact: pitch, T1 and T2 against the contact force."),
    "urdf": ("amdesign.cli.urdf_cmd",
             "Generate the URDF of a design (root link 'body', tool frame 'ee')."),
    "view": ("amdesign.cli.view_cmd",
             "Live 3-D view: joint sliders, tool frame, CoM and contact equilibrium pitch."),
    "workspace": ("amdesign.cli.workspace_cmd",
                  "Reach, X-Z workspace and volume, application space, CoG shift and "
                  "manipulability."),
}
"""Command name -> (module that registers it on the app, first paragraph of its help)."""


_APP: list[Any] = []
"""The typer application whose commands :class:`LazyGroup` loads (given by
:mod:`amdesign.cli.app` with :func:`serve`, so this module need not import it)."""


def serve(app: Any) -> None:
    """Load the commands of ``app`` (the typer application this group is the root of)."""
    _APP[:] = [app]


def load_command(name: str) -> Any:
    """Import the module of command ``name`` and build its (typer's vendored) click command
    from the typer registration."""
    from typer.main import get_command_from_info

    if not _APP:
        raise LookupError("no application served: import amdesign.cli.app first")
    app = _APP[0]
    importlib.import_module(COMMANDS[name][0])
    for info in app.lazy_commands:
        if info.name == name:
            return get_command_from_info(info, pretty_exceptions_short=app.pretty_exceptions_short,
                                         rich_markup_mode=app.rich_markup_mode)
    raise LookupError(f"module {COMMANDS[name][0]} does not register command '{name}'")


class LazyTyper(typer.Typer):
    """A typer application whose commands are registered aside (:attr:`lazy_commands`),
    not in ``registered_commands``: typer's root group is built without them, and
    :class:`LazyGroup` builds the one a call runs (module docstring)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.lazy_commands: list[Any] = []
        """Every command registered so far (typer's ``CommandInfo``), in order."""

    def command(self, *args: Any, **kwargs: Any) -> Any:
        """typer's ``command`` decorator, the registration moved to :attr:`lazy_commands`."""
        register = super().command(*args, **kwargs)

        def decorator(f: Any) -> Any:
            out = register(f)
            self.lazy_commands.append(self.registered_commands.pop())
            return out

        return decorator


class LazyGroup(TyperGroup):
    """The root group: lists :data:`COMMANDS`, loads a command when it is resolved."""

    def list_commands(self, ctx: Any) -> list[str]:
        return list(COMMANDS) + [n for n in self.commands if n not in COMMANDS]

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        if cmd_name in self.commands:
            return self.commands[cmd_name]
        if cmd_name in COMMANDS:  # for the listing: name and summary only
            return TyperCommand(cmd_name, help=COMMANDS[cmd_name][1])
        return None

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        """The commands with their whole summaries, wrapped under themselves (click cuts
        each at one line with "...")."""
        rows = []
        for name in self.list_commands(ctx):
            cmd = self.get_command(ctx, name)
            if cmd is not None and not cmd.hidden:
                text = COMMANDS[name][1] if name in COMMANDS else (cmd.help or "")
                rows.append((name, " ".join(text.split())))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)

    def resolve_command(self, ctx: Any, args: list[str]):
        """Load the command ``args[0]`` names; for an unknown name, click's error with the
        close matches among every command (typer suggests from the commands built so far,
        which here is none; its ``suggest_commands=False``, from typer 0.20, turns this off
        too). Shell completion (resilient parsing) gets no error: it completes nothing."""
        if args and args[0] in COMMANDS and args[0] not in self.commands:
            self.commands[args[0]] = load_command(args[0])
        elif (args and not args[0].startswith("-") and args[0] not in self.commands
              and not ctx.resilient_parsing and getattr(self, "suggest_commands", True)):
            matches = get_close_matches(args[0], self.list_commands(ctx))
            if matches:
                ctx.fail(f"No such command {args[0]!r}. Did you mean "
                         f"{', '.join(repr(m) for m in matches)}?")
        return super().resolve_command(ctx, args)


def load_all() -> None:
    """Import every command module (for code that walks the whole registry, e.g. tests)."""
    for module in dict.fromkeys(m for m, _ in COMMANDS.values()):
        importlib.import_module(module)
