"""Lazy package exports: a name is imported from its module on first use.

Packages list their entry points without importing their (heavy) modules, so that
``import amdesign`` and ``amdesign --help`` stay quick; :func:`lazy_dir` makes ``dir()``
list them all the same.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def lazy_getattr(package: str, names: dict[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` that imports ``names[name]`` (a module path) on first use."""

    def getattr_(name: str) -> Any:
        if name in names:
            return getattr(importlib.import_module(names[name]), name)
        raise AttributeError(f"module '{package}' has no attribute '{name}'")

    return getattr_


def lazy_dir(namespace: dict[str, Any], names: dict[str, str]) -> Callable[[], list[str]]:
    """A module ``__dir__``: the module's own names (``namespace``, its ``globals()``) and
    the lazy ones (``names``), sorted, so that ``dir()`` and tab completion find the
    exports before their first use."""

    def dir_() -> list[str]:
        return sorted(set(namespace) | set(names))

    return dir_
