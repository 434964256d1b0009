"""A result file written beside its target as ``<target>.partial`` and renamed over the target at the end.

While the run goes on the rows are in ``<target>.partial`` (a reader, or the user after a kill -9, finds every row
handed to the operating system so far there); when the run ends -- completed, failed or interrupted -- the file is
renamed over the target (:func:`os.replace`, atomic on POSIX and Windows), so an existing target is replaced only
at that moment and never by a clean-looking prefix. Whether an existing target may be replaced at all (``force``)
is checked when the file is created, before the run.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import OptionError

SUFFIX = ".partial"


def partial_path(target: Path) -> Path:
    target = Path(target)
    return target.with_name(target.name + SUFFIX)


def check_target(target: Path, force: bool, option: str = "--output") -> Path:
    """``target`` as a Path if it may be written (OptionError, one line, if not): not a folder, its folder exists,
    no existing file unless ``force``, and no ``.partial`` of an earlier run left beside it unless ``force``."""
    target = Path(target)
    if target.is_dir():
        raise OptionError(f"{option} {target}: is a folder, expected a file name")
    if not target.parent.is_dir():
        raise OptionError(f"{option} {target}: folder {target.parent} does not exist")
    if target.exists() and not force:
        raise OptionError(f"{option} {target}: file exists; not overwriting it (use --force)")
    partial = partial_path(target)
    if partial.exists() and not force:
        raise OptionError(f"{option} {target}: {partial} exists (the rows of an earlier run that was killed); "
                          f"move it away or use --force")
    return target


class PartialFile:
    """The ``.partial`` of ``target``, opened for writing (unbuffered file descriptor ``fd``); :meth:`commit`
    renames it over the target, :meth:`discard` removes it."""

    def __init__(self, target: Path) -> None:
        self.target = Path(target)
        self.path = partial_path(self.target)
        try:
            self.fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_BINARY", 0), 0o666)
        except OSError as exc:
            raise OptionError(f"--output {self.target}: cannot write {self.path}: {exc.strerror}") from None

    def write(self, data: bytes) -> None:
        """All of ``data`` with as few system calls as possible (one, normally: a kill -9 then finds whole
        blocks; the kernel may cut a write short only when the process is killed inside it)."""
        view = memoryview(data)
        while view:
            written = os.write(self.fd, view)
            view = view[written:]

    def close(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1

    def commit(self) -> Path:
        self.close()
        os.replace(self.path, self.target)
        return self.target

    def discard(self) -> None:
        self.close()
        try:
            os.unlink(self.path)
        except FileNotFoundError:
            pass
