"""Write a report folder all at once: build it beside the target, then swap it in.

Nothing half-written is left: the folder is assembled under a temporary name in
the same parent and renamed into place only when every file is there. The marker file
(:data:`MARKER`) lists every file the report wrote; a new report replaces those and keeps
everything else a user put in the folder since (notes, annotated figures), moved into the
new folder at the same place. A staging folder left by a killed run is removed by the
next run (:func:`amdesign.io.make_staging_folder`).
"""

from __future__ import annotations

import errno
import json
import os
import re
import shutil
import tempfile
from collections.abc import Callable
from importlib import metadata
from pathlib import Path

import jinja2

from amdesign.errors import AmdesignError
from amdesign.io import (
    STAGING_LOCK,
    check_no_loop,
    check_not_input,
    current_umask,
    held_signals,
    make_staging_folder,
    release_staging,
)
from amdesign.report.document import ReportDocument, downloads

_TAG_START = re.compile(r"<(?=[A-Za-z/!?])")
"""A '<' that opens raw HTML in Markdown (a tag, a closing tag, a comment, a declaration,
a processing instruction): CommonMark reads nothing else as HTML."""

_ENTITY_START = re.compile(r"&(?=#?[A-Za-z0-9]+;)")
"""An '&' that a Markdown renderer would read as the start of an entity (``&lt;``)."""

_QUOTE_START = re.compile(r"(?m)^( {0,3})>")
"""A '>' that opens a block quote (at a line's start, up to three spaces in)."""


_BLOCK_START = re.compile(
    r"(?m)^( {0,3})(#{1,6}(?=[ \t]|$)|[-+*=_~`](?=[ \t]|$|[-+*=_~`])|\d{1,9}(?=[.)](?:[ \t]|$)))")
"""What opens a block at a line's start (up to three spaces in): a heading's '#', a list's
'-', '+' or '*', a rule or a setext underline ('---', '==='), a fence ('```', '~~~'), and
an ordered list's number (the '.' or ')' after it is what :func:`_block_escape` escapes)."""

_EMPHASIS = re.compile(r"\*+|_+")
"""A run of '*' or '_', which can open or close emphasis unless the characters on both of
its sides say otherwise (:func:`_emphasis_escape`)."""


def _block_escape(m: re.Match) -> str:
    """A block marker (:data:`_BLOCK_START`) escaped: a backslash before it, or after an
    ordered list's number."""
    marker = m.group(2)
    if marker[0].isdigit():  # '1.' / '1)': the delimiter after the number
        return m.group(1) + marker + "\\"
    return m.group(1) + "\\" + marker


def _emphasis_escape(m: re.Match) -> str:
    """Each character of the run escaped, unless no CommonMark renderer reads it as
    emphasis: spaces (or the text's ends) on both sides ('a * b'), or, for '_', a letter
    or digit on both sides ('T_max', 'arm_2__j_link1')."""
    run, s = m.group(0), m.string
    before = s[m.start() - 1] if m.start() else " "
    after = s[m.end()] if m.end() < len(s) else " "
    if before.isspace() and after.isspace():
        return run
    if run[0] == "_" and before.isalnum() and after.isalnum():
        return run
    return "".join("\\" + c for c in run)


class Verbatim(str):
    """A value report.md shows as an identifier or a path (an anchor, a link target, a
    file name in a code span): :func:`markdown_text` escapes only its raw HTML, since a
    backslash would show in a code span and become part of an anchor (``fig-x_`` and a
    design folder ``_draft`` keep their '_'). The template's ``verbatim`` filter."""


def markdown_text(value: object) -> object:
    """Text for Markdown with these escaped and nothing else: raw HTML and entities
    (``<script>`` in a design description is shown, never run), a block opened at a line's
    start (a design named '# big' or a description line '- x' is text, not a heading or a
    list), a block quote's '>' and emphasis ('*mine*' keeps its asterisks). Not escaped:
    links ('[a](b)'), GitHub's strikethrough and table pipes, an indented line, and a
    backtick (the sections' own text marks code with it). 'T1 > T_max', '< the task's
    8.5 N' and 'Stall Torque * 0.20' stay as written, readable as plain text (before:
    '&gt;', '&lt;'). A :class:`Verbatim` value gets the raw-HTML escapes only."""
    if isinstance(value, str):
        plain = _TAG_START.sub("&lt;", _ENTITY_START.sub("&amp;", value))
        if isinstance(value, Verbatim):
            return plain
        plain = _EMPHASIS.sub(_emphasis_escape, plain)
        plain = _BLOCK_START.sub(_block_escape, plain)
        return _QUOTE_START.sub(r"\1\\>", plain)
    return value


def _environment(markdown: bool = False) -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("amdesign.report", "templates"),
        autoescape=jinja2.select_autoescape(["html", "html.j2"]),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        finalize=markdown_text if markdown else None,
    )
    env.filters["verbatim"] = Verbatim
    return env


def _version() -> str:
    try:
        return metadata.version("amdesign")
    except metadata.PackageNotFoundError:
        return "dev"


def render_html(doc: ReportDocument) -> str:
    """The report as one HTML page (figures referenced by relative paths)."""
    return _environment().get_template("report.html.j2").render(
        doc=doc, version=_version(), downloads=downloads(doc.files))


def render_markdown(doc: ReportDocument) -> str:
    """The report as Markdown, same content as the HTML."""
    template = _environment(markdown=True).get_template("report.md.j2")
    return template.render(doc=doc, version=_version(), downloads=downloads(doc.files))


MARKER = ".amdesign-report"
"""File that marks a folder as an amdesign report, which a new report may replace; it lists
the files the report wrote (one relative path a line after its first line)."""
MARKER_HEAD = "written by amdesign report"
NAME_MAX = 255
"""Longest file or folder name most file systems take, bytes (checked before the work)."""


def check_report_folder(out_dir: Path) -> None:
    """Raise unless ``out_dir`` is absent, empty, or an earlier amdesign report that
    holds none of the files the command reads.

    A report replaces the files an earlier report wrote there and keeps what the user
    added (:func:`_carry_over`); a folder of other files is never written into. A folder
    name over :data:`NAME_MAX` bytes is refused here, before any work.
    """
    out_dir = Path(out_dir)
    check_no_loop(out_dir, "report output")
    real = Path(os.path.realpath(out_dir))
    for part in (out_dir.name, real.name):
        if len(os.fsencode(part)) > NAME_MAX:
            raise AmdesignError(f"report output '{out_dir}': the folder name is "
                                f"{len(os.fsencode(part))} bytes; at most {NAME_MAX}")
    if not real.exists():
        return
    if not real.is_dir():
        raise AmdesignError(f"report output '{out_dir}' exists and is not a folder")
    cwd = Path.cwd().resolve()
    if real == cwd or cwd.is_relative_to(real):
        raise AmdesignError(f"report output '{out_dir}' holds the current folder; choose another")
    if any(real.iterdir()) and not (real / MARKER).is_file():
        raise AmdesignError(
            f"report output '{out_dir}' is a folder that holds other files and is not an "
            "amdesign report; choose an empty or new folder"
        )
    check_not_input(real, "report output")


def _files(folder: Path, skip: tuple[str, ...] = ()) -> list[str]:
    """Every file (and symlink) under ``folder``, as relative POSIX paths, sorted."""
    out = []
    for dirpath, dirnames, filenames in os.walk(folder):
        rel = Path(dirpath).relative_to(folder)
        for name in filenames + [d for d in dirnames if os.path.islink(Path(dirpath, d))]:
            path = (rel / name).as_posix()
            if path not in skip:
                out.append(path)
    return sorted(out)


def _write_pages(tmp: Path, doc: ReportDocument,
                 finish: Callable[[Path], None] | None) -> None:
    (tmp / "index.html").write_text(render_html(doc), encoding="utf-8")
    (tmp / "report.md").write_text(render_markdown(doc), encoding="utf-8")
    (tmp / "report.json").write_text(
        json.dumps(doc.to_dict(), indent=2, allow_nan=False) + "\n", encoding="utf-8"
    )
    if finish is not None:
        finish(tmp)
    files = _files(tmp, skip=(MARKER, STAGING_LOCK))
    (tmp / MARKER).write_text("".join(f"{line}\n" for line in [MARKER_HEAD, *files]),
                              encoding="utf-8")


def _user_entries(old: Path, new: Path) -> list[str]:
    """What a user added to the earlier report ``old`` (relative paths, topmost entries):
    everything its marker does not list. An old marker that lists nothing (written before
    the list) counts as listing the files the new report ``new`` writes."""
    lines = (old / MARKER).read_text(encoding="utf-8", errors="replace").splitlines()
    written = set(lines[1:]) if len(lines) > 1 else set(_files(new, skip=(MARKER,)))
    written.add(MARKER)
    holders = {p.as_posix() for w in written for p in Path(w).parents if str(p) != "."}
    found: list[str] = []

    def walk(rel: Path) -> None:
        for entry in sorted(os.scandir(old / rel), key=lambda e: e.name):
            path = (rel / entry.name).as_posix()
            folder = entry.is_dir(follow_symlinks=False)
            if path in written and not folder:
                continue
            new_folder = (new / path).is_dir() and not (new / path).is_symlink()
            if folder and (path in holders or new_folder):  # a folder both reports have
                walk(rel / entry.name)
            else:
                found.append(path)

    walk(Path())
    return found


def _carry_over(old: Path, new: Path, out_dir: Path) -> list[str]:
    """Move the user's entries of ``old`` into ``new`` (same relative paths); returns them.
    Raises, with nothing moved, when the new report writes a file where one of them is."""
    entries = _user_entries(old, new)
    for rel in entries:
        if os.path.lexists(new / rel) or any(
                os.path.lexists(new / p) and not (new / p).is_dir()
                for p in Path(rel).parents if str(p) != "."):
            raise AmdesignError(
                f"report output '{out_dir}' holds '{rel}', which the earlier report did not "
                "write and this report writes; move it out of the folder and run again")
    moved: list[str] = []
    try:
        for rel in entries:
            (new / rel).parent.mkdir(parents=True, exist_ok=True)
            os.rename(old / rel, new / rel)
            moved.append(rel)
    except OSError:
        for rel in reversed(moved):
            os.rename(new / rel, old / rel)
        raise
    return moved


def _swap_in(tmp: Path, out_dir: Path, real: Path) -> None:
    """Put ``tmp`` at ``real``, replacing an earlier report there (checked again now) and
    keeping what the user added to it."""
    with held_signals():
        check_report_folder(out_dir)
        try:
            os.rename(tmp, real)  # absent or empty: one rename, nothing replaced
            return
        except OSError as err:
            if err.errno not in (errno.ENOTEMPTY, errno.EEXIST):
                raise
        old = Path(tempfile.mkdtemp(prefix=f".{real.name[:40]}.old.", dir=real.parent))
        old.rmdir()
        os.rename(real, old)
        if not (old / MARKER).is_file():  # replaced by something else since the check
            os.rename(old, real)
            raise AmdesignError(f"report output '{out_dir}' changed while the report was "
                                "written and is no longer an amdesign report; nothing replaced")
        moved: list[str] = []
        try:
            moved = _carry_over(old, tmp, out_dir)
            os.rename(tmp, real)
        except (OSError, AmdesignError):
            for rel in reversed(moved):
                os.rename(tmp / rel, old / rel)
            os.rename(old, real)
            raise
    shutil.rmtree(old, ignore_errors=True)


def write_report_folder(out_dir: Path, fill: Callable[[Path], ReportDocument],
                        finish: Callable[[Path], None] | None = None) -> ReportDocument:
    """Create ``out_dir`` atomically: ``fill(tmp)`` writes figures and data files into a
    temporary folder and returns the document; the pages are rendered there, then
    ``finish(tmp)`` may add files made from them (the PDF), then the folder replaces
    ``out_dir`` (only if that is empty or an earlier report, see
    :func:`check_report_folder`, which is checked before the work and again at the swap).
    A symbolic link at ``out_dir`` stays; the folder it points to is what is replaced."""
    out_dir = Path(out_dir)
    check_report_folder(out_dir)
    real = Path(os.path.realpath(out_dir))
    tmp, lock = None, -1
    try:
        # the folder is made with the signals held, inside this try: a signal held there is
        # raised as the mask is restored, on leaving the with, and must find the cleanup
        with held_signals():
            tmp, lock = make_staging_folder(real.parent, real.name)
        tmp.chmod(0o777 & ~current_umask())  # mkdtemp makes 0700; give the usual folder mode
        doc = fill(tmp)
        _write_pages(tmp, doc, finish)
        with held_signals():
            release_staging(tmp, lock)  # from here a user's files may be moved in
            lock = -1
            _swap_in(tmp, out_dir, real)
    except OSError as err:
        _drop_staging(tmp, lock)
        raise AmdesignError(f"cannot write the report into '{out_dir}': {err.strerror}") from None
    except BaseException:
        _drop_staging(tmp, lock)
        raise
    return doc


def _drop_staging(tmp: Path | None, lock: int) -> None:
    """Remove a staging folder (None: none was made yet) with its lock."""
    if tmp is not None:
        release_staging(tmp, lock)
        shutil.rmtree(tmp, ignore_errors=True)
