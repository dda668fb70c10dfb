"""Writing files so that nothing half-written is ever left behind and no input is lost.

- :func:`atomic_write_bytes` / :func:`atomic_write_text`: one file, through a temporary
  file in the same folder, then a rename. Only a regular file (or nothing) is replaced:
  a folder, a device node or a FIFO at the target is an error, and a symbolic link is
  followed (the link stays, its target is replaced).
- :func:`write_file_set` / :func:`write_files`: a set of files for ``-o FOLDER``,
  written whole into a temporary sibling folder and then moved in. A new folder is
  one rename; into an existing folder the files are moved one rename each with
  signals held, and an earlier file of the same name is put back if a move fails.
  Either every file of the set is there, or the folder is as it was.
- :func:`note_input` / :func:`check_not_input`: the files a command reads (design,
  URDF) are noted, and nothing that replaces or deletes one of them is allowed.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import stat
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from amdesign import stop
from amdesign.errors import AmdesignError

_INPUTS: set[Path] = set()


def note_input(path: str | Path) -> None:
    """Remember that the running command reads ``path``: no output may replace it."""
    try:
        _INPUTS.add(Path(path).resolve())
    except OSError:
        pass


def forget_input(path: str | Path) -> None:
    """No longer protect ``path`` (a cache file that the command itself rewrites)."""
    try:
        _INPUTS.discard(Path(path).resolve())
    except OSError:
        pass


def clear_inputs() -> None:
    """Forget the noted inputs (the CLI calls it when a command starts)."""
    _INPUTS.clear()


def check_no_loop(path: str | Path, what: str = "output") -> None:
    """Raise a one-line error when ``path`` or a folder on its way is a symbolic link that
    loops (``LOOP -> LOOP``): such a path can be neither read nor written."""
    import errno

    try:
        os.stat(path)
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise AmdesignError(f"{what} '{path}': a symbolic link on it loops ("
                                f"{err.strerror}); remove it or choose another path") from None


def check_not_input(path: str | Path, what: str = "output") -> None:
    """Raise when ``path`` is, or is a folder that holds, a file the command reads."""
    check_no_loop(path, what)
    target = Path(path).resolve()
    for inp in _INPUTS:
        if inp == target or inp.is_relative_to(target):
            raise AmdesignError(
                f"{what} '{path}' would replace '{inp}', which this command reads; "
                "choose another output"
            )


NAME_LIMIT = 64
"""Most characters of a file or folder name made from a name (:func:`safe_file_name`)."""


def safe_file_name(text: str, limit: int = NAME_LIMIT, keep: str = "._-",
                   fallback: str = "robot") -> str:
    """A file or folder name made from ``text`` (a URDF's robot name, a design name): ASCII
    letters and digits and the characters of ``keep`` stay, every other run of characters
    becomes one ``_``; no leading ``.`` or ``-`` (never ``.``, ``..``, a hidden name or an
    option); ``fallback`` when nothing is left. A name longer than ``limit`` characters is
    cut and ends in ``-`` and 8 hex digits of the SHA-256 of ``text``, so that two long
    names stay two folders. Never a path: no ``/``, no NUL."""
    import hashlib
    import re

    allowed = "A-Za-z0-9" + re.escape(keep)
    name = re.sub(f"[^{allowed}]+", "_", str(text)).lstrip(".-") or fallback
    if len(name) > limit:
        digest = hashlib.sha256(str(text).encode("utf-8", "replace")).hexdigest()[:8]
        name = f"{name[:limit - 9]}-{digest}"
    return name


def current_umask() -> int:
    """The process umask (read without changing it for longer than the call)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _oserror(path: Path, err: OSError) -> AmdesignError:
    return AmdesignError(f"cannot write '{path}': {err.strerror or err}")


def writable_file_target(path: str | Path) -> Path:
    """The file that writing ``path`` replaces: ``path`` itself, or where its symlink
    points. Raises unless that is absent or a regular file, and when it is an input."""
    path = Path(path)
    real = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        st = os.stat(real)
    except FileNotFoundError:
        st = None
    except OSError as err:
        raise _oserror(path, err) from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise AmdesignError(f"cannot write '{path}': it is a folder; give a file name")
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise AmdesignError(
            f"cannot write '{path}': it exists and is not a regular file (device, FIFO or "
            "socket); amdesign replaces only regular files"
        )
    check_not_input(real)
    return real


def atomic_write_bytes(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder, then rename.

    Returns ``path`` as given. See the module docstring for what may be replaced.
    """
    path = Path(path)
    real = writable_file_target(path)
    tmp = None
    try:
        with held_signals():  # a signal right after mkstemp would leave the file behind
            real.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{real.name[:40]}.", dir=real.parent)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o666 & ~current_umask())  # mkstemp makes 0600; give the usual mode
        os.replace(tmp, real)
    except OSError as err:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise _oserror(path, err) from None
    except BaseException:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: Path, text: str) -> Path:
    """Write UTF-8 text atomically; see :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"))


@contextmanager
def held_signals() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP for the block (delivered right after it). A stop
    asked for earlier whose interrupt was lost (:mod:`amdesign.stop`) is raised before the
    block runs: nothing is committed after it."""
    held = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        stop.check()
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


STAGING_LOCK = ".amdesign-staging"
"""The lock file in a staging folder (a report or an output set being written): held
(``flock``) by the process that writes it, so a folder whose lock no one holds was left by
a killed run and may go. Removed before the folder's files are moved into place."""

MAKING_LOCK = ".lock"
"""The name the lock file is made under, held, then renamed to :data:`STAGING_LOCK` (so
that the lock file exists only while held)."""

MKDTEMP_SUFFIX = r"[a-z0-9_]{8}"
"""The random part of a name ``tempfile.mkdtemp`` makes (8 of a-z, 0-9 and _): a folder
without the lock file is taken for an abandoned staging folder only when so named."""

ABANDONED_AFTER_S = 600.0
"""A staging folder without its lock file that is empty, or holds only a
:data:`MAKING_LOCK` no one holds, and has not changed for this long (s) was left by a run
killed between making the folder and locking it (microseconds) and may go: it holds no
file of anyone's. Every other folder without the lock file is never touched (one whose
lock was released holds a finished report and the user's files moved into it)."""


def make_staging_folder(parent: Path, name: str) -> tuple[Path, int]:
    """A new staging folder ``.<name>.XXXXXXXX`` in ``parent`` (created if absent) and the
    descriptor of its held lock (:data:`STAGING_LOCK`; close it with
    :func:`release_staging`). Stale staging folders of ``name`` left there by a killed
    run (SIGKILL, a power cut) are removed first (:func:`remove_stale_staging`).
    Call with the signals held: a signal in between would leave the folder behind."""
    remove_stale_staging(parent, name)
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name[:40]}.", dir=parent))
    try:
        import fcntl
    except ImportError:  # no flock (not POSIX): no lock, and no stale folder is ever removed
        return tmp, -1
    # locked under a temporary name, then renamed: the lock file exists only while held
    fd = os.open(tmp / MAKING_LOCK, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    fcntl.flock(fd, fcntl.LOCK_EX)
    os.rename(tmp / MAKING_LOCK, tmp / STAGING_LOCK)
    return tmp, fd


def release_staging(tmp: Path, fd: int) -> None:
    """Remove the staging folder's lock file and close its descriptor (before its files are
    moved into place: from then on no later run takes the folder for a stale one)."""
    if fd < 0:
        return
    try:
        os.unlink(tmp / STAGING_LOCK)
    except OSError:
        pass
    os.close(fd)


def remove_stale_staging(parent: Path, name: str) -> None:
    """Remove the staging folders ``.<name>.*`` in ``parent`` whose lock no process holds
    (left by a run that was killed), and those a run killed before it locked its folder
    left empty (:data:`ABANDONED_AFTER_S`); no other folder without the lock file is
    touched."""
    try:
        import fcntl

        entries = list(os.scandir(parent))
    except (ImportError, OSError):
        return
    prefix = f".{name[:40]}."
    for entry in entries:
        if not entry.name.startswith(prefix) or not entry.is_dir(follow_symlinks=False):
            continue
        try:
            fd = os.open(Path(entry.path) / STAGING_LOCK, os.O_RDWR | os.O_NOFOLLOW)
        except OSError:
            if re.fullmatch(re.escape(prefix) + MKDTEMP_SUFFIX, entry.name):
                _remove_if_abandoned(Path(entry.path), fcntl)  # a name mkdtemp made
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # held: a run is writing it now
            os.close(fd)
            continue
        try:
            shutil.rmtree(entry.path, ignore_errors=True)
        finally:
            os.close(fd)


def _remove_if_abandoned(folder: Path, fcntl) -> None:
    """Remove ``folder`` (a staging folder without its lock file) when a run killed while
    it made the folder left it: empty or with only a :data:`MAKING_LOCK` no one holds, and
    unchanged for :data:`ABANDONED_AFTER_S`. ``os.rmdir`` removes only an empty folder,
    so a file put there meanwhile keeps it."""
    try:
        names = os.listdir(folder)
        old = time.time() - os.stat(folder, follow_symlinks=False).st_mtime
    except OSError:
        return
    if old < ABANDONED_AFTER_S or not set(names) <= {MAKING_LOCK}:
        return
    try:
        if names:
            fd = os.open(folder / MAKING_LOCK, os.O_RDWR | os.O_NOFOLLOW)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # held: its run goes on
                os.unlink(folder / MAKING_LOCK)
            finally:
                os.close(fd)
        os.rmdir(folder)
    except OSError:
        return


def check_output_folder(folder: str | Path | None) -> None:
    """Refuse, before any work, an output folder that :func:`write_file_set` would refuse
    at the end (an existing file, a link loop, a place nothing can be written: probed with
    a temporary file in the nearest folder that exists, removed at once): AmdesignError;
    None (no ``-o``) passes."""
    if folder is None:
        return
    real = _check_folder_target(Path(folder))
    # the files are staged beside the folder (in its parent, or the nearest folder above
    # that exists) and moved into it when it exists: both must take a new file
    above = next((p for p in real.parents if p.is_dir()), None)
    for here in ([above] if above is not None else []) + ([real] if real.is_dir() else []):
        try:
            fd, probe = tempfile.mkstemp(prefix=".amdesign-probe-", dir=here)
        except OSError as err:
            raise AmdesignError(f"output '{folder}': nothing can be written in '{here}' "
                                f"({err.strerror}); choose a folder you can write to"
                                ) from None
        os.close(fd)
        os.unlink(probe)


def _check_folder_target(folder: Path) -> Path:
    check_no_loop(folder)
    real = Path(os.path.realpath(folder))
    if real.exists() and not real.is_dir():
        raise AmdesignError(f"output '{folder}' exists and is not a folder")
    above = next((p for p in folder.parents if p.exists()), None)  # named as given
    if above is not None and not above.is_dir():
        raise AmdesignError(f"output '{folder}': '{above}' is a file, not a folder")
    return real


def _move_in(staged: Path, real: Path, names: list[str]) -> None:
    """Move ``names`` from ``staged`` into the existing folder ``real``, all or none."""
    backup = staged / ".replaced"
    backup.mkdir()
    moved: list[tuple[str, bool]] = []
    try:
        for name in names:
            dest = real / name
            had = dest.exists() or dest.is_symlink()
            if had:
                os.rename(dest, backup / name)
            moved.append((name, had))
            os.rename(staged / name, dest)
    except OSError:
        for name, had in reversed(moved):
            if (real / name).exists() and not (staged / name).exists():
                os.rename(real / name, staged / name)
            if had:
                os.rename(backup / name, real / name)
        raise


def write_file_set(folder: str | Path, fill: Callable[[Path], Iterable[Path]]) -> list[Path]:
    """Write a set of files into ``folder`` all at once; returns their final paths.

    ``fill(tmp)`` writes the files into a temporary sibling folder and returns their
    paths there (only plain files directly in ``tmp``). When every file is written,
    the set is moved into ``folder`` (created if absent). Files of other names already
    in ``folder`` are kept; a file of the same name is replaced, unless it is a file
    the command reads. On any error, or a signal, ``folder`` is left as it was.
    """
    folder = Path(folder)
    real = _check_folder_target(folder)
    staged, lock = None, -1
    try:
        # the staging folder is made with the signals held: one that arrived between its
        # creation and this ``try`` would leave it behind (seen under load)
        with held_signals():
            staged, lock = make_staging_folder(real.parent, real.name)
        written = [Path(p) for p in fill(staged)]
        names = []
        for p in written:
            if p.parent.resolve() != staged.resolve() or not p.is_file():
                raise AmdesignError(f"internal: '{p}' is not a file of the staged output set")
            check_not_input(real / p.name)
            names.append(p.name)
        staged.chmod(0o777 & ~current_umask())  # mkdtemp makes 0700: the usual mode
        with held_signals():
            release_staging(staged, lock)
            lock = -1
            _check_folder_target(folder)  # checked again: the target may have appeared
            try:
                os.rename(staged, real)  # absent (or an empty folder): one rename
                staged = None
            except OSError:
                if not real.is_dir():
                    raise
                _move_in(staged, real, names)
    except OSError as err:
        raise _oserror(folder, err) from None
    finally:
        if staged is not None:
            release_staging(staged, lock)
            shutil.rmtree(staged, ignore_errors=True)
    return [folder / name for name in names]


def write_files(folder: str | Path, files: Mapping[str, bytes | str]) -> list[Path]:
    """Write ``{name: bytes or text}`` into ``folder`` as one set; see :func:`write_file_set`."""

    def fill(tmp: Path) -> list[Path]:
        out = []
        for name, data in files.items():
            p = tmp / name
            try:
                p.write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
            except OSError as err:
                raise _oserror(Path(folder) / name, err) from None
            out.append(p)
        return out

    return write_file_set(folder, fill)


@contextmanager
def captured_native_stderr() -> Iterator[list[str]]:
    """Collect what C/C++ libraries (urdfdom, coal, assimp) print on file descriptor 2.

    Yields a list that, after the block, holds the captured lines; nothing reaches the
    terminal. An error message can quote the first line.
    """
    lines: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no real fd 2 (an embedding host): nothing to capture
        yield lines
        return
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            text = sink.read().decode("utf-8", "replace")
            lines.extend(ln.strip() for ln in text.splitlines() if ln.strip())
