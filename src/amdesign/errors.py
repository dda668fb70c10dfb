"""Exceptions raised by amdesign.

Every error a user can cause is an :class:`AmdesignError` whose message names
what is wrong, the value given and what is allowed. The CLI prints the message
on one line and exits non-zero; no traceback reaches a user.
"""

from __future__ import annotations


class AmdesignError(Exception):
    """Root of every error that amdesign raises on bad input or bad state."""


class InvalidValue(AmdesignError):
    """An input quantity out of its allowed range, named by the quantity (``duration_s``),
    never by a command-line flag: the CLI shows its own flag for the quantity
    (:data:`amdesign.cli.app.FLAGS`)."""

    def __init__(self, quantity: str, value: object, allowed: str) -> None:
        super().__init__(f"{quantity} = {value}: {allowed}")
        self.quantity = quantity
        self.value = value
        self.allowed = allowed

    def named(self, name: str) -> str:
        """The message with ``name`` (e.g. a CLI flag) standing for the quantity."""
        return f"{name} = {self.value}: {self.allowed}"


class UsageError(AmdesignError):
    """The command line is malformed: a value not of its option's form (not x,y,z, the
    wrong number of joint values, not one of the choices). The CLI exits 2 for it, as for
    an unknown option; a well-formed value the analysis refuses is any other
    AmdesignError, exit 1."""


class DesignError(AmdesignError):
    """A design file or override is invalid (unknown field, bad value)."""


class OptimizeTableError(DesignError):
    """A malformed ``[optimize]`` table of a design file (unknown key, not a range, lower
    end not below the upper, a length range not > 0): a design-file error like any other
    (the CLI exits 1; 2 is for a malformed command line)."""


class UrdfError(AmdesignError):
    """A URDF cannot be read, parsed or built into a robot."""


class FrameNotFound(AmdesignError):
    """A frame name does not exist in the robot model."""

    def __init__(self, frame: str, available: list[str], near: bool = False) -> None:
        shown = ", ".join(available[:12]) + (" …" if len(available) > 12 else "")
        what = "nearest names" if near else "frames are"
        super().__init__(f"frame '{frame}' not found in the URDF; {what}: {shown} (a link or "
                         "joint name, or link:NAME / joint:NAME)")
        self.frame = frame
        self.available = available


class ConfigurationError(AmdesignError):
    """A joint configuration has the wrong size or non-finite values."""


class ConfigurationFormError(ConfigurationError, UsageError):
    """A ``--config`` that is not a list of the robot's joint count of numbers."""


class LengthsFormError(DesignError, UsageError):
    """A ``--lengths`` that is not three numbers (a length that is not positive is a
    DesignError alone: a value refused)."""


class CatalogueError(AmdesignError):
    """A servo name is not in the catalogue, or the catalogue is malformed."""
