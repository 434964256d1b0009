"""Output paths the user names, checked before anything runs: a run must not end in a file it cannot write.

:func:`output_file` refuses (``OptionError``, exit 2) an existing file without ``--force``, a folder, a missing
parent folder, a name longer than the file system allows, and a folder this process cannot create files in
(probed by creating and removing a uniquely named empty file beside the target: permission bits do not tell for
root, read-only mounts or /proc).
"""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Optional

from ..errors import OptionError


def _probe_folder(option: str, path: Path) -> None:
    folder = path.parent
    try:
        name_max = os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    if len(os.fsencode(path.name)) > name_max:
        raise OptionError(f"{option} {path}: file name too long ({len(os.fsencode(path.name))} bytes, at most "
                          f"{name_max} in {folder})")
    probe = folder / f".{path.name[:100]}.probe-{os.getpid()}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        if exc.errno == errno.ENAMETOOLONG:
            reason = "file name too long"
        raise OptionError(f"{option} {path}: cannot write in {folder}: {reason}") from None
    os.close(fd)
    try:
        os.unlink(probe)
    except OSError:
        pass


def output_file(option: str, value: Optional[str], force: bool) -> Optional[Path]:
    """``value`` as a Path that can be written (None stays None); see the module docstring for what is refused."""
    if value is None:
        return None
    path = Path(value)
    try:
        path.stat()
    except FileNotFoundError:
        pass
    except OSError as exc:  # a name the file system cannot even look up (too long, a file as a folder, ...)
        reason = "file name too long" if exc.errno == errno.ENAMETOOLONG else (exc.strerror or str(exc))
        raise OptionError(f"{option} {path}: {reason}") from None
    if path.is_dir():
        raise OptionError(f"{option} {path}: is a folder, expected a file name")
    if path.exists() and not force:
        raise OptionError(f"{option} {path}: file exists; not overwriting it (use --force)")
    if not path.parent.is_dir():
        raise OptionError(f"{option} {path}: folder {path.parent} does not exist")
    _probe_folder(option, path)
    return path


__all__ = ["output_file"]
