"""The runtime cache: unpacked .ssp archives and FMUs; a size cap with least-recently-used
eviction, safe across concurrent processes.

Where: ``$CARGO_COSIM_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/cargo-cosim`` or ``~/.cache/cargo-cosim``. Each
*entry* is one folder ``<root>/<kind>/<name>`` (kinds ``ssp``, ``fmu``; ``native`` held the stepping loop that
earlier versions compiled at run time, now built by ``pip install``, and is still evicted and cleared), created
complete by an atomic rename (the callers unpack into a temporary sibling first).

Size cap: ``$CARGO_COSIM_CACHE_MAX_BYTES`` (default 2 GiB; ``0`` = no cap). After an entry is added, the least
recently used entries are removed until the cache is under the cap; an entry in use by any process is never
removed (and the one just added neither). ``cargo-cosim cache --clear`` removes every entry not in use.

Concurrency, per entry a lock file ``<root>/locks/<kind>-<name>.lock`` (``fcntl.flock``; elsewhere no locking):

- a user takes a *shared* lock before it looks for the entry, unpacks it if missing, and keeps the lock for the
  rest of the process (:func:`use`), so an entry cannot vanish between the check and its use;
- eviction takes an *exclusive* lock without waiting (an entry whose lock is held is in use: skipped), renames the
  folder to ``<root>/trash/...`` (atomic; a user waiting for its shared lock then finds no folder and unpacks anew)
  and deletes it there.

Last use is the modification time of the lock file (touched by every :func:`use`); an entry's size is measured
once when it is added (``<entry>.size`` beside the lock).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Tuple

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None  # type: ignore[assignment]

from .errors import OptionError

DEFAULT_MAX_BYTES = 2 * 1024 ** 3
KINDS = ("ssp", "fmu", "native")

_held: Dict[Tuple[str, str, str], int] = {}  # (root, kind, name) -> fd of the shared lock this process holds


def cache_root() -> Path:
    env = os.environ.get("CARGO_COSIM_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "cargo-cosim"


def max_bytes() -> int:
    """``$CARGO_COSIM_CACHE_MAX_BYTES`` (a whole number of bytes, suffixes K/M/G allowed), default 2 GiB."""
    raw = os.environ.get("CARGO_COSIM_CACHE_MAX_BYTES")
    if raw is None or not raw.strip():
        return DEFAULT_MAX_BYTES
    text = raw.strip().upper()
    scale = {"K": 1024, "M": 1024 ** 2, "G": 1024 ** 3}.get(text[-1:], 1)
    try:
        value = int(float(text[:-1] if scale != 1 else text) * scale)
    except ValueError:
        value = -1
    if value < 0:
        raise OptionError(f"CARGO_COSIM_CACHE_MAX_BYTES={raw!r}: expected a number of bytes "
                          "(e.g. 500M, 2G, 0 = no cap)")
    return value


def entry_path(kind: str, name: str, root: Optional[Path] = None) -> Path:
    return (root or cache_root()) / kind / name


def _lock_path(root: Path, kind: str, name: str) -> Path:
    return root / "locks" / f"{kind}-{name}.lock"


def _open_lock(root: Path, kind: str, name: str) -> int:
    path = _lock_path(root, kind, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    return os.open(path, os.O_RDWR | os.O_CREAT, 0o666)


def use(kind: str, name: str, root: Optional[Path] = None) -> Path:
    """Mark the entry as in use by this process (a shared lock held until exit) and as used now; returns its
    folder, which may not exist yet (the caller then creates it, still under the lock)."""
    root = root or cache_root()
    key = (str(root), kind, name)
    if key not in _held:
        fd = _open_lock(root, kind, name)
        if fcntl is not None:
            fcntl.flock(fd, fcntl.LOCK_SH)  # waits while an eviction of this entry is under way
        _held[key] = fd
    os.utime(_lock_path(root, kind, name))
    return entry_path(kind, name, root)


def release(kind: str, name: str, root: Optional[Path] = None) -> None:
    """Give up this process's use of the entry (for tests and long-lived processes)."""
    fd = _held.pop((str(root or cache_root()), kind, name), None)
    if fd is not None:
        os.close(fd)


def staging_folder(kind: str, root: Optional[Path] = None) -> Path:
    """A new empty folder beside the entries of ``kind``, to fill and then :func:`commit`."""
    folder = (root or cache_root()) / kind
    folder.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=".unpack-", dir=folder))


def commit(staging: Path, kind: str, name: str, root: Optional[Path] = None) -> Path:
    """Rename ``staging`` to the entry (another process may have won the race: then its folder is used), record
    its size and evict least recently used entries beyond the cap."""
    root = root or cache_root()
    final = entry_path(kind, name, root)
    try:
        os.rename(staging, final)
    except OSError:  # another process won the race: its (complete) folder is at the final name
        shutil.rmtree(staging, ignore_errors=True)
    size = folder_bytes(final)
    size_file = _lock_path(root, kind, name).with_suffix(".size")
    size_file.write_text(f"{size}\n")
    evict(max_bytes(), root, keep=(kind, name))
    return final


def folder_bytes(folder: Path) -> int:
    total = 0
    for base, _, files in os.walk(folder):
        for f in files:
            with contextlib.suppress(OSError):
                total += os.lstat(os.path.join(base, f)).st_size
    return total


@dataclass(frozen=True)
class Entry:
    kind: str
    name: str
    size_bytes: int
    last_used: float


def entries(root: Optional[Path] = None) -> List[Entry]:
    """Every entry of the cache, least recently used first."""
    root = root or cache_root()
    out = []
    for kind in KINDS:
        folder = root / kind
        if not folder.is_dir():
            continue
        for item in folder.iterdir():
            if item.name.startswith(".") or not item.is_dir():
                continue
            lock = _lock_path(root, kind, item.name)
            size_file = lock.with_suffix(".size")
            try:
                size = int(size_file.read_text())
            except (OSError, ValueError):
                size = folder_bytes(item)
            try:
                last = lock.stat().st_mtime
            except OSError:
                last = item.stat().st_mtime
            out.append(Entry(kind, item.name, size, last))
    out.sort(key=lambda e: e.last_used)
    return out


@contextlib.contextmanager
def _exclusive(root: Path, kind: str, name: str) -> Iterator[bool]:
    """True while this process holds the entry's lock exclusively (no one uses it), False if it is in use."""
    if (str(root), kind, name) in _held:  # in use by this very process
        yield False
        return
    fd = _open_lock(root, kind, name)
    try:
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                yield False
                return
        yield True
    finally:
        os.close(fd)


def remove(entry: Entry, root: Optional[Path] = None) -> bool:
    """Remove ``entry`` unless it is in use; True if removed."""
    root = root or cache_root()
    with _exclusive(root, entry.kind, entry.name) as free:
        if not free:
            return False
        folder = entry_path(entry.kind, entry.name, root)
        trash = root / "trash"
        trash.mkdir(parents=True, exist_ok=True)
        doomed = trash / f"{entry.kind}-{entry.name}-{os.getpid()}-{time.monotonic_ns()}"
        try:
            os.rename(folder, doomed)
        except FileNotFoundError:
            return False
        with contextlib.suppress(OSError):
            _lock_path(root, entry.kind, entry.name).with_suffix(".size").unlink()
    shutil.rmtree(doomed, ignore_errors=True)
    return True


def evict(cap_bytes: int, root: Optional[Path] = None, keep: Optional[Tuple[str, str]] = None) -> List[Entry]:
    """Remove least recently used entries (not in use, not ``keep``) until the total is at most ``cap_bytes``
    (0: no cap, nothing removed). Returns the removed entries."""
    if cap_bytes <= 0:
        return []
    root = root or cache_root()
    all_entries = entries(root)
    total = sum(e.size_bytes for e in all_entries)
    removed = []
    for e in all_entries:
        if total <= cap_bytes:
            break
        if keep == (e.kind, e.name):
            continue
        if remove(e, root):
            removed.append(e)
            total -= e.size_bytes
    return removed


def clear(root: Optional[Path] = None) -> Tuple[List[Entry], List[Entry]]:
    """Remove every entry not in use: (removed, kept because in use)."""
    root = root or cache_root()
    removed, kept = [], []
    for e in entries(root):
        (removed if remove(e, root) else kept).append(e)
    shutil.rmtree(root / "trash", ignore_errors=True)
    return removed, kept
