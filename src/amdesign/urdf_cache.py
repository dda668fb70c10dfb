"""The per-user cache of generated URDF files (for the report, the viewer and tests).

Files are named by the SHA-256 of their text and compared byte for byte on read, in a
folder only this user owns (mode 0700), bounded to :data:`CACHE_FILES` files.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

from amdesign.errors import UrdfError
from amdesign.io import forget_input, held_signals, safe_file_name

CACHE_FILES = 64
"""Most URDF files the cache keeps (the oldest are removed); each is a few kB."""


def cache_folder() -> Path:
    """The per-user URDF cache folder, ``$TMPDIR/amdesign-urdf-<uid>``, mode 0700.

    Raises UrdfError when that path exists and is not a folder this user owns (so
    that no one else can plant a URDF in it)."""
    import os
    import stat
    import tempfile

    folder = Path(tempfile.gettempdir()) / f"amdesign-urdf-{os.getuid()}"
    try:
        folder.mkdir(mode=0o700, exist_ok=True)
        st = os.lstat(folder)
    except FileExistsError:
        raise UrdfError(f"URDF cache '{folder}' is not a folder of this user; remove it"
                        ) from None
    except OSError as err:
        raise UrdfError(f"URDF cache '{folder}' cannot be made: {err.strerror}") from None
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid():
        raise UrdfError(f"URDF cache '{folder}' is not a folder of this user; remove it")
    if stat.S_IMODE(st.st_mode) != 0o700:
        os.chmod(folder, 0o700)
    return folder


def _read_no_follow(path: Path) -> bytes | None:
    """The bytes of the regular file ``path`` of this user, opened without following a
    symbolic link (``O_NOFOLLOW``); None for a link, anything else, or no file."""
    import os
    import stat

    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0))
    except OSError:  # absent, or a symbolic link (ELOOP)
        return None
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        if not stat.S_ISREG(st.st_mode) or st.st_uid != os.getuid():
            return None
        return fh.read()


def _write_no_follow(folder: Path, path: Path, data: bytes) -> None:
    """Put ``data`` at ``path`` in ``folder``: a new temporary file (``O_CREAT | O_EXCL``,
    never an existing file or a link's target), then a rename, which replaces whatever
    ``path`` is (a planted symbolic link itself, not the file it points to)."""
    with held_signals():  # a few kB: no signal leaves a temporary file behind
        fd, tmp = tempfile.mkstemp(prefix=".cache-", suffix=".tmp", dir=folder)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


def cached_urdf(name: str, text: str) -> Path:
    """A file holding exactly ``text``, from the cache: named by the SHA-256 of the text,
    read back (without following a link) and compared before use (an edited or corrupt
    file, or a symbolic link planted in its place, is written anew, never through), and
    the cache kept to :data:`CACHE_FILES` files."""
    data = text.encode("utf-8")
    folder = cache_folder()
    path = folder / f"{safe_file_name(name, 60)}-{hashlib.sha256(data).hexdigest()}.urdf"
    if _read_no_follow(path) == data:
        return path
    forget_input(path)  # a cache file is not the user's input
    try:
        _write_no_follow(folder, path, data)
    except OSError as err:
        raise UrdfError(f"URDF cache '{folder}': cannot write {path.name}: {err.strerror}"
                        ) from None
    files = sorted(folder.glob("*.urdf"), key=lambda p: p.lstat().st_mtime, reverse=True)
    for old in files[CACHE_FILES:]:
        old.unlink(missing_ok=True)
    return path
