"""The `amdesign` command line: a thin typer layer over the library.

Each command lives in its own module and registers itself on the typer application
(:data:`amdesign.cli.app.app`); the root group (:mod:`amdesign.cli.lazy`) imports a
command's module when that command is used, so ``amdesign --help`` and ``amdesign fk``
import only what they need. The console entry point, :func:`main`
(:mod:`amdesign.cli.entry`; the ``amdesign`` script is :func:`console`, which adds a
quick exit), imports typer only when the kinematics fast path (:mod:`amdesign.cli.fast`)
does not take the command line.
"""

from amdesign.cli.entry import console, main

__all__ = ["console", "main"]
