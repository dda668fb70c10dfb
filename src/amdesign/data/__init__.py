"""Data shipped with the package: the default design and the servo catalogue (TOML)."""

from __future__ import annotations

from pathlib import Path


def read_text(name: str) -> str:
    """The text of the shipped data file ``name`` (UTF-8). Read next to this module: the
    package is installed as files (importlib.resources costs ~3 ms of imports at start-up
    for the same answer)."""
    return (Path(__file__).parent / name).read_text(encoding="utf-8")
